"""The ugv_carrier node alone (separate OS process, real DDS) against a scripted publisher.

This is how a team plugs the carrier node into its own stack: wheel encoder JointStates in,
/ugv/odom out; cmd_vel in, wheel velocity commands out; diagnostics on staleness.
"""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import time
from collections.abc import Callable

import pytest

pytestmark = pytest.mark.ros

import rclpy

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from geometry_msgs.msg import PoseStamped, Twist  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

R, B = 0.2, 0.5
WAIT = 30.0  # [s] bound on every wait (the machine is shared and loaded)


def _start_node(env: dict[str, str], *params: str) -> subprocess.Popen:
    args = [sys.executable, "-m", "ugv_carrier.node", "--ros-args",
            "-p", f"wheel_radius:={R}", "-p", f"track_width:={B}"]
    for p in params:
        args += ["-p", p]
    return subprocess.Popen(args, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def _stop_node(proc: subprocess.Popen) -> str:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return proc.stdout.read() if proc.stdout else ""


class _Probe:
    """Test-side ROS participant in its own rclpy context."""

    def __init__(self) -> None:
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx)
        self.node = rclpy.create_node("carrier_probe", context=self.ctx)
        self.exec = rclpy.executors.SingleThreadedExecutor(context=self.ctx)
        self.exec.add_node(self.node)
        self.odom: list[Odometry] = []
        self.wheel_cmd: list[JointState] = []
        self.mount: list[PoseStamped] = []
        self.diag: list[DiagnosticArray] = []
        rel = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.node.create_subscription(Odometry, "/ugv/odom", self.odom.append, rel)
        self.node.create_subscription(JointState, "/ugv/wheel_cmd", self.wheel_cmd.append, rel)
        self.node.create_subscription(PoseStamped, "/ugv/reel_mount", self.mount.append, latched)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self.diag.append, rel)
        self.enc_pub = self.node.create_publisher(JointState, "/ugv/wheel_states", qos_profile_sensor_data)
        self.cmd_pub = self.node.create_publisher(Twist, "/ugv/cmd_vel", QoSProfile(depth=10))
        self.clock_pub = self.node.create_publisher(Clock, "/clock", QoSProfile(depth=10))

    def spin_until(self, pred: Callable[[], bool], timeout: float = WAIT,
                   each: Callable[[], None] | None = None, period: float = 0.05) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if each is not None:
                each()
            self.exec.spin_once(timeout_sec=period)
            if pred():
                return True
        return pred()

    def encoders(self, t: float, left: float, right: float, names=("left_wheel", "right_wheel")) -> None:
        msg = JointState()
        msg.header.stamp.sec = int(math.floor(t))
        msg.header.stamp.nanosec = int(round((t - math.floor(t)) * 1e9))
        msg.name = list(names)
        msg.position = [left, right]
        self.enc_pub.publish(msg)

    def diag_status(self, name: str) -> DiagnosticStatus | None:
        for arr in reversed(self.diag):
            for s in arr.status:
                if s.name == name:
                    return s
        return None

    def close(self) -> None:
        self.exec.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.ctx)


def _stamp(msg) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


@pytest.fixture
def probe(ros_env):
    p = _Probe()
    yield p
    p.close()


