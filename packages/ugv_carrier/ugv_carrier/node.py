"""ROS 2 node of the UGV carrier: cmd_vel -> wheel commands, wheel encoders -> /ugv/odom.

A thin adapter over the pure cores (:mod:`ugv_carrier.diff_drive`, :mod:`ugv_carrier.odometry`,
:mod:`ugv_carrier.mount`). Topic names are relative (``ugv/odom``): ``--ros-args -r __ns:=/team1`` moves all of them;
``frame_prefix`` prefixes ``odom_frame`` and ``base_frame`` (``team1/odom``). Every parameter has a
descriptor (units, range, read-only); the speed / acceleration limits, ``cmd_timeout``,
``encoder_timeout`` and the ``health_*`` thresholds can change at run time. Topics (all remappable,
shown in the root namespace) and QoS:

| topic | type | dir | QoS |
|---|---|---|---|
| ``/ugv/cmd_vel`` | geometry_msgs/Twist (``linear.x`` [m/s], ``angular.z`` [rad/s]) | sub | reliable, depth 10 |
| ``/ugv/wheel_states`` | sensor_msgs/JointState, ``position`` = wheel angle [rad] | sub | sensor data (best effort) |
| ``/ugv/odom`` | nav_msgs/Odometry, ``odom`` -> ``base_link`` | pub | system default (reliable), depth 10 |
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
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import JointState

from marsupial_core import frames
from marsupial_ros import params as rp
from marsupial_ros.diagnostics import qualified
from marsupial_ros.health import OutputHealth
from marsupial_ros.qos import LATCHED, RELIABLE, SENSOR_PUB, SENSOR_SUB
from ugv_carrier.diff_drive import CommandStatus, DiffDriveController, DiffDriveLimits
from ugv_carrier.mount import ReelMount
from ugv_carrier.odometry import (DiffDriveParams, OdometryNoise, OdometryOptions, OdomStatus,
                                  WheelOdometry)

__all__ = ["UgvCarrierNode", "main"]

_LOG = logging.getLogger(__name__)

RELIABLE_10 = RELIABLE

_O, _N, _L, _DP = OdometryOptions(), OdometryNoise(), DiffDriveLimits(), DiffDriveParams()
#: the node's parameters (units in the descriptions); ``dynamic`` ones can change at run time
PARAMS: tuple[rp.Spec, ...] = (
    rp.Spec("wheel_radius", _DP.wheel_radius, "wheel radius [m]", low=0.0, high=10.0, low_open=True),
    rp.Spec("track_width", _DP.track_width, "effective track width of the diff drive [m]", low=0.0, high=100.0,
            low_open=True),
    rp.Spec("left_wheel_joint", "left_wheel", "joint name of the left wheel in wheel_states / wheel_cmd"),
    rp.Spec("right_wheel_joint", "right_wheel", "joint name of the right wheel in wheel_states / wheel_cmd"),
    rp.Spec("odom_frame", frames.ODOM, "frame of ugv/odom (frame_prefix is added)"),
    rp.Spec("base_frame", frames.BASE_LINK, "child frame of ugv/odom and frame of ugv/reel_mount (frame_prefix "
            "is added)"),
    rp.Spec("k_left", _N.k_left, "left wheel distance noise [m^2/m]", low=0.0, high=10.0),
    rp.Spec("k_right", _N.k_right, "right wheel distance noise [m^2/m]", low=0.0, high=10.0),
    rp.Spec("sigma_z", _N.sigma_z, "1-sigma height noise of the planar odometry [m]", low=0.0, high=100.0),
    rp.Spec("sigma_roll_pitch", _N.sigma_roll_pitch, "1-sigma roll / pitch of the planar odometry [rad]", low=0.0,
            high=math.pi),
    rp.Spec("max_wheel_rate_check", _O.max_wheel_rate, "encoder jump bound: faster wheel rates are rejected [rad/s]",
            low=0.0, high=10000.0, low_open=True),
    rp.Spec("max_linear_speed", _L.max_linear_speed, "speed limit [m/s]", low=0.0, high=100.0, low_open=True,
            dynamic=True),
    rp.Spec("max_angular_speed", _L.max_angular_speed, "yaw rate limit [rad/s]", low=0.0, high=100.0,
            low_open=True, dynamic=True),
    rp.Spec("max_linear_accel", _L.max_linear_accel, "acceleration limit [m/s^2]", low=0.0, high=100.0,
            low_open=True, dynamic=True),
    rp.Spec("max_angular_accel", _L.max_angular_accel, "yaw acceleration limit [rad/s^2]", low=0.0, high=1000.0,
            low_open=True, dynamic=True),
    rp.Spec("max_wheel_speed", _L.max_wheel_speed, "wheel speed limit [rad/s]", low=0.0, high=10000.0,
            low_open=True, dynamic=True),
    rp.Spec("cmd_timeout", _L.cmd_timeout, "a cmd_vel older than this stops the base [s]", low=0.0, high=60.0,
            low_open=True, dynamic=True),
    rp.Spec("hard_stop_on_timeout", False, "stop at once on a command timeout (else ramp down)", dynamic=True),
    rp.Spec("control_rate", 20.0, "rate of ugv/wheel_cmd [Hz]", low=0.1, high=1000.0),
    rp.Spec("encoder_timeout", 0.5, "wheel_states older than this: odometry stale [s]", low=0.0, high=60.0,
            low_open=True, dynamic=True),
    rp.Spec("diagnostics_rate", 2.0, "rate of /diagnostics [Hz]", low=0.0167, high=20.0),
    rp.Spec("reel_mount", [*frames.DEFAULT_REEL_MOUNT_XYZ, *frames.DEFAULT_REEL_MOUNT_RPY],
            "base_link -> reel: xyz [m] (+ rpy [rad] or quaternion xyzw), published latched on ugv/reel_mount",
            low=-100.0, high=100.0, lengths=(3, 6, 7)),
    rp.FRAME_PREFIX,
    *rp.health_specs(warn_age=1.0, error_age=3.0),
)
#: Parameter defaults (name -> value), kept for callers that read them from here
_DEFAULTS: dict[str, Any] = {s.name: s.default for s in PARAMS}


def _level(name: str) -> bytes:
    return getattr(DiagnosticStatus, name)


class UgvCarrierNode(Node):
    """The carrier node; see the module docstring for topics."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("ugv_carrier", **kwargs)
        self.p = p = rp.declare(self, PARAMS, apply=self._apply)
        self.prefix = frames.normalize_prefix(p["frame_prefix"])
        # Core objects validate their own fields and raise ValueError naming the field.
        self.params = DiffDriveParams(wheel_radius=float(p["wheel_radius"]), track_width=float(p["track_width"]))
        noise = OdometryNoise(k_left=float(p["k_left"]), k_right=float(p["k_right"]),
                              sigma_z=float(p["sigma_z"]), sigma_roll_pitch=float(p["sigma_roll_pitch"]))
        self.odometry = WheelOdometry(self.params, noise,
                                      OdometryOptions(max_wheel_rate=float(p["max_wheel_rate_check"])))
        self.controller = DiffDriveController(self.params, self._limits(p))
        try:
            self.mount = ReelMount.from_list(list(p["reel_mount"]))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"parameter reel_mount: {exc}") from exc
        self.joint_names = (str(p["left_wheel_joint"]), str(p["right_wheel_joint"]))
        self.odom_frame = frames.prefixed(str(p["odom_frame"]), self.prefix)
        self.base_frame = frames.prefixed(str(p["base_frame"]), self.prefix)
        self.encoder_timeout = float(p["encoder_timeout"])
        self.odom_health = OutputHealth("ugv/odom", rp.thresholds_of(p), start=self._now_s())

        self.odom_pub = self.create_publisher(Odometry, "ugv/odom", SENSOR_PUB)
        self.wheel_pub = self.create_publisher(JointState, "ugv/wheel_cmd", RELIABLE)
        self.mount_pub = self.create_publisher(PoseStamped, "ugv/reel_mount", LATCHED)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", RELIABLE)
        self.create_subscription(Twist, "ugv/cmd_vel", self._on_cmd_vel, RELIABLE)
        self.create_subscription(JointState, "ugv/wheel_states", self._on_wheel_states, SENSOR_SUB)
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

    # ---------------------------------------------------------------- parameters
    @staticmethod
    def _limits(p) -> DiffDriveLimits:
        return DiffDriveLimits(
            max_linear_speed=float(p["max_linear_speed"]), max_angular_speed=float(p["max_angular_speed"]),
            max_linear_accel=float(p["max_linear_accel"]), max_angular_accel=float(p["max_angular_accel"]),
            max_wheel_speed=float(p["max_wheel_speed"]), cmd_timeout=float(p["cmd_timeout"]),
            hard_stop_on_timeout=bool(p["hard_stop_on_timeout"]))

    def _apply(self, changes: dict) -> None:
        """A run-time change (already range-checked): built first, assigned last."""
        p = {**self.p, **changes}
        limits, thresholds = self._limits(p), rp.thresholds_of(p)
        self.controller.limits = limits
        self.encoder_timeout = float(p["encoder_timeout"])
        self.odom_health.thresholds = thresholds
        self.get_logger().info(f"parameters changed: {changes}")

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
            self.odom_health.dropped(now, "malformed wheel_states")
            return
        stamp = msg.header.stamp
        if stamp.sec == 0 and stamp.nanosec == 0:
            stamp = self.get_clock().now().to_msg()   # unstamped reading: use the receipt time
        st = self.odometry.update(stamp.sec + stamp.nanosec * 1e-9, left, right)
        self._last_odom_status = st.status
        if st.status not in (OdomStatus.OK, OdomStatus.INITIALIZED):
            self.odom_health.dropped(now, f"encoder reading rejected: {st.status.value}")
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
        self.odom_health.published(now)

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
        arr.status = [self._diag_cmd(now), self._diag_encoders(now), self._diag_odometry(now)]
        self.diag_pub.publish(arr)

    # ------------------------------------------------------------ diagnostics
    def _status(self, name: str, level: str, message: str, values: dict[str, Any]) -> DiagnosticStatus:
        s = DiagnosticStatus()
        name = qualified(name, self.get_namespace())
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

    def _diag_odometry(self, now: float) -> DiagnosticStatus:
        st = self.odometry.state()
        # odometry is expected once the encoders have spoken (before that: STALE below)
        h_level, h_message, h_values = self.odom_health.evaluate(now, expected=self._last_encoder_rx is not None)
        values = {"status": st.status.value, "rejected": st.rejected, "x": f"{st.x:.3f}", "y": f"{st.y:.3f}",
                  "yaw": f"{st.yaw:.4f}", "distance_m": f"{st.distance:.3f}",
                  "sigma_x": f"{math.sqrt(max(st.covariance[0, 0], 0.0)):.4f}",
                  "sigma_y": f"{math.sqrt(max(st.covariance[1, 1], 0.0)):.4f}",
                  "sigma_yaw": f"{math.sqrt(max(st.covariance[2, 2], 0.0)):.4f}"}
        values.update({f"output.{k}": v for k, v in h_values.items()})
        name = "ugv_carrier: odometry"
        if st.status is OdomStatus.NO_DATA:
            return self._status(name, "STALE", "no encoder reading yet", values)
        if h_level >= 2:
            return self._status(name, "ERROR", h_message, values)
        if not st.valid:
            return self._status(name, "WARN", f"last reading rejected: {st.status.value}", values)
        if h_level == 1:
            return self._status(name, "WARN", h_message, values)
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
