"""The localizer node's logic without ROS: pairing tether readings with IMU and odometry by stamp,
staleness, the calls into :func:`tether_localizer.estimate` and the composition into ``odom``.

:class:`LocalizerCore` is what ``tether_localizer.node`` wraps; it never imports rclpy and is
tested in-process.
"""

from __future__ import annotations

import math
from bisect import bisect_left, bisect_right
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from marsupial_core.tether import TETHER_JOINTS, decode_tether_state
from marsupial_core.transforms import quat_conjugate, quat_multiply

from tether_localizer._common import QUAT_NORM2_TOL
from tether_localizer.estimate import METHODS, estimate
from tether_localizer.params import LocalizerParams, SensorNoise

#: the JointState joint names of a tether reading (one home: marsupial_core.tether)
TETHER_NAMES = TETHER_JOINTS
#: [rad^2] the orientation variance published when the orientation is not measured (no IMU, or an
#: IMU quaternion that is zero, NaN, inf or not of unit length): "unknown", never 1e-4 rad^2
UNKNOWN_ROTATION_VARIANCE = 1.0e6
#: default bound [s] on how far ahead of the node's clock a stamp may be before the message is
#: dropped (counted ``future``): a clock skew or a sim /clock lagging a few steps passes, a reading
#: stamped 100 s ahead never blocks the pairing queue
DEFAULT_MAX_FUTURE = 0.5
#: default bound on the readings waiting for their IMU/odometry partner (oldest dropped, counted)
DEFAULT_MAX_PENDING = 500


