"""The localizer node's logic without ROS: pairing tether readings with IMU and odometry by stamp,
staleness, the calls into :func:`tether_localizer.estimate` and the composition into ``odom``.

:class:`LocalizerCore` is what ``tether_localizer.node`` wraps; it never imports rclpy and is
tested in-process.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from marsupial_core.tether import TETHER_JOINTS, decode_tether_state
from marsupial_core.transforms import quat_conjugate, quat_multiply

from tether_localizer.estimate import METHODS, estimate
from tether_localizer.params import LocalizerParams, SensorNoise

#: the JointState joint names of a tether reading (one home: marsupial_core.tether)
TETHER_NAMES = TETHER_JOINTS
UNKNOWN_ROTATION_VARIANCE = 1.0e6  # [rad^2] orientation not observed (no IMU)


# --------------------------------------------------------------------------- pure helpers


@dataclass
class StampBuffer:
    """Recent ``(stamp [s], value)`` samples of one input, for nearest-stamp pairing."""

    maxlen: int = 200
    items: deque = field(default_factory=deque)
    received: int = 0
    last_arrival: float = -math.inf  # node clock [s] at the last arrival

    def push(self, stamp: float, value: Any, now: float) -> None:
        self.items.append((stamp, value))
        while len(self.items) > self.maxlen:
            self.items.popleft()
        self.received += 1
        self.last_arrival = now

    @property
    def newest(self) -> float:
        """Newest stamp [s] (-inf when empty)."""
        return max((s for s, _ in self.items), default=-math.inf)

    def nearest(self, stamp: float, max_skew: float):
        """The value nearest to ``stamp`` within ``max_skew`` [s], or None."""
        best, best_dt = None, max_skew
        for s, v in self.items:
            dt = abs(s - stamp)
            if dt <= best_dt:
                best, best_dt = v, dt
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
    """What happened to the tether readings (reported on /diagnostics)."""

    readings: int = 0
    published_reel: int = 0
    published_odom: int = 0
    unpaired_imu: int = 0
    no_odom: int = 0
    stale: int = 0
    invalid: int = 0
    bad_message: int = 0
    last_status: str = "none"


class LocalizerCore:
    """The node's logic without ROS: pairing, staleness, conversion and the calls into the cores.

    ``process(now)`` returns the poses to publish as dicts; the node turns them into messages.
    """

    def __init__(self, method: str, max_skew: float, stale_timeout: float, params: LocalizerParams,
                 noise: SensorNoise, mount, imu_reference: str = "reel", use_tension: bool = True,
                 floor_z: float | None = math.nan) -> None:
        if method not in METHODS:
            raise ValueError(f"parameter method: expected one of {METHODS}, got {method!r}")
        if imu_reference not in ("odom", "reel"):
            raise ValueError(f"parameter imu_reference: expected 'odom' or 'reel', got {imu_reference!r}")
        if not (max_skew > 0 and stale_timeout > 0):
            raise ValueError("parameters max_skew and stale_timeout must be > 0 [s]")
        self.method = method
        self.max_skew = max_skew
        self.stale_timeout = stale_timeout
        self.params = params
        self.noise = noise
        self.mount = mount
        self.imu_reference = imu_reference
        self.use_tension = use_tension
        if floor_z is not None and floor_z > 0.0:
            raise ValueError(f"parameter floor_z: must be <= 0 m (the floor's height in the reel "
                             f"frame) or NaN (from the reel mount), got {floor_z!r}")
        self.floor_z_param = floor_z
        self.pending: deque[TetherReading] = deque(maxlen=500)
        self.imu = StampBuffer()
        self.odom = StampBuffer()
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

    def add_tether(self, reading: TetherReading, now: float) -> None:
        self.counters.readings += 1
        self.last_tether_arrival = now
        self.pending.append(reading)

    def _attitude_in_reel(self, q_imu, odom) -> np.ndarray | None:
        if q_imu is None:
            return None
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
        while self.pending:
            r = self.pending[0]
            if now - r.stamp > self.stale_timeout:
                self.pending.popleft()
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
                        self.pending.popleft()  # no IMU sample can match any more
                        self.counters.unpaired_imu += 1
                        continue
                    if q_imu is None or not settled:
                        break  # wait for the IMU
            odom = self.odom.nearest(r.stamp, self.max_skew)
            odom_flowing = self.odom.received and now - self.odom.last_arrival <= self.stale_timeout
            if odom_flowing and self.odom.newest < r.stamp and not settled:
                break  # odometry is flowing and a better sample may still come for this stamp
            self.pending.popleft()
            q_reel = self._attitude_in_reel(q_imu, odom)
            if self.needs_imu and q_reel is None:
                self.counters.no_odom += 1  # attitude needs odometry (imu_reference odom)
                continue
            tension = r.tension if (self.use_tension and math.isfinite(r.tension)) else None
            est = estimate(self.method, r.length, r.elevation, r.azimuth,
                           None if q_reel is None else tuple(q_reel), tension, self.params, self.noise,
                           reel_attitude=self._reel_attitude(odom), floor_z=self.floor_z)
            self.counters.last_status = str(est.status_words())
            if not bool(est.valid):
                self.counters.invalid += 1
                continue
            p = np.asarray(est.position, dtype=float)
            c = np.asarray(est.covariance, dtype=float)
            rot_var = UNKNOWN_ROTATION_VARIANCE if q_reel is None else self.noise.lean_rad ** 2
            q_out = np.array([0.0, 0.0, 0.0, 1.0]) if q_reel is None else q_reel
            out.append({"frame": "reel", "stamp": r.stamp, "stamp_ns": r.stamp_ns, "position": p, "quaternion": q_out,
                        "cov_position": c, "rot_var": rot_var})
            self.counters.published_reel += 1
            if odom is None:
                self.counters.no_odom += 1
                continue
            p_odom, c_odom = compose_position(odom, self.mount, p, c)
            q_odom = quat_multiply(quat_multiply(odom.quaternion, self.mount.quaternion), q_out)
            out.append({"frame": "odom", "stamp": r.stamp, "stamp_ns": r.stamp_ns,
                        "position": np.asarray(p_odom),
                        "quaternion": q_odom, "cov_position": np.asarray(c_odom),
                        "rot_var": rot_var, "odom_frame": self.odom_frame})
            self.counters.published_odom += 1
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
