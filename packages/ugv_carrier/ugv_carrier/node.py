"""ROS 2 node of the UGV carrier: cmd_vel -> wheel commands, wheel encoders -> /ugv/odom.

A thin adapter over the pure cores (:mod:`ugv_carrier.diff_drive`, :mod:`ugv_carrier.odometry`,
:mod:`ugv_carrier.mount`). Topics (all remappable) and QoS:

| topic | type | dir | QoS |
|---|---|---|---|
| ``/ugv/cmd_vel`` | geometry_msgs/Twist (``linear.x`` [m/s], ``angular.z`` [rad/s]) | sub | reliable, depth 10 |
| ``/ugv/wheel_states`` | sensor_msgs/JointState, ``position`` = wheel angle [rad] | sub | sensor data (best effort) |
| ``/ugv/odom`` | nav_msgs/Odometry, ``odom`` -> ``base_link`` | pub | reliable, depth 10 |
| ``/ugv/wheel_cmd`` | sensor_msgs/JointState, ``velocity`` [rad/s] | pub | reliable, depth 10 |
| ``/ugv/reel_mount`` | geometry_msgs/PoseStamped, frame ``base_link`` | pub | reliable, transient local, depth 1 |
| ``/diagnostics`` | diagnostic_msgs/DiagnosticArray | pub | reliable, depth 10 |

``/ugv/odom`` and ``/ugv/wheel_cmd`` are published reliable: a reliable publisher matches both
reliable and best-effort subscribers, a best-effort one only the latter.

Run alone: ``marsupial-ugv-carrier --ros-args -p use_sim_time:=false -r /ugv/odom:=/my/odom``.
"""

from __future__ import annotations

import logging
import math
import signal
import sys
import threading
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import JointState

from marsupial_core import frames
from ugv_carrier.diff_drive import CommandStatus, DiffDriveController, DiffDriveLimits
from ugv_carrier.mount import ReelMount
from ugv_carrier.odometry import (DiffDriveParams, OdometryNoise, OdometryOptions, OdomStatus,
                                  WheelOdometry)

__all__ = ["UgvCarrierNode", "main"]

_LOG = logging.getLogger(__name__)

RELIABLE_10 = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: Parameter defaults (name -> value); units in the README and the core dataclasses.
_DEFAULTS: dict[str, Any] = {
    "wheel_radius": DiffDriveParams().wheel_radius,           # [m]
    "track_width": DiffDriveParams().track_width,             # [m]
    "left_wheel_joint": "left_wheel",
    "right_wheel_joint": "right_wheel",
    "odom_frame": frames.ODOM,
    "base_frame": frames.BASE_LINK,
    "k_left": OdometryNoise().k_left,                         # [m^2/m]
    "k_right": OdometryNoise().k_right,                       # [m^2/m]
    "sigma_z": OdometryNoise().sigma_z,                       # [m]
    "sigma_roll_pitch": OdometryNoise().sigma_roll_pitch,     # [rad]
    "max_wheel_rate_check": OdometryOptions().max_wheel_rate,  # [rad/s] encoder jump bound
    "max_linear_speed": DiffDriveLimits().max_linear_speed,   # [m/s]
    "max_angular_speed": DiffDriveLimits().max_angular_speed,  # [rad/s]
    "max_linear_accel": DiffDriveLimits().max_linear_accel,   # [m/s^2]
    "max_angular_accel": DiffDriveLimits().max_angular_accel,  # [rad/s^2]
    "max_wheel_speed": DiffDriveLimits().max_wheel_speed,     # [rad/s]
    "cmd_timeout": DiffDriveLimits().cmd_timeout,             # [s]
    "hard_stop_on_timeout": False,
    "control_rate": 20.0,                                     # [Hz] wheel_cmd publication
    "encoder_timeout": 0.5,                                   # [s] stale wheel_states
    "diagnostics_rate": 2.0,                                  # [Hz]
    "reel_mount": [*frames.DEFAULT_REEL_MOUNT_XYZ, *frames.DEFAULT_REEL_MOUNT_RPY],  # [m, m, m, rad, rad, rad] or xyz+quat
}


