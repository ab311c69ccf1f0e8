"""Differential-drive wheel odometry with a first-order pose covariance (pure numpy).

Kinematics (per encoder step, wheel angle increments ``dphi_l, dphi_r`` [rad]):

    ds_l = r * dphi_l,  ds_r = r * dphi_r                  wheel travel [m]
    ds   = (ds_r + ds_l) / 2,  dth = (ds_r - ds_l) / b     body travel [m], heading change [rad]
    x   += ds * sinc(dth/2) * cos(th + dth/2)               exact arc (constant curvature over the step)
    y   += ds * sinc(dth/2) * sin(th + dth/2)
    th  += dth

with ``sinc(a) = sin(a)/a``: the chord of the arc of length ``ds`` turning by ``dth``. This is exact
for any motion at constant wheel speeds between two readings (straight line, circle, spin in place),
unlike Euler integration.

Noise model (Siegwart & Nourbakhsh, "Introduction to Autonomous Mobile Robots", eq. 5.9): the two
wheel travels of one step are independent with variances proportional to the distance each wheel
rolled,

    var(ds_l) = k_l * |ds_l|,   var(ds_r) = k_r * |ds_r|     [m^2], k in [m^2/m]

and the pose covariance grows as ``P <- F_p P F_p^T + F_d diag(var) F_d^T`` with the exact Jacobians
of the arc update above. The planar odometry cannot observe z, roll and pitch; :meth:`OdomState.to_pose3d`
gives them constant, documented variances (floor flatness), see :class:`OdometryNoise`.
"""

from __future__ import annotations

import enum
import logging
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ugv_carrier.pose import Pose3D
from ugv_carrier.transforms import rpy_to_quat, wrap_angle

__all__ = ["DiffDriveParams", "OdometryNoise", "OdometryOptions", "OdomStatus", "OdomState",
           "WheelOdometry"]

_LOG = logging.getLogger(__name__)


