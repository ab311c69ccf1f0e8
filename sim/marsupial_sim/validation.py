"""Catenary validation: settle the simulated chain with both ends held and compare it with the
analytic catenary of the same length through the same end points.

Metrics (the issue's bounds: shape <= 0.25 % of the length, tangent <= 0.5 deg):

* shape error: ``max_i |node_i - c(s_i)| / L`` over the chain nodes, with ``c(s)`` the analytic
  point at the node's nominal arc length ``s_i = i L / N`` from the reel (a strict metric: it
  counts stretch and along-curve shift, not only distance to the curve);
* tangent error: angle between the sim's end tangent (what the tether angle sensor reads,
  before noise) and the analytic tangent at the UAV end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from marsupial_sim.catenary_reference import solve_catenary
from marsupial_sim.config import SimConfig

#: Default case: 5 m tether, UAV attachment 4.0 m ahead of and 1.95 m above the reel exit
#: (chord 4.45 m, catenary parameter 2.15 m, lowest point 0.15 m above the floor).
DEFAULT_OFFSET_REEL_M = (4.0, 0.0, 2.0)
DEFAULT_LENGTH_M = 5.0


@dataclass(frozen=True)
class CatenaryCheck:
    """Result of :func:`catenary_check`.

    Attributes:
        shape_error_pct: max node error over the length [%].
        tangent_error_deg: end tangent error [deg].
        catenary_parameter_m: analytic ``a`` [m].
        length_m: tether length [m]; settle_s: settling time simulated [s].
        points: settled node positions (N+1, 3) [m]; reference: analytic points (N+1, 3) [m].
    """

    shape_error_pct: float
    tangent_error_deg: float
    catenary_parameter_m: float
    length_m: float
    settle_s: float
    points: np.ndarray
    reference: np.ndarray


#: Chain velocity damping used while settling [1/s]: it acts on velocity only, so it changes how
#: fast the chain comes to rest, not where.
SETTLE_DRAG_PER_S = 2.0


def validation_config(base: SimConfig | None = None, length_m: float = DEFAULT_LENGTH_M,
                      offset_reel_m=DEFAULT_OFFSET_REEL_M, drag_per_s: float = SETTLE_DRAG_PER_S) -> SimConfig:
    """A config for the validation case: given tether length [m], UAV start offset from the reel
    [m] (reel frame) and settling drag [1/s]; everything else from ``base``."""
    cfg = base if base is not None else SimConfig()
    tether = replace(cfg.tether, initial_length_m=length_m, drag_per_s=drag_per_s,
                     max_length_m=max(cfg.tether.max_length_m, length_m))
    uav = replace(cfg.uav, start_offset_reel_m=tuple(offset_reel_m))
    return replace(cfg, tether=tether, uav=uav)


def measure_catenary_error(sim) -> CatenaryCheck:
    """Compare the sim's current chain with the analytic catenary through its end points."""
    pts = sim.tether_points()
    length = sim.reel_length
    n = len(pts) - 1
    cat = solve_catenary(pts[0], pts[-1], length)
    s = np.linspace(0.0, length, n + 1)
    ref = cat.point_at_arc_length(s)
    shape = float(np.max(np.linalg.norm(pts - ref, axis=1))) / length * 100.0
    t_sim = sim._end_tangent_map(pts)  # noqa: SLF001  (same estimate the angle sensor uses)
    t_ref = cat.tangent_at_arc_length(length)
    tangent = math.degrees(math.acos(float(np.clip(np.dot(t_sim, t_ref), -1.0, 1.0))))
    return CatenaryCheck(shape_error_pct=shape, tangent_error_deg=tangent, catenary_parameter_m=cat.a,
                         length_m=length, settle_s=sim.time, points=pts, reference=ref)


def catenary_check(client, config: SimConfig | None = None, settle_s: float = 10.0) -> CatenaryCheck:
    """Build the validation world in ``client``, pin the UAV, let the chain settle, measure.

    Args:
        client: a fresh ``BulletClient``.
        config: base config (rates, solver, tether model); world/length/offset are set here.
        settle_s: sim time to settle [s].
    """
    from marsupial_sim.simulation import MarsupialSim

    cfg = validation_config(config)
    sim = MarsupialSim(client, cfg)
    sim.pin_uav(True)
    sim.run_for(settle_s)
    return measure_catenary_error(sim)
