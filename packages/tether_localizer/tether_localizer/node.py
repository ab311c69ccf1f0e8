"""ROS 2 node ``tether_localizer``: tether + IMU (+ odometry) in, UAV pose with covariance out.

A thin adapter: the estimate is :func:`tether_localizer.estimate`, the composition into ``odom``
is :func:`ugv_carrier.composition.compose_position`. This module only pairs messages by stamp,
converts them, and reports what went wrong on ``/diagnostics``.

Topic names are relative (``tether/state``), so ``--ros-args -r __ns:=/team1`` moves all of them
(``/diagnostics`` stays global, the ROS convention); the ``frame_prefix`` parameter prefixes the
frame ids it stamps (``team1/reel``, ``team1/odom``). Shown here in the root namespace.

Subscribes (all remappable; sensor-data QoS -- best effort, volatile, depth 20 -- which also
matches reliable publishers):
  ``/tether/state`` (sensor_msgs/JointState: ``tether_length``, ``tether_elevation``,
  ``tether_azimuth`` by name; ``effort[0]`` = reel tension [N], NaN or absent = not measured),
  ``/uav/imu`` (sensor_msgs/Imu, orientation used), ``/ugv/odom`` (nav_msgs/Odometry),
  ``/ugv/reel_mount`` (geometry_msgs/PoseStamped, latched: overrides the ``reel_mount`` parameter).
Publishes (system default QoS, reliable: any subscriber connects, REP-2003):
  ``/uav/pose_reel`` (frame ``reel``) and ``/uav/pose`` (frame of the odometry, ``odom``),
  both geometry_msgs/PoseWithCovarianceStamped stamped with the tether reading's stamp;
  ``/diagnostics`` (inputs, counters, and the health of both outputs: rate, last output age,
  drops, flagged estimates, WARN/ERROR by the ``health_*`` thresholds).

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
``use_floor`` (true; false: no floor, a free catenary only), ``diagnostics_period`` [s] (1.0, in
0.05..60), ``frame_prefix`` (""), ``health_warn_age`` / ``health_error_age`` [s] (1, 3),
``health_min_rate`` [Hz] (0: off), ``health_max_drop_fraction`` (0.5), ``use_sim_time``.
Every parameter has a descriptor (``ros2 param describe``: units, range, read-only) and is checked
at start-up (a bad value: one line, exit 2). ``method``, ``max_skew``, ``stale_timeout``,
``use_tension``, ``uav_weight``, ``tether_density``, ``gravity``, the ``noise_*`` and ``health_*``
parameters can change at run time (checked; refused with the reason otherwise); the rest are
read-only.

Run alone in a team's stack (see src/marsupial/README_ros.md)::

    marsupial-tether-localizer --ros-args -p method:=catenary -p imu_reference:=reel \\
        -r /tether/state:=/my/tether -r /uav/imu:=/my/imu -r /uav/pose_reel:=/my/uav_in_reel
"""

from __future__ import annotations

import math
import sys

import marsupial_ros.diagnostics as diag
import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from marsupial_core import frames
from marsupial_ros import params as rp
from marsupial_ros.health import OutputHealth, worst
from marsupial_ros.node_main import run_node
from marsupial_ros.qos import LATCHED, RELIABLE, SENSOR_PUB, SENSOR_SUB
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.time import Time
from sensor_msgs.msg import Imu, JointState
from ugv_carrier.mount import DEFAULT_REEL_TRANSLATION, ReelMount
from ugv_carrier.pose import Pose3D

from tether_localizer.estimate import METHODS
from tether_localizer.params import LocalizerParams, SensorNoise
# the pure core, re-exported for callers that took it from here
from tether_localizer.pairing import (TETHER_NAMES, UNKNOWN_ROTATION_VARIANCE,  # noqa: F401
                                      Counters, LocalizerCore, StampBuffer, TetherReading,
                                      parse_tether_state)