def _level(name: str) -> bytes:
    return getattr(DiagnosticStatus, name)


class UgvCarrierNode(Node):
    """The carrier node; see the module docstring for topics."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("ugv_carrier", **kwargs)
        p = {name: self.declare_parameter(name, default).value for name, default in _DEFAULTS.items()}
        # Core objects validate their own fields and raise ValueError naming the field.
        self.params = DiffDriveParams(wheel_radius=float(p["wheel_radius"]), track_width=float(p["track_width"]))
        noise = OdometryNoise(k_left=float(p["k_left"]), k_right=float(p["k_right"]),
                              sigma_z=float(p["sigma_z"]), sigma_roll_pitch=float(p["sigma_roll_pitch"]))
        self.odometry = WheelOdometry(self.params, noise,
                                      OdometryOptions(max_wheel_rate=float(p["max_wheel_rate_check"])))
        limits = DiffDriveLimits(
            max_linear_speed=float(p["max_linear_speed"]), max_angular_speed=float(p["max_angular_speed"]),
            max_linear_accel=float(p["max_linear_accel"]), max_angular_accel=float(p["max_angular_accel"]),
            max_wheel_speed=float(p["max_wheel_speed"]), cmd_timeout=float(p["cmd_timeout"]),
            hard_stop_on_timeout=bool(p["hard_stop_on_timeout"]))
        self.controller = DiffDriveController(self.params, limits)
        try:
            self.mount = ReelMount.from_list(list(p["reel_mount"]))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"parameter reel_mount: {exc}") from exc
        for name in ("control_rate", "encoder_timeout", "diagnostics_rate"):
            v = float(p[name])
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"parameter {name} must be > 0, got {p[name]!r}")
        self.joint_names = (str(p["left_wheel_joint"]), str(p["right_wheel_joint"]))
        self.odom_frame, self.base_frame = str(p["odom_frame"]), str(p["base_frame"])
        self.encoder_timeout = float(p["encoder_timeout"])

        self.odom_pub = self.create_publisher(Odometry, "/ugv/odom", RELIABLE_10)
        self.wheel_pub = self.create_publisher(JointState, "/ugv/wheel_cmd", RELIABLE_10)
        self.mount_pub = self.create_publisher(PoseStamped, "/ugv/reel_mount", LATCHED)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", RELIABLE_10)
        self.create_subscription(Twist, "/ugv/cmd_vel", self._on_cmd_vel, RELIABLE_10)
        self.create_subscription(JointState, "/ugv/wheel_states", self._on_wheel_states,
                                 qos_profile_sensor_data)
        self.create_timer(1.0 / float(p["control_rate"]), self._on_control)
        self.create_timer(1.0 / float(p["diagnostics_rate"]), self._on_diagnostics)

        # Diagnostics bookkeeping (receipt times on the node clock, in seconds).
        self._last_encoder_rx: float | None = None
        self._encoder_count = 0
        self._encoder_malformed = 0
        self._recent_count = 0        # since the last diagnostics message
        self._recent_malformed = 0
        self._malformed_reason = ""
        self._last_odom_status = OdomStatus.NO_DATA
        self._last_cmd = None
        self._publish_mount()
        self.get_logger().info(
            f"ugv_carrier up: wheel radius {self.params.wheel_radius} m, track {self.params.track_width} m, "
            f"reel mount {self.mount.translation.tolist()} m")

    # ---------------------------------------------------------------- helpers
    def _now_s(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _publish_mount(self) -> None:
        msg = PoseStamped()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = self.base_frame
        t, q = self.mount.translation, self.mount.quaternion
        msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = (float(v) for v in t)
        (msg.pose.orientation.x, msg.pose.orientation.y, msg.pose.orientation.z,
         msg.pose.orientation.w) = (float(v) for v in q)
        self.mount_pub.publish(msg)

    def publish_stop(self) -> None:
        """Command zero wheel speed (best effort; used on shutdown)."""
        self.controller.stop()
        msg = JointState()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.name = list(self.joint_names)
        msg.velocity = [0.0, 0.0]
        self.wheel_pub.publish(msg)

    # -------------------------------------------------------------- callbacks
    def _on_cmd_vel(self, msg: Twist) -> None:
        self.controller.set_command(self._now_s(), msg.linear.x, msg.angular.z)

    def _on_wheel_states(self, msg: JointState) -> None:
        now = self._now_s()
        self._last_encoder_rx = now
        self._encoder_count += 1
        self._recent_count += 1
        try:
            il, ir = msg.name.index(self.joint_names[0]), msg.name.index(self.joint_names[1])
            left, right = float(msg.position[il]), float(msg.position[ir])
        except (ValueError, IndexError) as exc:
            self._encoder_malformed += 1
            self._recent_malformed += 1
            self._malformed_reason = (f"JointState lacks positions for {list(self.joint_names)} "
                                      f"(names {list(msg.name)}): {exc}")
            return
        stamp = msg.header.stamp
        if stamp.sec == 0 and stamp.nanosec == 0:
            stamp = self.get_clock().now().to_msg()   # unstamped reading: use the receipt time
        st = self.odometry.update(stamp.sec + stamp.nanosec * 1e-9, left, right)
        self._last_odom_status = st.status
        if st.status not in (OdomStatus.OK, OdomStatus.INITIALIZED):
            return
        out = Odometry()
        out.header.stamp = stamp
        out.header.frame_id = self.odom_frame
        out.child_frame_id = self.base_frame
        pose = st.to_pose3d()
        out.pose.pose.position.x, out.pose.pose.position.y, out.pose.pose.position.z = (
            float(v) for v in pose.position)
        (out.pose.pose.orientation.x, out.pose.pose.orientation.y, out.pose.pose.orientation.z,
         out.pose.pose.orientation.w) = (float(v) for v in pose.quaternion)
        out.pose.covariance = pose.covariance_flat()
        out.twist.twist.linear.x = float(st.v)
        out.twist.twist.angular.z = float(st.w)
        out.twist.covariance = [float(v) for v in st.twist_covariance_6x6().reshape(-1)]
        self.odom_pub.publish(out)

    def _on_control(self) -> None:
        cmd = self.controller.step(self._now_s())
        self._last_cmd = cmd
        msg = JointState()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.name = list(self.joint_names)
        msg.velocity = [float(cmd.left), float(cmd.right)]
        self.wheel_pub.publish(msg)

    def _on_diagnostics(self) -> None:
        now = self._now_s()
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        arr.status = [self._diag_cmd(now), self._diag_encoders(now), self._diag_odometry()]
        self.diag_pub.publish(arr)

    # ------------------------------------------------------------ diagnostics
    @staticmethod
    def _status(name: str, level: str, message: str, values: dict[str, Any]) -> DiagnosticStatus:
        s = DiagnosticStatus()
        s.name, s.hardware_id, s.level, s.message = name, "ugv", _level(level), message
        s.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        return s

    def _diag_cmd(self, now: float) -> DiagnosticStatus:
        cmd = self._last_cmd
        age = self.controller.command_age(now)
        values = {"age_s": f"{age:.3f}", "timeout_s": self.controller.limits.cmd_timeout}
        if cmd is None:
            return self._status("ugv_carrier: cmd_vel", "STALE", "control loop not running yet", values)
        values.update(v=f"{cmd.v:.3f}", w=f"{cmd.w:.3f}", left=f"{cmd.left:.3f}", right=f"{cmd.right:.3f}",
                      limited=cmd.limited)
        if cmd.status is CommandStatus.NO_COMMAND:
            return self._status("ugv_carrier: cmd_vel", "WARN", "no cmd_vel received: base stopped", values)
        if cmd.status is CommandStatus.STALE:
            return self._status("ugv_carrier: cmd_vel", "WARN", "cmd_vel stale: stopping the base", values)
        if cmd.status is CommandStatus.INVALID:
            return self._status("ugv_carrier: cmd_vel", "WARN", "non-finite cmd_vel ignored", values)
        return self._status("ugv_carrier: cmd_vel", "OK", "limited" if cmd.limited else "ok", values)

    def _diag_encoders(self, now: float) -> DiagnosticStatus:
        name = "ugv_carrier: wheel encoders"
        values = {"received": self._encoder_count, "malformed": self._encoder_malformed,
                  "timeout_s": self.encoder_timeout}
        recent, recent_bad = self._recent_count, self._recent_malformed
        self._recent_count = self._recent_malformed = 0
        if self._last_encoder_rx is None:
            return self._status(name, "STALE", "no /ugv/wheel_states received yet", values)
        age = now - self._last_encoder_rx
        values["age_s"] = f"{age:.3f}"
        if age > self.encoder_timeout:
            return self._status(name, "ERROR", f"wheel_states stale for {age:.2f} s: odometry not updating",
                                values)
        if recent_bad and recent_bad >= recent:
            return self._status(name, "ERROR", self._malformed_reason, values)
        if recent_bad:
            return self._status(name, "WARN", f"some messages malformed: {self._malformed_reason}", values)
        return self._status(name, "OK", "ok", values)

    def _diag_odometry(self) -> DiagnosticStatus:
        st = self.odometry.state()
        values = {"status": st.status.value, "rejected": st.rejected, "x": f"{st.x:.3f}", "y": f"{st.y:.3f}",
                  "yaw": f"{st.yaw:.4f}", "distance_m": f"{st.distance:.3f}",
                  "sigma_x": f"{math.sqrt(max(st.covariance[0, 0], 0.0)):.4f}",
                  "sigma_y": f"{math.sqrt(max(st.covariance[1, 1], 0.0)):.4f}",
                  "sigma_yaw": f"{math.sqrt(max(st.covariance[2, 2], 0.0)):.4f}"}
        name = "ugv_carrier: odometry"
        if st.status is OdomStatus.NO_DATA:
            return self._status(name, "STALE", "no encoder reading yet", values)
        if not st.valid:
            return self._status(name, "WARN", f"last reading rejected: {st.status.value}", values)
        return self._status(name, "OK", "ok", values)


def main(args: list[str] | None = None) -> int:
    """Console script ``marsupial-ugv-carrier`` (Jazzy pattern; ROS arguments after ``--ros-args``).

    SIGINT and SIGTERM only set a flag that ends the spin loop: rclpy's default handler raises
    ``KeyboardInterrupt`` wherever Python happens to be, and when that is inside a message
    conversion, ``take_message`` fails with a ``RuntimeError`` and the process exits 1 (seen under
    load; cf. ros/joint_state_publisher#117). With the flag, shutdown is always clean: the wheels
    are commanded to zero, the node destroyed, the context shut down, exit code 0.
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = threading.Event()
    previous = {sig: signal.signal(sig, lambda *_: stop.set()) for sig in (signal.SIGINT, signal.SIGTERM)}
    node: UgvCarrierNode | None = None
    rc = 0
    try:
        node = UgvCarrierNode()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while not stop.is_set() and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as exc:   # bad parameters: clear message, non-zero exit
        logging.basicConfig()
        _LOG.error("ugv_carrier: %s", exc)
        rc = 2
    finally:
        if node is not None:
            try:
                node.publish_stop()
            except Exception:  # noqa: BLE001 - context may already be shut down
                pass
            node.destroy_node()
        rclpy.try_shutdown()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return rc


if __name__ == "__main__":
    sys.exit(main())
