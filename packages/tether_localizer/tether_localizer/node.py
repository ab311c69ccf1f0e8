"""ROS 2 node ``tether_localizer``: tether + IMU (+ odometry) in, UAV pose with covariance out.

A thin adapter: the estimate is :func:`tether_localizer.estimate`, the composition into ``odom``
is :func:`ugv_carrier.composition.compose_position`. This module only pairs messages by stamp,
converts them, and reports what went wrong on ``/diagnostics``.

Subscribes (all remappable; sensor-data QoS -- best effort, volatile, depth 20 -- which also
matches reliable publishers):
  ``/tether/state`` (sensor_msgs/JointState: ``tether_length``, ``tether_elevation``,
  ``tether_azimuth`` by name; ``effort[0]`` = reel tension [N], NaN or absent = not measured),
  ``/uav/imu`` (sensor_msgs/Imu, orientation used), ``/ugv/odom`` (nav_msgs/Odometry),
  ``/ugv/reel_mount`` (geometry_msgs/PoseStamped, latched: overrides the ``reel_mount`` parameter).
Publishes: ``/uav/pose_reel`` (frame ``reel``) and ``/uav/pose`` (frame of the odometry, ``odom``),
  both geometry_msgs/PoseWithCovarianceStamped stamped with the tether reading's stamp;
  ``/diagnostics``.

Pairing: each tether reading is matched to the IMU sample and the odometry nearest in stamp
within ``max_skew`` [s]. A reading with no IMU match is dropped (counted); a reading with no
odometry gives ``/uav/pose_reel`` only (when the attitude does not need odometry). A reading older
than ``stale_timeout`` [s] on the node's clock is dropped: a stale pose is never published.

Parameters (units): ``method`` (straight | paper | catenary), ``max_skew`` [s] (0.05),
``stale_timeout`` [s] (0.5), ``use_tension`` (true), ``uav_weight`` [N] (6.0),
``tether_density`` [kg/m] (0.0061), ``gravity`` [m/s^2] (9.81), ``noise_length`` [m],
``noise_elevation`` / ``noise_azimuth`` / ``noise_lean`` [rad], ``noise_tension`` [N] (defaults of
:class:`tether_localizer.SensorNoise`), ``reel_mount`` (3, 6 or 7 numbers: xyz [m] + rpy [rad] or
quaternion xyzw; default: :data:`ugv_carrier.mount.DEFAULT_REEL_TRANSLATION`),
``imu_reference`` (``reel``, the default: the orientation is relative to the level reel frame, as
the sim's tether head reports it; no odometry needed; ``odom``: relative to a world frame aligned
with ``odom`` -- a flight controller initialised on the carrier -- and rotated into the reel frame
with the odometry and the mount), ``floor_z`` [m] (NaN, the default: minus the reel's height
above ``base_link`` from the mount, ``base_link`` being on the ground; a number <= 0 overrides it),
``use_floor`` (true; false: no floor, a free catenary only), ``diagnostics_period`` [s] (1.0),
``use_sim_time``.

Run alone in a team's stack (see src/marsupial/README_ros.md)::

    marsupial-tether-localizer --ros-args -p method:=catenary -p imu_reference:=reel \\
        -r /tether/state:=/my/tether -r /uav/imu:=/my/imu -r /uav/pose_reel:=/my/uav_in_reel
"""

from __future__ import annotations

import math
import sys
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tether_localizer import METHODS, LocalizerParams, SensorNoise, estimate
from marsupial_core.tether import TETHER_JOINTS, decode_tether_state
from marsupial_core.transforms import quat_conjugate, quat_multiply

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


# --------------------------------------------------------------------------- ROS adapter


def _stamp_s(stamp) -> float:
    return float(stamp.sec) + 1e-9 * float(stamp.nanosec)