@dataclass(frozen=True)
class DiffDriveParams:
    """Geometry of a differential (or skid-steer) base.

    Defaults are the PyBullet ``husky/husky.urdf`` that the project's sim drives (Clearpath Husky):
    wheel collision cylinder radius 0.17775 m, wheel joints at y = +-0.2854 m (track 0.5708 m).
    The real Husky's nominal values are radius 0.1651 m and track 0.555 m (``husky_control``); a
    skid-steer base turns less than its geometric track predicts, so calibrate ``track_width``
    (the *effective* track) on the base you run.

    Attributes:
        wheel_radius: wheel rolling radius [m], > 0.
        track_width: distance between the left and right wheel contact lines [m], > 0.
    """

    wheel_radius: float = 0.17775
    track_width: float = 0.5708

    def __post_init__(self) -> None:
        for name in ("wheel_radius", "track_width"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise ValueError(f"DiffDriveParams.{name} must be a finite number > 0, got {v!r}")


@dataclass(frozen=True)
class OdometryNoise:
    """Odometry noise model (see the module docstring).

    Attributes:
        k_left: variance growth of the left wheel travel per metre rolled [m^2/m], >= 0.
        k_right: same for the right wheel [m^2/m], >= 0.
        sigma_z: standard deviation of the (unobserved) base height in ``odom`` [m].
        sigma_roll_pitch: standard deviation of the (unobserved) roll and pitch [rad]; a flat
            indoor floor with a rigid base gives about 0.5 deg.

    Defaults: ``k = 2e-4 m^2/m`` means 1.4 cm standard deviation per wheel after 1 m, about 2 deg of
    heading after 1 m straight on the Husky track; calibrate on your base.
    """

    k_left: float = 2e-4
    k_right: float = 2e-4
    sigma_z: float = 0.005
    sigma_roll_pitch: float = 0.01

    def __post_init__(self) -> None:
        for name in ("k_left", "k_right", "sigma_z", "sigma_roll_pitch"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0):
                raise ValueError(f"OdometryNoise.{name} must be a finite number >= 0, got {v!r}")


@dataclass(frozen=True)
class OdometryOptions:
    """Input sanity limits of :class:`WheelOdometry`.

    Attributes:
        max_wheel_rate: fastest plausible wheel angular speed [rad/s]; an encoder increment larger
            than ``max_wheel_rate * dt + jump_tolerance`` is rejected as a jump (encoder reset,
            glitch) and the reference is re-based without moving the pose. Husky top speed
            1 m/s is 5.6 rad/s on the sim wheel; the default leaves a wide margin.
        jump_tolerance: extra wheel angle allowed per step on top of the rate bound [rad].
        twist_time_constant: the reported twist is the last step's increment over its ``dt``;
            steps shorter than this [s] are merged into the next for the twist (not the pose).
    """

    max_wheel_rate: float = 30.0
    jump_tolerance: float = 0.5
    twist_time_constant: float = 0.0

    def __post_init__(self) -> None:
        for name in ("max_wheel_rate", "jump_tolerance", "twist_time_constant"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0):
                raise ValueError(f"OdometryOptions.{name} must be a finite number >= 0, got {v!r}")


class OdomStatus(enum.Enum):
    """Outcome of the last :meth:`WheelOdometry.update`."""

    #: Increment integrated.
    OK = "ok"
    #: First reading: the reference angles are stored, the pose is the initial pose.
    INITIALIZED = "initialized"
    #: Not yet any reading.
    NO_DATA = "no data"
    #: A stamp or angle was NaN/inf: reading ignored.
    NON_FINITE_INPUT = "non-finite input"
    #: The stamp was older than the previous one (sim restart, clock jump): reference re-based,
    #: pose kept.
    TIME_BACKWARDS = "time went backwards"
    #: Same stamp as the previous reading: ignored (its increment is counted with the next one).
    DUPLICATE_STAMP = "duplicate stamp"
    #: Implausible encoder jump: reference re-based, pose kept, covariance unchanged.
    JUMP_REJECTED = "encoder jump rejected"


#: Statuses after which the state is still a valid odometry estimate.
_VALID = {OdomStatus.OK, OdomStatus.INITIALIZED, OdomStatus.DUPLICATE_STAMP}


@dataclass(frozen=True)
class OdomState:
    """Odometry estimate of ``base_link`` in ``odom`` after an update.

    Attributes:
        stamp_s: time of the last accepted reading [s] (NaN before any).
        x, y: position in ``odom`` [m].
        yaw: heading in ``odom`` [rad], wrapped to ``[-pi, pi)``.
        v: forward speed [m/s] over the last step (body frame x).
        w: yaw rate [rad/s] over the last step.
        covariance: ``(3, 3)`` covariance of ``(x, y, yaw)`` [m^2, m*rad, rad^2].
        twist_covariance: ``(2, 2)`` covariance of ``(v, w)`` over the last step.
        distance: total path length travelled by the base centre [m] (absolute value summed).
        status: outcome of the update that produced this state.
        rejected: how many readings have been rejected so far (any non-OK, non-initial status).
    """

    stamp_s: float
    x: float
    y: float
    yaw: float
    v: float
    w: float
    covariance: NDArray[np.float64]
    twist_covariance: NDArray[np.float64]
    distance: float
    status: OdomStatus
    rejected: int = 0
    noise: OdometryNoise = field(default_factory=OdometryNoise)

    @property
    def valid(self) -> bool:
        """True if the pose is a usable estimate (it stays usable after a rejected reading too;
        this tells whether the *last reading* was accepted)."""
        return self.status in _VALID

    def to_pose3d(self) -> Pose3D:
        """The pose as ``nav_msgs/Odometry.pose``: position ``(x, y, 0)``, quaternion of the yaw,
        6x6 covariance in REP-103 order ``(x, y, z, roll, pitch, yaw)``; z, roll and pitch get the
        constant planar variances of :class:`OdometryNoise`."""
        cov = np.zeros((6, 6))
        idx = [0, 1, 5]
        cov[np.ix_(idx, idx)] = self.covariance
        cov[2, 2] = self.noise.sigma_z ** 2
        cov[3, 3] = cov[4, 4] = self.noise.sigma_roll_pitch ** 2
        return Pose3D(np.array([self.x, self.y, 0.0]), rpy_to_quat(np.array([0.0, 0.0, self.yaw])), cov)

    def twist_covariance_6x6(self) -> NDArray[np.float64]:
        """``nav_msgs/Odometry.twist.covariance`` (body frame ``vx, vy, vz, wx, wy, wz``); the
        non-holonomic constraints (vy = vz = wx = wy = 0) get a small variance (1e-6)."""
        cov = np.diag([0.0, 1e-6, 1e-6, 1e-6, 1e-6, 0.0])
        idx = [0, 5]
        cov[np.ix_(idx, idx)] = self.twist_covariance
        return cov


def _sinc_half(a: float) -> tuple[float, float]:
    """``s(a) = sin(a/2)/(a/2)`` and its derivative ``ds/da``, stable near 0."""
    h = 0.5 * a
    if abs(h) < 1e-4:
        return 1.0 - h * h / 6.0, -a / 12.0
    s = math.sin(h) / h
    ds = (h * math.cos(h) - math.sin(h)) / (2.0 * h * h)
    return s, ds


class WheelOdometry:
    """Integrates wheel encoder angles into a pose of ``base_link`` in ``odom``.

    Never raises on bad readings: each :meth:`update` returns an :class:`OdomState` whose ``status``
    says what happened. Angles are absolute (unwrapped) encoder positions, as in
    ``sensor_msgs/JointState.position``; positive = the wheel rolls the base forward.
    """

    def __init__(self, params: DiffDriveParams | None = None, noise: OdometryNoise | None = None,
                 options: OdometryOptions | None = None, x0: float = 0.0, y0: float = 0.0,
                 yaw0: float = 0.0) -> None:
        """Args:
            params: base geometry (default: the sim Husky).
            noise: noise model (default :class:`OdometryNoise`).
            options: input sanity limits.
            x0, y0 [m], yaw0 [rad]: initial pose in ``odom`` (usually zero: ``odom`` is where the
                base started).
        """
        self.params = params or DiffDriveParams()
        self.noise = noise or OdometryNoise()
        self.options = options or OdometryOptions()
        for name, val in (("x0", x0), ("y0", y0), ("yaw0", yaw0)):
            if not math.isfinite(val):
                raise ValueError(f"WheelOdometry initial {name} must be finite, got {val!r}")
        self._x, self._y, self._yaw = float(x0), float(y0), float(wrap_angle(yaw0))
        self._cov = np.zeros((3, 3))
        self._tcov = np.zeros((2, 2))
        self._v = self._w = 0.0
        self._distance = 0.0
        self._ref: tuple[float, float, float] | None = None  # (stamp, left, right) of last accepted
        self._twist_acc = (0.0, 0.0, 0.0, 0.0, 0.0)  # (dt, ds, dth, var_l, var_r) pending for twist
        self._rejected = 0
        self._status = OdomStatus.NO_DATA

    # ------------------------------------------------------------------ state
    def state(self) -> OdomState:
        """The current estimate (status of the last update)."""
        return OdomState(
            stamp_s=self._ref[0] if self._ref else float("nan"), x=self._x, y=self._y, yaw=self._yaw,
            v=self._v, w=self._w, covariance=self._cov.copy(), twist_covariance=self._tcov.copy(),
            distance=self._distance, status=self._status, rejected=self._rejected, noise=self.noise)

    def reset(self, x: float = 0.0, y: float = 0.0, yaw: float = 0.0) -> None:
        """Set the pose [m, m, rad], zero the covariance, and forget the encoder reference."""
        self._x, self._y, self._yaw = float(x), float(y), float(wrap_angle(yaw))
        self._cov = np.zeros((3, 3))
        self._tcov = np.zeros((2, 2))
        self._v = self._w = 0.0
        self._ref = None
        self._twist_acc = (0.0, 0.0, 0.0, 0.0, 0.0)
        self._status = OdomStatus.NO_DATA

    def _reject(self, status: OdomStatus) -> OdomState:
        self._status = status
        self._rejected += 1
        _LOG.debug("wheel odometry: %s", status.value)
        return self.state()

    # ----------------------------------------------------------------- update
    def update(self, stamp_s: float, left_wheel_angle_rad: float, right_wheel_angle_rad: float) -> OdomState:
        """Integrate one encoder reading.

        Args:
            stamp_s: time of the reading [s] (ROS or sim time).
            left_wheel_angle_rad, right_wheel_angle_rad: absolute wheel angles [rad].

        Returns:
            The new :class:`OdomState`; its ``status`` tells whether the reading was used.
        """
        try:
            t, al, ar = float(stamp_s), float(left_wheel_angle_rad), float(right_wheel_angle_rad)
        except (TypeError, ValueError):
            return self._reject(OdomStatus.NON_FINITE_INPUT)
        if not (math.isfinite(t) and math.isfinite(al) and math.isfinite(ar)):
            return self._reject(OdomStatus.NON_FINITE_INPUT)
        if self._ref is None:
            self._ref = (t, al, ar)
            self._status = OdomStatus.INITIALIZED
            return self.state()
        t0, l0, r0 = self._ref
        dt = t - t0
        if dt < 0.0:
            self._ref = (t, al, ar)
            self._twist_acc = (0.0, 0.0, 0.0, 0.0, 0.0)
            return self._reject(OdomStatus.TIME_BACKWARDS)
        if dt == 0.0:
            self._status = OdomStatus.DUPLICATE_STAMP
            return self.state()
        dphi_l, dphi_r = al - l0, ar - r0
        bound = self.options.max_wheel_rate * dt + self.options.jump_tolerance
        if abs(dphi_l) > bound or abs(dphi_r) > bound:
            self._ref = (t, al, ar)
            self._twist_acc = (0.0, 0.0, 0.0, 0.0, 0.0)
            return self._reject(OdomStatus.JUMP_REJECTED)
        self._ref = (t, al, ar)
        if not self._integrate(dt, dphi_l, dphi_r):
            self._twist_acc = (0.0, 0.0, 0.0, 0.0, 0.0)
            return self._reject(OdomStatus.JUMP_REJECTED)   # overflow: absurd increment
        self._status = OdomStatus.OK
        return self.state()

    def _integrate(self, dt: float, dphi_l: float, dphi_r: float) -> bool:
        """Apply one increment; returns False (state untouched) if the result is not finite."""
        r, b = self.params.wheel_radius, self.params.track_width
        ds_l, ds_r = r * dphi_l, r * dphi_r
        ds = 0.5 * (ds_r + ds_l)
        dth = (ds_r - ds_l) / b
        s, s_p = _sinc_half(dth)
        chord = ds * s
        phi = self._yaw + 0.5 * dth
        c, sn = math.cos(phi), math.sin(phi)

        # Jacobians of (x, y, th)' w.r.t. the previous pose and w.r.t. (ds_l, ds_r).
        f_p = np.array([[1.0, 0.0, -chord * sn], [0.0, 1.0, chord * c], [0.0, 0.0, 1.0]])
        # d chord / d ds_r = s/2 + ds s'(dth) / b ; d chord / d ds_l = s/2 - ds s'(dth) / b
        dc_r = 0.5 * s + ds * s_p / b
        dc_l = 0.5 * s - ds * s_p / b
        dphi_r_ = 0.5 / b
        dphi_l_ = -0.5 / b
        f_d = np.array([
            [dc_l * c - chord * sn * dphi_l_, dc_r * c - chord * sn * dphi_r_],
            [dc_l * sn + chord * c * dphi_l_, dc_r * sn + chord * c * dphi_r_],
            [-1.0 / b, 1.0 / b],
        ])
        var_l = self.noise.k_left * abs(ds_l)
        var_r = self.noise.k_right * abs(ds_r)
        q = np.diag([var_l, var_r])
        with np.errstate(all="ignore"):
            cov = f_p @ self._cov @ f_p.T + f_d @ q @ f_d.T
            cov = 0.5 * (cov + cov.T)
        x, y, yaw = self._x + chord * c, self._y + chord * sn, self._yaw + dth
        if not (np.all(np.isfinite(cov)) and math.isfinite(x) and math.isfinite(y) and math.isfinite(yaw)
                and math.isfinite(self._distance + abs(ds))):
            return False
        self._cov = cov
        self._x, self._y, self._yaw = x, y, float(wrap_angle(yaw))
        self._distance += abs(ds)

        # Twist over the last step(s) (merged while shorter than twist_time_constant).
        adt, ads, adth, avl, avr = self._twist_acc
        adt, ads, adth, avl, avr = adt + dt, ads + ds, adth + dth, avl + var_l, avr + var_r
        if adt >= self.options.twist_time_constant:
            with np.errstate(all="ignore"):
                v, w = ads / adt, adth / adt
                g = np.array([[0.5, 0.5], [-1.0 / b, 1.0 / b]]) / adt
                tcov = g @ np.diag([avl, avr]) @ g.T
            if math.isfinite(v) and math.isfinite(w) and np.all(np.isfinite(tcov)):
                self._v, self._w, self._tcov = v, w, tcov
            self._twist_acc = (0.0, 0.0, 0.0, 0.0, 0.0)
        else:
            self._twist_acc = (adt, ads, adth, avl, avr)
        return True
