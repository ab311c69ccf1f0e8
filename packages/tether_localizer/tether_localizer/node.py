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

import marsupial_ros.diagnostics as diag
import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from marsupial_ros.node_main import run_node
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from sensor_msgs.msg import Imu, JointState
from ugv_carrier.mount import DEFAULT_REEL_TRANSLATION, ReelMount
from ugv_carrier.pose import Pose3D

from tether_localizer.params import LocalizerParams, SensorNoise
# the pure core, re-exported for callers that took it from here
from tether_localizer.pairing import (TETHER_NAMES, UNKNOWN_ROTATION_VARIANCE, Counters,  # noqa: F401
                                      LocalizerCore, StampBuffer, TetherReading,
                                      parse_tether_state)


def _stamp_s(stamp) -> float:
    return float(stamp.sec) + 1e-9 * float(stamp.nanosec)


class TetherLocalizerNode(Node):
    """ROS adapter of :class:`~tether_localizer.pairing.LocalizerCore` (see the module doc)."""

    def __init__(self, **kwargs) -> None:
        super().__init__("tether_localizer", **kwargs)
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
            msg = PoseWithCovarianceStamped()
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
        now = self.now_s()
        rows = self.core.input_health(now)
        levels = {"ok": diag.OK, "warn": diag.WARN, "error": diag.ERROR}
        level = max(levels[lv] for _, lv, _ in rows)
        problems = [f"{n}: {m}" for n, lv, m in rows if lv != "ok"]
        c = self.core.counters
        values = {"method": self.core.method, "readings": c.readings, "published_reel": c.published_reel,
                  "published_odom": c.published_odom, "dropped_unpaired_imu": c.unpaired_imu,
                  "dropped_stale": c.stale, "no_odom": c.no_odom, "invalid": c.invalid,
                  "bad_messages": c.bad_message, "last_status": c.last_status,
                  "reel_mount_source": self.mount_source, "floor_z": self.core.floor_z}
        values.update({f"input.{n}": m for n, _, m in rows})
        st = diag.status(f"{self.get_name()}: tether localizer", level,
                         "; ".join(problems) or "localizing", values, hardware_id="tether")
        self.pub_diag.publish(diag.diagnostic_array(self.get_clock().now().to_msg(), st))


def main(args: list[str] | None = None) -> int:
    """Console script ``marsupial-tether-localizer``."""
    return run_node(TetherLocalizerNode, args, prog="marsupial-tether-localizer")


if __name__ == "__main__":
    sys.exit(main())