def unit_quaternion(q) -> np.ndarray | None:
    """``q`` (x, y, z, w) normalised when it is a usable attitude -- four finite numbers with
    ``|q|^2`` within the estimators' tolerance of 1 -- else None (zero, NaN, inf, twice unit...)."""
    try:
        a = np.asarray(q, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return None
    if a.shape != (4,) or not np.isfinite(a).all():
        return None
    with np.errstate(over="ignore"):
        n2 = float(a @ a)
    if not abs(n2 - 1.0) <= QUAT_NORM2_TOL:
        return None
    return a / math.sqrt(n2)


# --------------------------------------------------------------------------- pure helpers


@dataclass
class StampBuffer:
    """Recent ``(stamp [s], value)`` samples of one input, for nearest-stamp pairing.

    Stamps are judged against the node's clock ``now`` [s] handed to :meth:`push`: a sample
    stamped more than ``max_future`` [s] ahead of it, or a non-finite stamp, is dropped and
    counted (``future`` / ``bad_stamp``), so one bad stamp never poisons :attr:`newest`. Samples
    are kept sorted by stamp (an out-of-order one is inserted in place), so :meth:`nearest` is a
    binary search, not a scan.
    """

    maxlen: int = 200
    received: int = 0
    last_arrival: float = -math.inf  # node clock [s] at the last accepted arrival
    max_future: float = DEFAULT_MAX_FUTURE
    future: int = 0      # samples dropped: stamped ahead of the node clock by > max_future
    bad_stamp: int = 0   # samples dropped: NaN / inf stamp
    _stamps: list = field(default_factory=list, repr=False)
    _values: list = field(default_factory=list, repr=False)

    def push(self, stamp: float, value: Any, now: float) -> bool:
        """Keep one sample; False (and counted) when its stamp is unusable against ``now``."""
        if not math.isfinite(stamp):
            self.bad_stamp += 1
            return False
        if math.isfinite(now) and stamp > now + self.max_future:
            self.future += 1
            return False
        if not self._stamps or stamp >= self._stamps[-1]:
            self._stamps.append(stamp)
            self._values.append(value)
        else:
            i = bisect_right(self._stamps, stamp)
            self._stamps.insert(i, stamp)
            self._values.insert(i, value)
        if len(self._stamps) > self.maxlen:   # the oldest stamps go
            del self._stamps[0], self._values[0]
        self.received += 1
        self.last_arrival = now
        return True

    @property
    def items(self) -> list[tuple[float, Any]]:
        """The kept ``(stamp, value)`` samples, oldest stamp first."""
        return list(zip(self._stamps, self._values))

    @property
    def newest(self) -> float:
        """Newest stamp [s] (-inf when empty)."""
        return self._stamps[-1] if self._stamps else -math.inf

    def nearest(self, stamp: float, max_skew: float):
        """The value nearest to ``stamp`` within ``max_skew`` [s] (the later one on a tie), or None."""
        st = self._stamps
        i = bisect_left(st, stamp)
        best, best_dt = None, max_skew
        for j in (i - 1, i):
            if 0 <= j < len(st):
                dt = abs(st[j] - stamp)
                if dt <= best_dt:
                    best, best_dt = self._values[j], dt
        if i < len(st):   # equal stamps further right: the later one, as on a tie
            k = bisect_right(st, st[i]) - 1
            if k != i and abs(st[k] - stamp) <= best_dt:
                best = self._values[k]
        return best


@dataclass(frozen=True)
class TetherReading:
    """One tether reading: ``stamp`` [s], ``length`` [m], ``elevation``/``azimuth`` [rad],
    ``tension`` [N] (NaN = not measured); ``stamp_ns`` the exact stamp [ns] (copied to the poses)."""

    stamp: float
    length: float
    elevation: float
    azimuth: float
    tension: float = math.nan
    stamp_ns: int | None = None


def parse_tether_state(names: list[str], position: list[float], effort: list[float],
                       stamp: float, stamp_ns: int | None = None) -> TetherReading:
    """Read a ``JointState`` by joint name (order-free; the layout is
    :func:`marsupial_core.tether.decode_tether_state`'s) and stamp it. Raises ValueError naming
    what is missing."""
    r = decode_tether_state(names, position, effort)
    return TetherReading(stamp, r.length, r.elevation, r.azimuth, r.tension,
                         int(round(stamp * 1e9)) if stamp_ns is None else stamp_ns)


@dataclass
class Counters:
    """What happened to the tether readings (reported on /diagnostics).

    Every reading handed to :meth:`LocalizerCore.add_tether` ends in exactly one of
    ``published_reel`` (a pose came out), ``unpaired_imu``, ``attitude_no_odom`` (the attitude
    needs odometry and there is none), ``stale``, ``future``, ``bad_stamp``, ``overflow``,
    ``invalid`` (no estimate), or is still pending. ``no_odom`` counts both the
    ``attitude_no_odom`` drops and the reel poses that had no odometry for ``/uav/pose``.
    ``bad_quaternion`` counts readings whose IMU orientation was unusable: the orientation is
    published as unknown (:data:`UNKNOWN_ROTATION_VARIANCE`, ``orientation_known`` False).
    """

    readings: int = 0
    published_reel: int = 0
    published_odom: int = 0
    unpaired_imu: int = 0
    no_odom: int = 0
    stale: int = 0
    future: int = 0          # tether readings stamped > max_future ahead of the node clock
    overflow: int = 0        # readings dropped because max_pending were already waiting
    invalid: int = 0
    bad_message: int = 0
    bad_stamp: int = 0       # tether readings with a NaN / inf stamp
    attitude_no_odom: int = 0
    bad_quaternion: int = 0  # IMU orientation zero / NaN / inf / not unit: published as unknown
    last_status: str = "none"
    last_output: float = -math.inf   # node clock [s] when the last pose came out


class LocalizerCore:
    """The node's logic without ROS: pairing, staleness, conversion and the calls into the cores.

    ``process(now)`` returns the poses to publish as dicts; the node turns them into messages.
    """

    def __init__(self, method: str, max_skew: float, stale_timeout: float, params: LocalizerParams,
                 noise: SensorNoise, mount, imu_reference: str = "reel", use_tension: bool = True,
                 floor_z: float | None = math.nan, max_future: float | None = None,
                 max_pending: int = DEFAULT_MAX_PENDING) -> None:
        """Args (units): ``max_skew`` [s] the largest stamp difference of a pairing, and the
        longest a reading waits for a partner past its own stamp on the node clock;
        ``stale_timeout`` [s] a reading older than this on the node clock is dropped;
        ``max_future`` [s] a stamp further ahead of the node clock is dropped (counted
        ``future``, never waited for; None = ``stale_timeout``, a symmetric window); ``max_pending`` readings waiting at most (oldest dropped,
        counted ``overflow``). So a reading waits at most ``max_future + max_skew`` [s].

        Raises:
            ValueError: a parameter out of range, naming it.
        """
        if method not in METHODS:
            raise ValueError(f"parameter method: expected one of {METHODS}, got {method!r}")
        if imu_reference not in ("odom", "reel"):
            raise ValueError(f"parameter imu_reference: expected 'odom' or 'reel', got {imu_reference!r}")
        for name, v in (("max_skew", max_skew), ("stale_timeout", stale_timeout)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"parameter {name}: must be a finite number > 0 [s], got {v!r}")
        if max_future is None:
            max_future = stale_timeout
        if not (isinstance(max_future, (int, float)) and math.isfinite(max_future) and max_future >= 0):
            raise ValueError(f"parameter max_future: must be a finite number >= 0 [s], got {max_future!r}")
        if not (isinstance(max_pending, int) and not isinstance(max_pending, bool) and max_pending >= 1):
            raise ValueError(f"parameter max_pending: must be an integer >= 1, got {max_pending!r}")
        if not isinstance(params, LocalizerParams):
            raise ValueError(f"params: expected LocalizerParams, got {type(params).__name__}")
        if not isinstance(noise, SensorNoise):
            raise ValueError(f"noise: expected SensorNoise, got {type(noise).__name__}")
        self.method = method
        self.max_skew = float(max_skew)
        self.stale_timeout = float(stale_timeout)
        self.max_future = float(max_future)
        self.max_pending = max_pending
        self.params = params
        self.noise = noise
        self.mount = mount
        self.imu_reference = imu_reference
        self.use_tension = use_tension
        if floor_z is not None and not (floor_z <= 0.0 or math.isnan(floor_z)):
            raise ValueError(f"parameter floor_z: must be <= 0 m (the floor's height in the reel "
                             f"frame) or NaN (from the reel mount), got {floor_z!r}")
        self.floor_z_param = floor_z
        self.pending: deque[TetherReading] = deque()
        self.imu = StampBuffer(max_future=self.max_future)
        self.odom = StampBuffer(max_future=self.max_future)
        self.counters = Counters()
        self.last_tether_arrival = -math.inf
        self.odom_frame = "odom"

    @property
    def floor_z(self) -> float | None:
        """The floor's height in the reel frame [m] handed to the estimator: the parameter when
        it is a number, else minus the reel's height above ``base_link`` (which is on the ground)
        from the mount; None when the floor is switched off (parameter None)."""
        if self.floor_z_param is None:
            return None
        if math.isfinite(self.floor_z_param):
            return self.floor_z_param
        return min(-float(self.mount.translation[2]), 0.0)

    @property
    def needs_imu(self) -> bool:
        return self.method != "straight"

    def add_tether(self, reading: TetherReading, now: float) -> bool:
        """Queue one reading, judged against the node clock ``now`` [s]: a NaN / inf stamp, a
        stamp more than ``max_future`` ahead or ``stale_timeout`` behind is dropped and counted
        (never waited for). False when dropped."""
        c = self.counters
        c.readings += 1
        self.last_tether_arrival = now
        if not math.isfinite(reading.stamp):
            c.bad_stamp += 1
            return False
        if math.isfinite(now):
            if reading.stamp > now + self.max_future:
                c.future += 1
                return False
            if now - reading.stamp > self.stale_timeout:
                c.stale += 1
                return False
        self.pending.append(reading)
        while len(self.pending) > self.max_pending:
            self.pending.popleft()
            c.overflow += 1
        return True

    @property
    def max_wait(self) -> float:
        """The longest [s] on the node clock a queued reading can wait for a partner."""
        return self.max_future + self.max_skew

    def _attitude_in_reel(self, q_imu, odom) -> np.ndarray | None:
        """The (unit) IMU attitude in the reel frame, or None when it needs odometry and none
        matched. ``q_imu`` must already be a unit quaternion (:func:`unit_quaternion`)."""
        if self.imu_reference == "reel":
            return np.asarray(q_imu, dtype=float)
        if odom is None:
            return None
        q_odom_reel = quat_multiply(odom.quaternion, self.mount.quaternion)
        return quat_multiply(quat_conjugate(q_odom_reel), q_imu)

    def _reel_attitude(self, odom) -> np.ndarray | None:
        """Orientation of the reel frame in the gravity-aligned ``odom`` frame (REP-105), or None
        when the reel is level (the estimators' fast path). Without odometry the carrier is taken
        as level and only the mount's roll/pitch counts."""
        q = self.mount.quaternion if odom is None else quat_multiply(odom.quaternion, self.mount.quaternion)
        up_z = 1.0 - 2.0 * (q[0] * q[0] + q[1] * q[1])   # reel z axis . gravity-up
        return None if up_z > 1.0 - 1e-12 else np.asarray(q, dtype=float)

    def process(self, now: float) -> list[dict]:
        """Handle every pending reading that can be handled now; returns poses to publish."""
        from ugv_carrier.composition import compose_position

        out: list[dict] = []
        waiting: deque[TetherReading] = deque()
        # readings are judged one by one: a reading still waiting for its partner never holds
        # back the ones behind it (each waits at most max_skew past its stamp on the node clock)
        try:
            while self.pending:
                r = self.pending.popleft()
                if now - r.stamp > self.stale_timeout:
                    self.counters.stale += 1
                    continue
                # a sample at or after the reading's stamp may still come and match it better: wait
                # for it, but never longer than max_skew past the stamp on the node's clock
                settled = now >= r.stamp + self.max_skew
                q_imu = None
                if self.needs_imu:
                    q_imu = self.imu.nearest(r.stamp, self.max_skew)
                    if q_imu is None or (self.imu.newest < r.stamp and not settled):
                        if q_imu is None and (self.imu.newest > r.stamp + self.max_skew or settled):
                            self.counters.unpaired_imu += 1  # no IMU sample can match any more
                            continue
                        if q_imu is None or not settled:
                            waiting.append(r)  # wait for the IMU
                            continue
                odom = self.odom.nearest(r.stamp, self.max_skew)
                odom_flowing = self.odom.received and now - self.odom.last_arrival <= self.stale_timeout
                if odom_flowing and self.odom.newest < r.stamp and not settled:
                    waiting.append(r)  # odometry is flowing and a better sample may still come
                    continue
                q_reel = None
                bad_q = False
                if self.needs_imu:
                    q_unit = unit_quaternion(q_imu)
                    if q_unit is None:
                        bad_q = True   # the estimator gets "no attitude" (its bad-quaternion path)
                    else:
                        q_reel = self._attitude_in_reel(q_unit, odom)
                        if q_reel is None:
                            self.counters.no_odom += 1  # attitude needs odometry (imu_reference odom)
                            self.counters.attitude_no_odom += 1
                            continue
                tension = r.tension if (self.use_tension and math.isfinite(r.tension)) else None
                est = estimate(self.method, r.length, r.elevation, r.azimuth,
                               None if q_reel is None else tuple(q_reel), tension, self.params, self.noise,
                               reel_attitude=self._reel_attitude(odom), floor_z=self.floor_z)
                self.counters.last_status = str(est.status_words())
                if bad_q:
                    self.counters.bad_quaternion += 1
                if not bool(est.valid):
                    self.counters.invalid += 1
                    continue
                p = np.asarray(est.position, dtype=float)
                c = np.asarray(est.covariance, dtype=float)
                rot_var = UNKNOWN_ROTATION_VARIANCE if q_reel is None else self.noise.lean_rad ** 2
                q_out = np.array([0.0, 0.0, 0.0, 1.0]) if q_reel is None else q_reel
                known = q_reel is not None
                out.append({"frame": "reel", "stamp": r.stamp, "stamp_ns": r.stamp_ns, "position": p, "quaternion": q_out,
                            "cov_position": c, "rot_var": rot_var, "orientation_known": known,
                            "status": self.counters.last_status})
                self.counters.published_reel += 1
                self.counters.last_output = now
                if odom is None:
                    self.counters.no_odom += 1
                    continue
                p_odom, c_odom = compose_position(odom, self.mount, p, c)
                q_odom = quat_multiply(quat_multiply(odom.quaternion, self.mount.quaternion), q_out)
                out.append({"frame": "odom", "stamp": r.stamp, "stamp_ns": r.stamp_ns,
                            "position": np.asarray(p_odom),
                            "quaternion": q_odom, "cov_position": np.asarray(c_odom),
                            "rot_var": rot_var, "orientation_known": known,
                            "status": self.counters.last_status, "odom_frame": self.odom_frame})
                self.counters.published_odom += 1
        finally:
            waiting.extend(self.pending)
            self.pending = waiting
        return out

    def input_health(self, now: float) -> list[tuple[str, str, str]]:
        """``(input, level 'ok'|'warn'|'error', message)`` for the diagnostics."""
        rows = []
        for name, last, needed, level in (
                ("tether", self.last_tether_arrival, True, "error"),
                ("imu", self.imu.last_arrival, self.needs_imu, "error"),
                ("odom", self.odom.last_arrival, True, "warn")):
            if not needed:
                rows.append((name, "ok", "not used by this method"))
            elif last == -math.inf:
                rows.append((name, level, "missing: nothing received"))
            elif now - last > self.stale_timeout:
                rows.append((name, level, f"stale: last message {now - last:.2f} s ago"))
            else:
                rows.append((name, "ok", "ok"))
        return rows

    def output_health(self, now: float, warn_age: float = 1.0,
                      error_age: float = 3.0) -> tuple[str, str]:
        """``(level 'ok'|'warn'|'error', message)`` judged on what comes *out*: while tether
        readings arrive (not stale), no pose for more than ``warn_age`` / ``error_age`` [s] on
        the node clock is a warning / an error naming where the readings went."""
        c = self.counters
        if self.last_tether_arrival == -math.inf or now - self.last_tether_arrival > self.stale_timeout:
            return "ok", "no readings arriving"
        since = now - c.last_output if c.last_output > -math.inf else math.inf
        if since <= warn_age:
            return "ok", "publishing"
        where = {k: getattr(c, k) for k in ("invalid", "unpaired_imu", "attitude_no_odom", "stale",
                                            "future", "bad_stamp", "overflow") if getattr(c, k)}
        why = ", ".join(f"{k} {v}" for k, v in where.items()) or "readings pending"
        age = "never" if since == math.inf else f"{since:.2f} s ago"
        return ("error" if since > error_age else "warn"), f"readings arrive but no pose (last {age}; {why})"