def main(args: list[str] | None = None) -> int:
    """Console script ``marsupial-tether-localizer``."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
    from nav_msgs.msg import Odometry
    from rclpy.executors import ExternalShutdownException
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.time import Time
    from sensor_msgs.msg import Imu, JointState
    from ugv_carrier.mount import DEFAULT_REEL_TRANSLATION, ReelMount
    from ugv_carrier.pose import Pose3D

    class TetherLocalizerNode(Node):
        def __init__(self) -> None:
            super().__init__("tether_localizer")
            d = SensorNoise()
            p = LocalizerParams()
            g = self.declare_parameter
            method = g("method", "catenary").value
            params = LocalizerParams(uav_weight_n=float(g("uav_weight", p.uav_weight_n).value),
                                     tether_density_kg_m=float(g("tether_density", p.tether_density_kg_m).value),
                                     gravity_m_s2=float(g("gravity", p.gravity_m_s2).value))
            noise = SensorNoise(length_m=float(g("noise_length", d.length_m).value),
                                elevation_rad=float(g("noise_elevation", d.elevation_rad).value),
                                azimuth_rad=float(g("noise_azimuth", d.azimuth_rad).value),
                                lean_rad=float(g("noise_lean", d.lean_rad).value),
                                tension_n=float(g("noise_tension", d.tension_n).value),
                                fallback_rel=d.fallback_rel)
            mount = ReelMount.from_list(list(g("reel_mount", [float(v) for v in DEFAULT_REEL_TRANSLATION]).value))
            self.core = LocalizerCore(method, float(g("max_skew", 0.05).value),
                                      float(g("stale_timeout", 0.5).value), params, noise, mount,
                                      imu_reference=g("imu_reference", "reel").value,
                                      use_tension=bool(g("use_tension", True).value),
                                      floor_z=(float(g("floor_z", math.nan).value)
                                               if bool(g("use_floor", True).value) else None))
            period = float(g("diagnostics_period", 1.0).value)

            # sensor-data profile (best effort, volatile) with a queue deep enough for a sim running
            # faster than real time; best effort also matches reliable publishers
            sensor = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=20,
                                reliability=ReliabilityPolicy.BEST_EFFORT,
                                durability=DurabilityPolicy.VOLATILE)
            self.create_subscription(JointState, "/tether/state", self.on_tether, sensor)
            self.create_subscription(Imu, "/uav/imu", self.on_imu, sensor)
            self.create_subscription(Odometry, "/ugv/odom", self.on_odom, sensor)
            latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
            self.create_subscription(PoseStamped, "/ugv/reel_mount", self.on_mount, latched)
            self.pub_reel = self.create_publisher(PoseWithCovarianceStamped, "/uav/pose_reel", sensor)
            self.pub_odom = self.create_publisher(PoseWithCovarianceStamped, "/uav/pose", sensor)
            self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
            self.create_timer(period, self.publish_diagnostics)
            self.create_timer(min(0.1, self.core.stale_timeout / 2), self.flush)
            self._msg_cls = PoseWithCovarianceStamped
            self._diag = (DiagnosticArray, DiagnosticStatus, KeyValue)
            self.mount_source = "parameter"
            self.get_logger().info(f"method {method}, imu_reference {self.core.imu_reference}, "
                                   f"reel mount {mount.translation.tolist()}")

        def now_s(self) -> float:
            return self.get_clock().now().nanoseconds * 1e-9

        # ------------------------------------------------------------------ inputs
        def on_tether(self, msg) -> None:
            try:
                st = msg.header.stamp
                reading = parse_tether_state(list(msg.name), list(msg.position), list(msg.effort),
                                             _stamp_s(st), int(st.sec) * 1_000_000_000 + int(st.nanosec))
            except ValueError as exc:
                self.core.counters.bad_message += 1
                self.get_logger().warning(f"/tether/state: {exc}", throttle_duration_sec=5.0)
                return
            self.core.add_tether(reading, self.now_s())
            self.flush()

        def on_imu(self, msg) -> None:
            o = msg.orientation
            self.core.imu.push(_stamp_s(msg.header.stamp), (o.x, o.y, o.z, o.w), self.now_s())
            if self.core.pending:
                self.flush()

        def on_odom(self, msg) -> None:
            pp = msg.pose.pose
            try:
                pose = Pose3D.from_arrays((pp.position.x, pp.position.y, pp.position.z),
                                          (pp.orientation.x, pp.orientation.y, pp.orientation.z,
                                           pp.orientation.w), list(msg.pose.covariance))
            except ValueError as exc:
                self.core.counters.bad_message += 1
                self.get_logger().warning(f"/ugv/odom: {exc}", throttle_duration_sec=5.0)
                return
            self.core.odom_frame = msg.header.frame_id or "odom"
            self.core.odom.push(_stamp_s(msg.header.stamp), pose, self.now_s())
            if self.core.pending:
                self.flush()

        def on_mount(self, msg) -> None:
            p, q = msg.pose.position, msg.pose.orientation
            try:
                self.core.mount = ReelMount([p.x, p.y, p.z], [q.x, q.y, q.z, q.w])
            except ValueError as exc:
                self.get_logger().error(f"/ugv/reel_mount ignored: {exc}")
                return
            self.mount_source = "topic"
            self.get_logger().info(f"reel mount from topic: {self.core.mount.translation.tolist()}")

        # ------------------------------------------------------------------ outputs
        def flush(self) -> None:
            for pose in self.core.process(self.now_s()):
                msg = self._msg_cls()
                ns = pose["stamp_ns"] if pose["stamp_ns"] is not None else int(round(pose["stamp"] * 1e9))
                msg.header.stamp = Time(nanoseconds=ns).to_msg()
                msg.header.frame_id = pose.get("odom_frame", "reel")
                pos, q = pose["position"], pose["quaternion"]
                msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = map(float, pos)
                (msg.pose.pose.orientation.x, msg.pose.pose.orientation.y, msg.pose.pose.orientation.z,
                 msg.pose.pose.orientation.w) = map(float, q)
                cov = np.zeros((6, 6))
                cov[:3, :3] = pose["cov_position"]
                cov[3, 3] = cov[4, 4] = cov[5, 5] = pose["rot_var"]
                msg.pose.covariance = [float(v) for v in cov.reshape(-1)]
                (self.pub_reel if pose["frame"] == "reel" else self.pub_odom).publish(msg)

        def publish_diagnostics(self) -> None:
            DiagnosticArray, DiagnosticStatus, KeyValue = self._diag
            now = self.now_s()
            rows = self.core.input_health(now)
            levels = {"ok": DiagnosticStatus.OK, "warn": DiagnosticStatus.WARN, "error": DiagnosticStatus.ERROR}
            level = max(levels[lv] for _, lv, _ in rows)
            problems = [f"{n}: {m}" for n, lv, m in rows if lv != "ok"]
            c = self.core.counters
            st = DiagnosticStatus(level=level, name=f"{self.get_name()}: tether localizer",
                                  hardware_id="tether", message="; ".join(problems) or "localizing")
            values = {"method": self.core.method, "readings": c.readings, "published_reel": c.published_reel,
                      "published_odom": c.published_odom, "dropped_unpaired_imu": c.unpaired_imu,
                      "dropped_stale": c.stale, "no_odom": c.no_odom, "invalid": c.invalid,
                      "bad_messages": c.bad_message, "last_status": c.last_status,
                      "reel_mount_source": self.mount_source}
            values.update({f"input.{n}": m for n, _, m in rows})
            st.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
            arr = DiagnosticArray(status=[st])
            arr.header.stamp = self.get_clock().now().to_msg()
            self.pub_diag.publish(arr)

    rclpy.init(args=args)
    node = None
    try:
        node = TetherLocalizerNode()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as exc:  # bad parameters: say which, exit non-zero
        sys.stderr.write(f"marsupial-tether-localizer: {exc}\n")
        return 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