def test_node_alone_odometry_wheel_commands_and_diagnostics(ros_env, probe: _Probe) -> None:
    proc = _start_node(ros_env, "cmd_timeout:=0.5", "max_linear_accel:=100.0", "encoder_timeout:=0.5",
                       "reel_mount:=[0.1, 0.0, 0.5, 0.0, 0.0, 0.0]")
    try:
        # latched reel mount arrives once the node is up
        assert probe.spin_until(lambda: bool(probe.mount)), _stop_node(proc)
        m = probe.mount[-1]
        assert m.header.frame_id == "base_link"
        assert (m.pose.position.x, m.pose.position.z, m.pose.orientation.w) == pytest.approx((0.1, 0.5, 1.0))
        assert probe.spin_until(lambda: probe.enc_pub.get_subscription_count() > 0)
        assert probe.spin_until(lambda: probe.node.count_publishers("/ugv/odom") > 0)

        # Scripted encoders: a constant-curvature arc for 1 s (left 3 rad/s, right 5 rad/s on a
        # 0.2 m wheel, 0.5 m track: v = 0.8 m/s, w = 0.8 rad/s), then standing still.
        t0, rate_l, rate_r = 100.0, 3.0, 5.0
        v, w = 0.8, 0.8
        state = {"k": 0}

        def publish_next() -> None:
            k = state["k"]
            t = t0 + 0.05 * k
            probe.encoders(t, rate_l * 0.05 * min(k, 20), rate_r * 0.05 * min(k, 20))
            state["k"] += 1

        assert probe.spin_until(lambda: bool(probe.odom) and _stamp(probe.odom[-1]) >= t0 + 1.5,
                                each=publish_next, period=0.02)
        first = probe.odom[0]
        assert first.header.frame_id == "odom" and first.child_frame_id == "base_link"
        t_first = _stamp(first)
        last = probe.odom[-1]
        # Exact arc integration of absolute encoder angles: the pose is exact even if best-effort
        # readings were dropped (the arc from the first reading the node got to t0 + 1 s).
        dur = t0 + 1.0 - t_first
        p = last.pose.pose
        assert p.position.x == pytest.approx(v / w * math.sin(w * dur), abs=1e-9)
        assert p.position.y == pytest.approx(v / w * (1 - math.cos(w * dur)), abs=1e-9)
        assert (p.orientation.z, p.orientation.w) == pytest.approx(
            (math.sin(w * dur / 2), math.cos(w * dur / 2)), abs=1e-9)
        assert last.twist.twist.linear.x == pytest.approx(0.0, abs=1e-9)   # standing now
        moving = [o for o in probe.odom if t0 + 0.1 < _stamp(o) <= t0 + 1.0]
        assert moving and all(o.twist.twist.linear.x == pytest.approx(v) for o in moving)
        assert all(o.twist.twist.angular.z == pytest.approx(w) for o in moving)
        cov = list(last.pose.covariance)
        assert cov[0] > 0.0 and cov[35] > 0.0 and cov[14] > 0.0

        # cmd_vel -> wheel velocities (0.5 m/s, 0.4 rad/s): left (0.5-0.1)/0.2, right (0.5+0.1)/0.2
        cmd = Twist()
        cmd.linear.x, cmd.angular.z = 0.5, 0.4

        def driving() -> bool:
            return bool(probe.wheel_cmd) and list(probe.wheel_cmd[-1].velocity) == pytest.approx([2.0, 3.0])

        assert probe.spin_until(driving, each=lambda: probe.cmd_pub.publish(cmd))
        assert list(probe.wheel_cmd[-1].name) == ["left_wheel", "right_wheel"]
        # stop sending cmd_vel: the base stops after cmd_timeout, diagnostics say why
        assert probe.spin_until(lambda: list(probe.wheel_cmd[-1].velocity) == [0.0, 0.0])
        assert probe.spin_until(lambda: (s := probe.diag_status("ugv_carrier: cmd_vel")) is not None
                                and "stale" in s.message)
        # encoders stopped too: stale encoder diagnostic at ERROR
        assert probe.spin_until(lambda: (s := probe.diag_status("ugv_carrier: wheel encoders")) is not None
                                and s.level == DiagnosticStatus.ERROR and "stale" in s.message)

        # malformed readings (wrong joint names) are diagnosed, never crash the node
        n_odom = len(probe.odom)
        assert probe.spin_until(
            lambda: (s := probe.diag_status("ugv_carrier: wheel encoders")) is not None
            and s.level in (DiagnosticStatus.WARN, DiagnosticStatus.ERROR) and "lacks" in s.message,
            each=lambda: probe.encoders(200.0, 0.0, 0.0, names=("a", "b")))
        assert len(probe.odom) == n_odom
        assert proc.poll() is None
    finally:
        out = _stop_node(proc)
    assert proc.returncode == 0, out


def test_node_uses_sim_time(ros_env, probe: _Probe) -> None:
    proc = _start_node(ros_env, "use_sim_time:=true")
    try:
        assert probe.spin_until(lambda: probe.clock_pub.get_subscription_count() > 0), _stop_node(proc)
        clock = {"t": 5000.0}

        def tick() -> None:
            clock["t"] += 0.01
            msg = Clock()
            msg.clock.sec = int(clock["t"])
            msg.clock.nanosec = int((clock["t"] % 1.0) * 1e9)
            probe.clock_pub.publish(msg)

        # the control timer runs on the sim clock: wheel commands carry sim-time stamps
        assert probe.spin_until(lambda: bool(probe.wheel_cmd) and _stamp(probe.wheel_cmd[-1]) > 5000.0,
                                each=tick, period=0.01)
        assert _stamp(probe.wheel_cmd[-1]) <= clock["t"] + 1e-6
    finally:
        out = _stop_node(proc)
    assert proc.returncode == 0, out


def test_bad_parameter_exits_non_zero_with_a_clear_message(ros_env) -> None:
    proc = _start_node(ros_env, "reel_mount:=[1.0, 2.0]")
    try:
        proc.wait(timeout=WAIT)
    finally:
        out = _stop_node(proc)
    assert proc.returncode == 2
    assert "reel_mount" in out