_D, _P = SensorNoise(), LocalizerParams()
PI = math.pi
#: the node's parameters (see the module doc); ``dynamic`` ones can change at run time
PARAMS: tuple[rp.Spec, ...] = (
    rp.Spec("method", "catenary", "estimator: straight (chord), paper (closed form) or catenary (with tension)",
            choices=tuple(METHODS), dynamic=True),
    rp.Spec("max_skew", 0.05, "largest stamp difference of a tether reading and its IMU / odometry match [s]",
            low=0.0, high=10.0, low_open=True, dynamic=True),
    rp.Spec("stale_timeout", 0.5, "a reading older than this on the node's clock is dropped [s]",
            low=0.0, high=60.0, low_open=True, dynamic=True),
    rp.Spec("max_future", math.nan, "a reading stamped further ahead of the node's clock is dropped, never waited "
            "for [s]; NaN = stale_timeout", low=0.0, high=60.0, nan_ok=True),
    rp.Spec("use_tension", True, "use the reel tension when measured (catenary)", dynamic=True),
    rp.Spec("uav_weight", _P.uav_weight_n, "UAV weight G [N]", low=0.0, high=1000.0, low_open=True, dynamic=True),
    rp.Spec("tether_density", _P.tether_density_kg_m, "tether linear density rho [kg/m]", low=0.0, high=10.0,
            low_open=True, dynamic=True),
    rp.Spec("gravity", _P.gravity_m_s2, "gravitational acceleration g [m/s^2]", low=0.0, high=100.0,
            low_open=True, dynamic=True),
    rp.Spec("noise_length", _D.length_m, "1-sigma reel length noise [m]", low=0.0, high=10.0, dynamic=True),
    rp.Spec("noise_elevation", _D.elevation_rad, "1-sigma tether elevation noise [rad]", low=0.0, high=PI,
            dynamic=True),
    rp.Spec("noise_azimuth", _D.azimuth_rad, "1-sigma tether azimuth noise [rad]", low=0.0, high=PI, dynamic=True),
    rp.Spec("noise_lean", _D.lean_rad, "1-sigma lean angle noise [rad]", low=0.0, high=PI, dynamic=True),
    rp.Spec("noise_tension", _D.tension_n, "1-sigma reel tension noise [N]", low=0.0, high=1000.0, dynamic=True),
    rp.Spec("reel_mount", [float(v) for v in DEFAULT_REEL_TRANSLATION],
            "base_link -> reel: xyz [m], xyz + rpy [rad] or xyz + quaternion xyzw (/ugv/reel_mount overrides it)",
            low=-100.0, high=100.0, lengths=(3, 6, 7)),
    rp.Spec("imu_reference", "reel", "frame the IMU orientation is relative to: reel (level reel frame) or odom",
            choices=("reel", "odom")),
    rp.Spec("floor_z", math.nan, "floor height in the reel frame [m] (<= 0); NaN = from the reel mount",
            low=-100.0, high=0.0, nan_ok=True),
    rp.Spec("use_floor", True, "the tether may lie on the floor (false: a free catenary only)"),
    rp.diagnostics_period(1.0),
    rp.FRAME_PREFIX,
    *rp.health_specs(warn_age=1.0, error_age=3.0),
)
#: counters of readings that gave no pose (summed into the outputs' drop count)
_DROP_COUNTERS = ("unpaired_imu", "attitude_no_odom", "stale", "future", "bad_stamp", "overflow")
#: the core's dataclass fields by the node parameter that sets them (for error messages)
_FIELD_PARAM = {"uav_weight_n": "uav_weight", "tether_density_kg_m": "tether_density",
                "gravity_m_s2": "gravity", "length_m": "noise_length", "elevation_rad": "noise_elevation",
                "azimuth_rad": "noise_azimuth", "lean_rad": "noise_lean", "tension_n": "noise_tension"}


def _named(exc: ValueError) -> ValueError:
    """``exc`` from ``LocalizerParams`` / ``SensorNoise`` with the ROS parameter's name in front."""
    text = str(exc)
    for field, param in _FIELD_PARAM.items():
        if f".{field}:" in text.split(" ", 1)[0] + " ":
            return ValueError(f"parameter {param}: {text.split(':', 1)[1].strip()}")
    return exc


def _stamp_s(stamp) -> float:
    return float(stamp.sec) + 1e-9 * float(stamp.nanosec)


