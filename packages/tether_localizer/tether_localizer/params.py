"""Physical parameters and sensor noise of the tether localizer (dataclasses with units).

Both are validated when built: every field must be a finite number inside a physical range (see
:data:`PARAM_RANGES` and :data:`NOISE_RANGES`); a bad value raises ``ValueError`` with one message
naming the field, e.g. ``LocalizerParams.uav_weight_n: expected a finite number in (0, 1e+05] N,
got 0.0``. So no estimator ever divides by a zero weight or squares a noise of 1e200.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

#: ``field: (low, high, low_open, unit)``: the value must lie in [low, high] ((low, high] when
#: ``low_open``). Wide enough for any real tethered UAV, narrow enough that the estimators'
#: arithmetic (squares, products of a few of them) stays finite.
PARAM_RANGES: dict[str, tuple[float, float, bool, str]] = {
    "uav_weight_n": (0.0, 1e5, True, "N"),
    "tether_density_kg_m": (0.0, 100.0, True, "kg/m"),
    "gravity_m_s2": (0.0, 100.0, True, "m/s^2"),
    "floor_friction": (0.0, 10.0, False, "-"),
}
#: the smallest one-sigma noise [SI] a sensor may claim: an exactly noise-free model makes the
#: tension fusion 0/0 (NaN covariance), and squares of smaller values underflow
MIN_NOISE = 1e-9
NOISE_RANGES: dict[str, tuple[float, float, bool, str]] = {
    "length_m": (MIN_NOISE, 1e3, False, "m"),
    "elevation_rad": (MIN_NOISE, 2.0 * math.pi, False, "rad"),
    "azimuth_rad": (MIN_NOISE, 2.0 * math.pi, False, "rad"),
    "lean_rad": (MIN_NOISE, 2.0 * math.pi, False, "rad"),
    "tension_n": (MIN_NOISE, 1e5, False, "N"),
    "fallback_rel": (0.0, 10.0, False, "m per m"),
    "weak_tension_rel": (0.0, math.inf, True, "-"),   # inf allowed: pure first-order covariance
}


def _check_fields(obj, ranges: dict[str, tuple[float, float, bool, str]]) -> None:
    """Raise ValueError naming the first field of ``obj`` outside its range."""
    cls = type(obj).__name__
    for f in fields(obj):
        v = getattr(obj, f.name)
        lo, hi, lo_open, unit = ranges[f.name]
        interval = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]"
        ok = isinstance(v, (int, float)) and not isinstance(v, bool) and not math.isnan(v)
        if ok:
            ok = (v > lo if lo_open else v >= lo) and v <= hi and (math.isfinite(v) or hi == math.inf)
        if not ok:
            kind = "a number" if hi == math.inf else "a finite number"
            raise ValueError(f"{cls}.{f.name}: expected {kind} in {interval} {unit}, got {v!r}")


@dataclass(frozen=True, slots=True)
class LocalizerParams:
    """Physical constants of the tethered UAV. Defaults are the paper's (Sec. V).

    Attributes:
        uav_weight_n: UAV weight ``G`` [N] (paper: 6 N, Fotokite Pro).
        tether_density_kg_m: tether linear density ``rho`` [kg/m] (paper: 0.0061 kg/m).
        gravity_m_s2: gravitational acceleration ``g`` [m/s^2].
        floor_friction: friction coefficient ``mu`` [-] between the tether and the floor (used
            only when ``floor_z`` is given: the reel tension of a tether lying on the floor may
            differ from the airborne horizontal tension by up to ``mu rho g`` per metre lying).
    """

    uav_weight_n: float = 6.0
    tether_density_kg_m: float = 0.0061
    gravity_m_s2: float = 9.81
    floor_friction: float = 0.5

    def __post_init__(self) -> None:
        _check_fields(self, PARAM_RANGES)

    @property
    def weight_per_length(self) -> float:
        """Tether weight per metre ``rho * g`` [N/m]."""
        return self.tether_density_kg_m * self.gravity_m_s2


@dataclass(frozen=True, slots=True)
class SensorNoise:
    """One-sigma sensor noise used to propagate covariance and weight the tension figures.

    The defaults are assumptions for a Fotokite-class system (the paper gives no noise figures):
    a reel encoder good to a couple of centimetres including tether stretch, a tether angle
    sensor good to about one degree, an attitude estimate good to about half a degree, and a reel
    tension measurement good to 0.1 N.

    Attributes:
        length_m: paid-out length [m] (default 0.02).
        elevation_rad: tether elevation at the UAV [rad] (default 0.02, about 1.1 deg).
        azimuth_rad: tether azimuth [rad] (default 0.02).
        lean_rad: lean angle derived from the attitude quaternion [rad] (default 0.01).
        tension_n: reel tension [N] (default 0.1).
        fallback_rel: when ``catenary`` falls back to ``straight``, an isotropic model-error
            standard deviation of ``fallback_rel * length`` [m per m] is added (default 0.1).
        weak_tension_rel: fused relative uncertainty ``sigma_H / H`` of the horizontal tension
            [-] above which ``catenary`` adds the sigma-point spread of the position in ``H``
            beyond the first-order term and flags ``weak_tension`` (default 0.1; ``math.inf``
            gives the pure first-order covariance).
    """

    length_m: float = 0.02
    elevation_rad: float = 0.02
    azimuth_rad: float = 0.02
    lean_rad: float = 0.01
    tension_n: float = 0.1
    fallback_rel: float = 0.1
    weak_tension_rel: float = 0.1

    def __post_init__(self) -> None:
        _check_fields(self, NOISE_RANGES)
