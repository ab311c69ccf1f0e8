"""The paper's tether-based navigation (Sec. IV-C, Eq. 21), in this project's REP-103 reel frame.

From a target point in the ``reel`` frame the desired tether state is

    r_d = |p|,   θ_d = asin(z / |p|),   φ_d = atan2(y, x)

(Eq. 21 mapped from the paper's y-up frame: elevation above the reel's x-y plane, azimuth from +x
toward +y), and the desired arc length comes from the catenary through the reel and the target
(Eq. 18 for the paper's vertex-at-reel model, or the general catenary of a known horizontal tension).
Three PID loops, one each for the chord length, the elevation and the azimuth, compare these with
the *corrected* values from the localizer's estimate and move the UAV's set point and the reel's
length command until the estimate sits on the target.

Pure numpy/Python: no ROS, no PyBullet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from marsupial_core import transforms as tf
from marsupial_core import validate

from marsupial.navigation.pid import PID, PIDGains

#: ``general``: catenary of a given horizontal tension through reel and point; ``paper`` and
#: ``vertex`` (the same curve): the catenary with its vertex at the reel through the point, i.e. the
#: published model's Eq. 18 evaluated for a point; ``straight``: the chord; ``measured``: the
#: caller gives the arc length each step (e.g. Eq. 18's ``S = a tan(theta)`` from the current
#: readings, ``tether_localizer.paper_correction``).
ARC_MODELS = ("general", "paper", "vertex", "straight", "measured")
#: what the reel's length command is computed for: the (corrected) set point or the target itself
LENGTH_FROM = ("setpoint", "target")


def spherical_from_point(p: np.ndarray) -> tuple[float, float, float]:
    """Chord length, elevation and azimuth of a point in the reel frame.

    Args:
        p: point ``(x, y, z)`` in the ``reel`` frame [m].

    Returns:
        ``(r [m], elevation [rad] above the x-y plane, azimuth [rad] from +x toward +y)``.
        A point at the origin gives ``(0, 0, 0)``.
    """
    x, y, z = (float(v) for v in np.asarray(p, dtype=float).reshape(3))
    r = math.sqrt(x * x + y * y + z * z)
    if r < 1e-12:
        return 0.0, 0.0, 0.0
    return r, math.asin(max(-1.0, min(1.0, z / r))), math.atan2(y, x)


def point_from_spherical(r: float, elevation: float, azimuth: float) -> np.ndarray:
    """Inverse of :func:`spherical_from_point` (the straight tether, Eq. 1 in REP-103) [m]."""
    c = math.cos(elevation)
    return np.array([r * c * math.cos(azimuth), r * c * math.sin(azimuth), r * math.sin(elevation)])


def catenary_parameter(horizontal_tension: float, rho: float = 0.0061, g: float = 9.81) -> float:
    """Catenary parameter ``a = H / (ρ g)`` [m] from the horizontal tension ``H`` [N].

    ``rho`` is the tether's linear density [kg/m], ``g`` gravity [m/s²]. A non-positive or
    non-finite ``H`` gives ``inf`` (treat the tether as straight).
    """
    if not (math.isfinite(horizontal_tension) and horizontal_tension > 0 and rho > 0 and g > 0):
        return math.inf
    return horizontal_tension / (rho * g)


def _sinhc(u: float) -> float:
    """sinh(u)/u, accurate for small u."""
    if abs(u) < 1e-4:
        return 1.0 + u * u / 6.0
    return math.sinh(u) / u


def general_arc_length(span: float, rise: float, a: float) -> float:
    """Arc length [m] of the catenary of parameter ``a`` [m] through two points.

    Args:
        span: horizontal distance between the points [m] (>= 0).
        rise: height difference [m].
        a: catenary parameter [m]; ``inf`` gives the chord.

    Uses ``S = sqrt(rise² + (2a sinh(span / 2a))²)``, written with ``sinh(u)/u`` so it stays exact
    as ``a → ∞`` (no cancellation).
    """
    span = abs(float(span))
    if not math.isfinite(a) or a <= 0:
        return math.hypot(span, rise)
    u = span / (2.0 * a)
    if u > 350.0:  # sinh overflows; the tether would be absurdly long anyway
        return math.inf
    return math.hypot(rise, span * _sinhc(u))


def vertex_catenary_parameter(span: float, rise: float) -> float:
    """Parameter ``a`` [m] of the catenary with its vertex at the reel through a point ``span``
    [m] away horizontally and ``rise`` [m] above the reel: ``rise = a (cosh(span / a) − 1)``,
    solved by bisection on log a. NaN for points the model cannot describe (at or below the
    reel's height, straight above it, or not finite)."""
    span = abs(float(span))
    rise = float(rise)
    if not (math.isfinite(span) and math.isfinite(rise)) or span < 1e-9 or rise <= 1e-9:
        return math.nan

    def height(a: float) -> float:
        return a * math.expm1(span / a) / 2.0 + a * math.expm1(-span / a) / 2.0  # a(cosh−1)

    lo, hi = span / 700.0, span * 1e6   # height(lo) huge, height(hi) ~ 0
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        if height(mid) > rise:
            lo = mid
        else:
            hi = mid
        if hi / lo < 1.0 + 1e-12:
            break
    return math.sqrt(lo * hi)


def paper_arc_length(span: float, rise: float) -> float:
    """The paper's desired arc length (Eq. 18) for a target at ``span`` [m], ``rise`` [m].

    The published model puts the catenary's vertex at the reel: ``rise = a (cosh(span/a) − 1)``
    (:func:`vertex_catenary_parameter`); this returns ``S = a sinh(span / a)``. Targets the
    model cannot describe (at or below the reel's height, or straight above it) get the chord.
    """
    a = vertex_catenary_parameter(span, rise)
    if math.isnan(a):
        return math.hypot(float(span), float(rise))
    return a * math.sinh(abs(float(span)) / a)


def vertex_arc_length(span: float, rise: float) -> float:
    """Arc length [m] of the catenary with its vertex at the reel through a point ``span`` [m]
    away horizontally and ``rise`` [m] above the reel.

    ``rise = a (cosh(span / a) − 1)`` is solved for ``a`` and ``S = sqrt(rise² + 2 a rise)``
    (= ``a sinh(span / a)``). The tether then leaves the reel horizontally, as the published model
    assumes; it is what ``catenary`` flies on in the paper-grid experiment's ground station (the
    same curve as :func:`paper_arc_length`, which it calls). Points at or below the reel's height,
    or straight above it, get the chord.
    """
    return paper_arc_length(span, rise)


def desired_arc_length(target_reel: np.ndarray, model: str = "general",
                       horizontal_tension: float | None = None,
                       rho: float = 0.0061, g: float = 9.81) -> float:
    """Tether arc length [m] to pay out for a UAV at ``target_reel`` (reel frame, [m]).

    Args:
        target_reel: target in the reel frame [m].
        model: ``"paper"`` / ``"vertex"`` (Eq. 18, vertex at the reel), ``"general"`` (catenary
            of the given horizontal tension through reel and target) or ``"straight"`` (the
            chord). ``"measured"`` has no geometric value: it gives the chord here (the navigator
            takes the caller's arc length instead).
        horizontal_tension: horizontal tether tension [N] for ``"general"``; None = straight.
        rho: tether linear density [kg/m].
        g: gravity [m/s²].
    """
    if model not in ARC_MODELS:
        raise ValueError(f"model must be one of {ARC_MODELS}, got {model!r}")
    p = np.asarray(target_reel, dtype=float).reshape(3)
    span = math.hypot(p[0], p[1])
    rise = float(p[2])
    if model in ("straight", "measured"):
        return math.hypot(span, rise)
    if model in ("paper", "vertex"):
        return paper_arc_length(span, rise)
    a = catenary_parameter(horizontal_tension if horizontal_tension is not None else math.nan, rho, g)
    return general_arc_length(span, rise, a)



def catenary_reel_length(end_reel: np.ndarray, horizontal_tension: float, slack: float = 0.0) -> float:
    """The length [m] a length-mode reel pays out so that a tether ending at ``end_reel`` (the
    attachment point in the reel frame [m]) hangs at ``horizontal_tension`` [N]: the general
    catenary's arc, times ``1 + slack`` [-]. The one rule of the navigation node's
    ``length_source: catenary`` and of a mission's initial length."""
    return desired_arc_length(end_reel, "general", horizontal_tension) * (1.0 + slack)


def catenary_reel_tension(end_reel: np.ndarray, horizontal_tension: float, rho: float = 0.0061,
                          g: float = 9.81) -> float:
    """Tension [N] at the reel of the general catenary through the reel and ``end_reel`` (the
    tether's end in the reel frame [m]) at ``horizontal_tension`` [N], for a tether of ``rho``
    [kg/m] under ``g`` [m/s²]: ``H cosh((x_r − x_0) / a)``, ``x_0`` the vertex. NaN when the end
    is (nearly) straight above the reel or the tension is not positive."""
    p = np.asarray(end_reel, dtype=float).reshape(3)
    span, rise = math.hypot(p[0], p[1]), float(p[2])
    a = catenary_parameter(horizontal_tension, rho, g)
    if not (math.isfinite(span) and math.isfinite(rise)) or span < 1e-6 or not horizontal_tension > 0:
        return math.nan
    if not math.isfinite(a):
        return float(horizontal_tension) * math.hypot(1.0, rise / span)
    u = span / (2.0 * a)
    if u > 350.0:
        return math.nan
    # rise = 2 a sinh(u) sinh(m / a), m = span / 2 - x_0: the reel's slope is sinh((m - span / 2) / a)
    m = a * math.asinh(rise / (2.0 * a * math.sinh(u)))
    return float(horizontal_tension) * math.cosh((m - span / 2.0) / a)


@dataclass(frozen=True)
class TensionTrimParams:
    """Options of :class:`TensionTrim`.

    Attributes:
        gain: trim rate per unit of ``ln(T_measured / T_reference)`` [m/s]; 0 turns the trim off.
        max_in: largest trim below the arc (reeled in) [m].
        max_out: largest trim beyond the arc (paid out) [m]; 0 (the default): the trim only
            takes up slack, so the UAV is never held back by more than ``max_in`` short of the
            arc to its target (a trim that also paid out fought the UAV's position loop in the
            demo: the tension swung between 0 and 7 N).
        filter_tau: time constant of the low-pass on the measured tension [s].
        min_tension: floor of the filtered tension in the logarithm [N] (a slack tether reads
            about zero).
        stale_timeout: a tension older than this freezes the trim [s].
    """

    gain: float = 0.0
    max_in: float = 0.1
    max_out: float = 0.0
    filter_tau: float = 0.2
    min_tension: float = 0.01
    stale_timeout: float = 0.5

    def __post_init__(self) -> None:
        for name in ("gain", "max_in", "max_out", "filter_tau"):
            validate.number(getattr(self, name), f"TensionTrimParams.{name}", nonneg=True)
        for name in ("min_tension", "stale_timeout"):
            validate.number(getattr(self, name), f"TensionTrimParams.{name}", positive=True)


class TensionTrim:
    """A slow correction [m] of a length-mode reel's command from the reel's load cell.

    The arc length of the design catenary sets the reel's length; near taut, a centimetre of
    difference between where that arc ends (the target) and where the UAV is swings the tension
    between a slack tether and several newtons. The trim integrates ``gain · ln(T / T_ref)``: it
    reels in while the tether is lighter than the design catenary's reel tension ``T_ref`` and
    pays out while it is heavier, within ``[-max_in, max_out]``. The logarithm keeps the rate bounded over the
    two decades of tension a near-taut tether covers. What a winch with a length feed-forward and
    a tension trim does; the target tension, not a cap on length, so the UAV is never held back
    by more than the design tension.
    """

    def __init__(self, params: TensionTrimParams | None = None) -> None:
        self.params = params or TensionTrimParams()
        self.trim = 0.0
        self._filtered: float | None = None
        self._measured: tuple[float, float] | None = None
        self._last_stamp: float | None = None

    def on_tension(self, stamp: float, tension_n: float) -> None:
        """A reel tension reading [N] at ``stamp`` [s]; non-finite or negative ones are ignored."""
        if math.isfinite(tension_n) and tension_n >= 0:
            self._measured = (float(stamp), float(tension_n))

    def update(self, stamp: float, reference_n: float) -> float:
        """The trim [m] at ``stamp`` [s] toward the reel tension ``reference_n`` [N] (held when
        the reference is not finite or the reading is stale or missing)."""
        p = self.params
        dt = 0.0 if self._last_stamp is None else max(0.0, stamp - self._last_stamp)
        self._last_stamp = stamp
        m = self._measured
        if p.gain <= 0 or m is None or stamp - m[0] > p.stale_timeout or not (
                math.isfinite(reference_n) and reference_n > 0):
            return self.trim
        if self._filtered is None:
            self._filtered = m[1]
        else:
            alpha = 1.0 if p.filter_tau <= 0 else dt / (p.filter_tau + dt)
            self._filtered += alpha * (m[1] - self._filtered)
        ratio = max(self._filtered, p.min_tension) / max(reference_n, p.min_tension)
        self.trim = min(max(self.trim + p.gain * math.log(ratio) * dt, -p.max_in), p.max_out)
        return self.trim

    def reset(self) -> None:
        """Forget the trim and the filter."""
        self.trim = 0.0
        self._filtered = None
        self._last_stamp = None


@dataclass(frozen=True)
class TetherNavParams:
    """Options of :class:`TetherNavigator`.

    Attributes:
        length_gains: PID on the chord length error ``r_d − r`` [m → m of set-point correction].
        elevation_gains: PID on ``θ_d − θ`` [rad → rad of set-point correction].
        azimuth_gains: PID on ``φ_d − φ`` (wrapped) [rad → rad of set-point correction].
        arc_model: ``"general"``, ``"paper"``, ``"vertex"``, ``"straight"`` (see
            :func:`desired_arc_length`) or ``"measured"`` (the arc length passed to
            :meth:`TetherNavigator.update` each step; held while it is not finite).
        length_from: ``"setpoint"`` (default: the arc of the corrected set point) or
            ``"target"`` (the arc of the target itself, the desired value of Eq. 21; the loops
            then move only the UAV's set point).
        horizontal_tension: default horizontal tension [N] for the ``general`` arc model when the
            caller gives none.
        slack: extra tether paid out beyond the desired arc length [m].
        min_length: shortest reel length command [m].
        max_length: longest reel length command [m].
        min_elevation: lowest elevation set point [rad] (keeps the UAV off the floor plane).
        max_speed: limit of the set point's rate, the velocity command [m/s].
        rho: tether linear density [kg/m].
        g: gravity [m/s²].
    """

    length_gains: PIDGains = field(default_factory=lambda: PIDGains(kp=0.0, ki=0.6, out_min=-1.0, out_max=1.0))
    elevation_gains: PIDGains = field(default_factory=lambda: PIDGains(kp=0.0, ki=0.6, out_min=-0.6, out_max=0.6))
    azimuth_gains: PIDGains = field(default_factory=lambda: PIDGains(kp=0.0, ki=0.6, out_min=-0.6, out_max=0.6))
    arc_model: str = "general"
    length_from: str = "setpoint"
    horizontal_tension: float = 1.0
    slack: float = 0.0
    min_length: float = 0.2
    max_length: float = 10.0
    min_elevation: float = math.radians(-10.0)
    max_speed: float = 1.0
    rho: float = 0.0061
    g: float = 9.81

    def __post_init__(self) -> None:
        if self.arc_model not in ARC_MODELS:
            raise ValueError(f"TetherNavParams.arc_model must be one of {ARC_MODELS}, got {self.arc_model!r}")
        if self.length_from not in LENGTH_FROM:
            raise ValueError(f"TetherNavParams.length_from must be one of {LENGTH_FROM}, got {self.length_from!r}")
        if not (0 < self.min_length <= self.max_length):
            raise ValueError("TetherNavParams: need 0 < min_length <= max_length")
        if self.max_speed <= 0:
            raise ValueError("TetherNavParams.max_speed must be > 0")


@dataclass(frozen=True)
class TetherNavCommand:
    """What :meth:`TetherNavigator.update` returns.

    Attributes:
        reel_length_cmd: reel length command [m].
        setpoint_reel: UAV position set point in the reel frame [m].
        velocity_reel: UAV velocity command in the reel frame [m/s] (the set point's rate).
        desired: ``(r_d [m], θ_d [rad], φ_d [rad], S_d [m])`` from Eq. 21 / Eq. 18.
        errors: ``(r_d − r [m], θ_d − θ [rad], φ_d − φ [rad])`` on the corrected values.
        status: ``"ok"`` or why the command is held / limited.
    """

    reel_length_cmd: float
    setpoint_reel: np.ndarray
    velocity_reel: np.ndarray
    desired: tuple[float, float, float, float]
    errors: tuple[float, float, float]
    status: str


class TetherNavigator:
    """Three PID loops (chord length, elevation, azimuth) on the localizer's corrected values.

    Each loop's output is a correction added to its desired value; the corrected
    ``(r, θ, φ)`` is the UAV's set point, and the reel pays out the desired arc length of that set
    point (plus slack). With integral action the estimate converges to the target even though the
    UAV's own position controller (and the tether's pull) would leave it off.
    """

    def __init__(self, params: TetherNavParams | None = None) -> None:
        self.params = params or TetherNavParams()
        self._pids = (PID(self.params.length_gains), PID(self.params.elevation_gains),
                      PID(self.params.azimuth_gains))
        self._last_sp: np.ndarray | None = None
        self._last_stamp: float | None = None
        self._target: np.ndarray | None = None
        self._measured_arc: float | None = None

    def reset(self) -> None:
        """Forget integrators and the last set point (call on a new target)."""
        for pid in self._pids:
            pid.reset()
        self._last_sp = None
        self._last_stamp = None

    def update(self, stamp: float, target_reel: np.ndarray, estimate_reel: np.ndarray,
               horizontal_tension: float | None = None, arc_length: float | None = None) -> TetherNavCommand:
        """One control step.

        Args:
            stamp: time [s].
            target_reel: target point in the reel frame [m].
            estimate_reel: the localizer's corrected UAV position in the reel frame [m]; NaN
                entries mean "no valid estimate" and hold the loops.
            horizontal_tension: current horizontal tether tension [N] for the ``general`` arc
                model (None: :attr:`TetherNavParams.horizontal_tension`).
            arc_length: the arc length [m] to pay out for the ``measured`` arc model (ignored by
                the others); None or NaN holds the last finite one (the target's chord until
                there is one).
        """
        p = self.params
        target = np.asarray(target_reel, dtype=float).reshape(3)
        if not np.all(np.isfinite(target)):
            raise ValueError(f"target_reel must be finite, got {target}")
        if self._target is None or not np.allclose(self._target, target):
            self.reset()
            self._target = target.copy()
        r_d, th_d, ph_d = spherical_from_point(target)
        h = p.horizontal_tension if horizontal_tension is None or not math.isfinite(horizontal_tension) \
            else horizontal_tension
        s_d = desired_arc_length(target, p.arc_model, h, p.rho, p.g)
        est = np.asarray(estimate_reel, dtype=float).reshape(3)
        status = "ok"
        if np.all(np.isfinite(est)) and np.linalg.norm(est) > 1e-6:
            r, th, ph = spherical_from_point(est)
            errors = (r_d - r, th_d - th, tf.wrap_angle(ph_d - ph))
            corr = [pid.update(e, stamp) for pid, e in zip(self._pids, errors)]
            if any(pid.saturated for pid in self._pids):
                status = "correction saturated"
        else:
            errors = (math.nan, math.nan, math.nan)
            corr = [pid.last_output for pid in self._pids]
            status = "no valid estimate, corrections held"
        r_sp = min(max(r_d + corr[0], p.min_length), p.max_length)
        th_sp = min(max(th_d + corr[1], p.min_elevation), math.pi / 2)
        ph_sp = ph_d + corr[2]
        sp = point_from_spherical(r_sp, th_sp, ph_sp)
        if p.arc_model == "measured":
            if arc_length is not None and math.isfinite(arc_length) and arc_length > 0:
                self._measured_arc = float(arc_length)
            elif status == "ok":
                status = "no measured arc length, last one held"
            length_cmd = (self._measured_arc if self._measured_arc is not None else r_d) + p.slack
            s_d = length_cmd - p.slack
        else:
            where = sp if p.length_from == "setpoint" else target
            length_cmd = desired_arc_length(where, p.arc_model, h, p.rho, p.g) + p.slack
        if not math.isfinite(length_cmd):
            length_cmd = p.max_length
            status = "arc length not finite, max length"
        length_cmd = min(max(length_cmd, p.min_length), p.max_length)
        vel = np.zeros(3)
        if self._last_sp is not None and self._last_stamp is not None and stamp > self._last_stamp:
            vel = (sp - self._last_sp) / (stamp - self._last_stamp)
            speed = float(np.linalg.norm(vel))
            if speed > p.max_speed:
                vel *= p.max_speed / speed
        self._last_sp, self._last_stamp = sp, stamp
        return TetherNavCommand(length_cmd, sp, vel, (r_d, th_d, ph_d, s_d), errors, status)