class TetherLocalizerNode(Node):
    """ROS adapter of :class:`~tether_localizer.pairing.LocalizerCore` (see the module doc)."""

    def __init__(self, **kwargs) -> None:
        super().__init__("tether_localizer", **kwargs)
        self.p = p = rp.declare(self, PARAMS, apply=self._apply)
        self.prefix = frames.normalize_prefix(p["frame_prefix"])
        try:
            mount = ReelMount.from_list(list(p["reel_mount"]))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"parameter reel_mount: {exc}") from None
        self.core = LocalizerCore(p["method"], p["max_skew"], p["stale_timeout"], self._physical(p),
                                  self._noise(p), mount, imu_reference=p["imu_reference"],
                                  use_tension=p["use_tension"],
                                  floor_z=p["floor_z"] if p["use_floor"] else None,
                                  max_future=None if math.isnan(p["max_future"]) else p["max_future"])
        self.core.odom_frame = self.frame(frames.ODOM)
        thresholds = rp.thresholds_of(p)
        now = self.now_s()
        self.health = {"reel": OutputHealth("uav/pose_reel", thresholds, start=now),
                       "odom": OutputHealth("uav/pose", thresholds, start=now)}
        self._seen_drops = 0
        self._seen_invalid = 0
        self.bad_quaternions = 0

        self.create_subscription(JointState, "tether/state", self.on_tether, SENSOR_SUB)
        self.create_subscription(Imu, "uav/imu", self.on_imu, SENSOR_SUB)
        self.create_subscription(Odometry, "ugv/odom", self.on_odom, SENSOR_SUB)
        self.create_subscription(PoseStamped, "ugv/reel_mount", self.on_mount, LATCHED)
        self.pub_reel = self.create_publisher(PoseWithCovarianceStamped, "uav/pose_reel", SENSOR_PUB)
        self.pub_odom = self.create_publisher(PoseWithCovarianceStamped, "uav/pose", SENSOR_PUB)
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", RELIABLE)
        self.create_timer(p["diagnostics_period"], self.publish_diagnostics)
        self.create_timer(min(0.1, self.core.stale_timeout / 2), self.flush)
        self.mount_source = "parameter"
        self.get_logger().info(f"method {self.core.method}, imu_reference {self.core.imu_reference}, "
                               f"reel mount {mount.translation.tolist()}"
                               + (f", frame prefix {self.prefix}" if self.prefix else ""))

    # ------------------------------------------------------------------ parameters
    @staticmethod
    def _physical(p) -> LocalizerParams:
        try:
            return LocalizerParams(uav_weight_n=p["uav_weight"], tether_density_kg_m=p["tether_density"],
                                   gravity_m_s2=p["gravity"])
        except ValueError as exc:
            raise _named(exc) from None

    @staticmethod
    def _noise(p) -> SensorNoise:
        try:
            return SensorNoise(length_m=p["noise_length"], elevation_rad=p["noise_elevation"],
                               azimuth_rad=p["noise_azimuth"], lean_rad=p["noise_lean"],
                               tension_n=p["noise_tension"], fallback_rel=_D.fallback_rel)
        except ValueError as exc:
            raise _named(exc) from None

    def _apply(self, changes: dict) -> None:
        """A run-time change (already range-checked): everything is built first, assigned last."""
        p = {**self.p, **changes}
        physical, noise, thresholds = self._physical(p), self._noise(p), rp.thresholds_of(p)
        if p["method"] not in METHODS:
            raise ValueError(f"parameter method: expected one of {list(METHODS)}, got {p['method']!r}")
        core = self.core
        core.method, core.max_skew, core.stale_timeout = p["method"], p["max_skew"], p["stale_timeout"]
        core.use_tension, core.params, core.noise = p["use_tension"], physical, noise
        for h in self.health.values():
            h.thresholds = thresholds
        self.get_logger().info(f"parameters changed: {changes}")

    def frame(self, name: str) -> str:
        """``name`` with this node's frame prefix (``map`` stays shared)."""
        return frames.prefixed(name, self.prefix)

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
            self.health["reel"].dropped(self.now_s(), "bad tether/state message")
            self.get_logger().warning(f"tether/state: {exc}", throttle_duration_sec=5.0)
            return
        self.core.add_tether(reading, self.now_s())
        self.flush()

    def on_imu(self, msg) -> None:
        o = msg.orientation
        norm = math.sqrt(o.x * o.x + o.y * o.y + o.z * o.z + o.w * o.w)
        if not (math.isfinite(norm) and abs(norm - 1.0) <= 0.01):
            # flagged on /diagnostics; what the estimate does with it is the core's call
            self.bad_quaternions += 1
            self.health["reel"].flagged(self.now_s(), f"uav/imu orientation is not a unit quaternion (norm {norm:.3g})")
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
            self.get_logger().warning(f"ugv/odom: {exc}", throttle_duration_sec=5.0)
            return
        self.core.odom_frame = msg.header.frame_id or self.frame(frames.ODOM)
        self.core.odom.push(_stamp_s(msg.header.stamp), pose, self.now_s())
        if self.core.pending:
            self.flush()

    def on_mount(self, msg) -> None:
        p, q = msg.pose.position, msg.pose.orientation
        try:
            self.core.mount = ReelMount([p.x, p.y, p.z], [q.x, q.y, q.z, q.w])
        except ValueError as exc:
            self.get_logger().error(f"ugv/reel_mount ignored: {exc}")
            return
        self.mount_source = "topic"
        self.get_logger().info(f"reel mount from topic: {self.core.mount.translation.tolist()}")

    # ------------------------------------------------------------------ outputs
    def _count_drops(self, now: float) -> None:
        """Feed the core's drop and invalid counters into the outputs' health."""
        c = self.core.counters
        drops = sum(int(getattr(c, n, 0)) for n in _DROP_COUNTERS)
        if drops > self._seen_drops:
            self.health["reel"].dropped(now, "unpaired, stale or out-of-window readings", drops - self._seen_drops)
        if c.invalid > self._seen_invalid:
            self.health["reel"].flagged(now, f"estimate not ok ({c.last_status})", c.invalid - self._seen_invalid)
        self._seen_drops, self._seen_invalid = drops, c.invalid

    def flush(self) -> None:
        now = self.now_s()
        reel_frame = self.frame(frames.REEL)
        for pose in self.core.process(now):
            msg = PoseWithCovarianceStamped()
            ns = pose["stamp_ns"] if pose["stamp_ns"] is not None else int(round(pose["stamp"] * 1e9))
            msg.header.stamp = Time(nanoseconds=ns).to_msg()
            msg.header.frame_id = pose.get("odom_frame", reel_frame) if pose["frame"] != "reel" else reel_frame
            pos, q = pose["position"], pose["quaternion"]
            msg.pose.pose.position.x, msg.pose.pose.position.y, msg.pose.pose.position.z = map(float, pos)
            (msg.pose.pose.orientation.x, msg.pose.pose.orientation.y, msg.pose.pose.orientation.z,
             msg.pose.pose.orientation.w) = map(float, q)
            cov = np.zeros((6, 6))
            cov[:3, :3] = pose["cov_position"]
            cov[3, 3] = cov[4, 4] = cov[5, 5] = pose["rot_var"]
            msg.pose.covariance = [float(v) for v in cov.reshape(-1)]
            if pose["frame"] == "reel":
                self.pub_reel.publish(msg)
                self.health["reel"].published(now)
            else:
                self.pub_odom.publish(msg)
                self.health["odom"].published(now)
        self._count_drops(now)

    def publish_diagnostics(self) -> None:
        now = self.now_s()
        rows = self.core.input_health(now)
        levels = {"ok": diag.OK, "warn": diag.WARN, "error": diag.ERROR}
        level = max(levels[lv] for _, lv, _ in rows)
        problems = [f"{n}: {m}" for n, lv, m in rows if lv != "ok"]
        odom_ok = any(n == "odom" and lv == "ok" for n, lv, _ in rows)
        out_level, out_message, out_values = worst(self.health["reel"].evaluate(now),
                                                   self.health["odom"].evaluate(now, expected=odom_ok))
        level = max(level, out_level)
        if out_message:
            problems.append(out_message)
        core_level, core_message = self.core.output_health(now)
        if core_level != "ok":
            level = max(level, levels[core_level])
            problems.append(core_message)
        c = self.core.counters
        values = {"method": self.core.method, "readings": c.readings, "published_reel": c.published_reel,
                  "published_odom": c.published_odom, "dropped_unpaired_imu": c.unpaired_imu,
                  "dropped_stale": c.stale, "dropped_future": c.future, "dropped_bad_stamp": c.bad_stamp,
                  "dropped_overflow": c.overflow, "dropped_attitude_no_odom": c.attitude_no_odom,
                  "bad_quaternion": c.bad_quaternion, "imu_future": self.core.imu.future,
                  "odom_future": self.core.odom.future, "no_odom": c.no_odom, "invalid": c.invalid,
                  "bad_messages": c.bad_message, "last_status": c.last_status,
                  "reel_mount_source": self.mount_source, "floor_z": self.core.floor_z,
                  "frame_prefix": self.prefix, "imu_bad_quaternions": self.bad_quaternions}
        values.update({f"input.{n}": m for n, _, m in rows})
        values.update({f"output.{k}": v for k, v in out_values.items()})
        st = diag.status(diag.qualified(f"{self.get_name()}: tether localizer", self.get_namespace()), level,
                         "; ".join(problems) or "localizing", values, hardware_id="tether")
        self.pub_diag.publish(diag.diagnostic_array(self.get_clock().now().to_msg(), st))


def main(args: list[str] | None = None) -> int:
    """Console script ``marsupial-tether-localizer``."""
    return run_node(TetherLocalizerNode, args, prog="marsupial-tether-localizer")


if __name__ == "__main__":
    sys.exit(main())
