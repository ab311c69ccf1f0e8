"""The reel's length set point per localizer in the ground-station setup (the paper's Sec. IV-C).

The paper drives the reel "based on the arc length S (Eqn. 18)" of its own model. Here each
localizer flies with the arc length *its own model* gives (the reel in LENGTH mode):

* ``straight`` (Eq. 1, a straight tether): the chord ``|p|`` of the target;
* ``paper`` (Eqs. 2-20): Eq. 18's ``S = a tan(theta_s)`` from the current readings
  (:func:`tether_localizer.paper_correction` with the measured elevation and the lean angle of
  Eqs. 19-20), low-passed by the caller; at the model's fixed point this is the arc of the
  vertex-at-reel catenary through the UAV;
* ``catenary`` (the general catenary): the arc of the catenary through reel and target at the
  horizontal tension ``DEFAULT_NAV_TENSION_N`` (0.5 N;
  :func:`marsupial.navigation.tether_nav.desired_arc_length`, model ``general``). This is our
  choice: the general model needs no vertex at the reel, so the reel keeps the tether off the floor
  and under a tension both figures (lean and reel) can read. The paper's rule applied to the target
  (the vertex-at-reel catenary, :func:`vertex_arc_length`, model ``vertex``) leaves 0.009-0.54 N
  on this grid, part of the tether on the floor and the UAV never still; the loops then do not
  settle (measured: README, "The paper's experiment").

Pure numpy (``tether_localizer`` for Eq. 18); no ROS, no PyBullet.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from marsupial.navigation.tether_nav import desired_arc_length, vertex_arc_length
from marsupial.paper_experiment.defaults import DEFAULT_NAV_TENSION_N

#: the arc model of :class:`~marsupial.navigation.tether_nav.TetherNavParams` each method flies on
ARC_MODEL_FOR_METHOD: dict[str, str] = {"straight": "straight", "paper": "measured", "catenary": "general",
                                        "truth": "general"}


def lean_angle(quat_xyzw, azimuth: float) -> float:
    """Lean angle ``beta`` [rad] of Eqs. 19-20 from the UAV attitude relative to the reel frame.

    ``n = R(q) [0, 0, 1]`` (the thrust axis); ``beta = atan2(n_z, +-|n_xy|)``, the horizontal part
    signed along the tether azimuth [rad] (positive = leaning away from the reel), which equals
    the paper's ``asin(n_z / |n|)`` for a UAV leaning away from the reel. NaN for a bad quaternion.
    """
    x, y, z, w = (float(v) for v in np.asarray(quat_xyzw, float).reshape(4))
    n2 = x * x + y * y + z * z + w * w
    if not (math.isfinite(n2) and abs(n2 - 1.0) < 1e-3):
        return math.nan
    nx = 2.0 * (x * z + w * y)
    ny = 2.0 * (y * z - w * x)
    nz = w * w - x * x - y * y + z * z
    along = nx * math.cos(azimuth) + ny * math.sin(azimuth)
    return math.atan2(nz, math.copysign(math.hypot(nx, ny), along))


def paper_arc_length_from_reading(elevation: float, azimuth: float, quat_xyzw, params: Any = None) -> float:
    """Eq. 18's arc length ``S = a tan(theta_s)`` [m] from one reading (NaN where the published
    model has none: ``theta_s <= 0``, lean not above the elevation, bad quaternion).

    Args:
        elevation: measured tether elevation at the UAV [rad].
        azimuth: measured tether azimuth [rad] (signs the lean).
        quat_xyzw: UAV attitude relative to the reel frame (x, y, z, w).
        params: ``tether_localizer.LocalizerParams`` (UAV weight, tether density).
    """
    from tether_localizer import paper_correction

    beta = lean_angle(quat_xyzw, azimuth)
    if not (math.isfinite(beta) and math.isfinite(elevation)) or elevation <= 0.0 or beta <= elevation \
            or math.cos(beta) <= 0.0:
        return math.nan
    with np.errstate(all="ignore"):
        _, _, s = paper_correction(elevation, beta, params)
    s = float(s)
    return s if math.isfinite(s) and s > 0 else math.nan


def model_arc_length(method: str, target_reel, horizontal_tension: float = DEFAULT_NAV_TENSION_N) -> float:
    """Target-based arc length [m] of ``straight`` (the chord) and ``catenary`` / ``truth`` (the
    general catenary through reel and target at ``horizontal_tension`` [N]); ``paper``'s is
    measured (NaN here)."""
    p = np.asarray(target_reel, float).reshape(3)
    span, rise = math.hypot(p[0], p[1]), float(p[2])
    if method == "straight":
        return math.hypot(span, rise)
    if method in ("catenary", "truth"):
        return desired_arc_length(p, "general", horizontal_tension)
    if method == "paper":
        return math.nan
    raise ValueError(f"unknown method {method!r}")
