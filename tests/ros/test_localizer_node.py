"""The localizer node alone, in its own process, against a scripted publisher (no sim).

This is how a team plugs the localizer into its own stack: the exact command line is
:func:`localizer_cmd` below (and in src/marsupial/README_ros.md). The scripted publisher sends tether
readings of known catenaries; the node must publish the known positions, in ``reel`` and composed
into ``odom``; missing and stale inputs must give diagnostics, not poses.
"""

from __future__ import annotations

import math
import shutil
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from marsupial import frames
from marsupial.supervisor import StopTimeouts, Supervisor
from tether_localizer.frames import quat_to_matrix
from tether_localizer.node import LocalizerCore, StampBuffer, parse_tether_state
from tether_localizer.synthetic import readings_from_geometry

pytestmark = pytest.mark.ros

# span [m], rise [m], azimuth [rad], horizontal tension [N] of the scripted UAV positions
GEOMETRY = ([0.6, 1.0, 0.3, 0.5], [1.2, 0.8, -0.7, 1.5], [0.4, 1.5, 2.0, 0.8])
ODOM_T = (1.0, 2.0, 0.0)
ODOM_YAW = math.pi / 2
MOUNT = (0.1, 0.0, 0.45)


def localizer_cmd(extra: list[str]) -> list[str]:
    exe = shutil.which("marsupial-tether-localizer", path=str(Path(sys.executable).parent))
    assert exe, "console script marsupial-tether-localizer not installed"
    return [exe, "--ros-args", "-p", "method:=catenary", "-p", "imu_reference:=reel",
            "-p", f"reel_mount:=[{MOUNT[0]}, {MOUNT[1]}, {MOUNT[2]}]",
            "-r", "/tether/state:=/my/tether", "-r", "/uav/imu:=/my/imu",
            "-r", "/ugv/odom:=/my/odom", "-p", "diagnostics_period:=0.2",
            "-p", "max_skew:=0.02", *extra]


def _readings():
    g = np.array(GEOMETRY)
    return readings_from_geometry(g[:, 0], g[:, 1], g[:, 2], g[:, 3])


class _Harness:
    """Scripted publisher + listener in this test process (its own DDS participant)."""

    def __init__(self) -> None:
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import PoseWithCovarianceStamped
        from nav_msgs.msg import Odometry
        from rclpy.qos import qos_profile_sensor_data
        from sensor_msgs.msg import Imu, JointState

        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("scripted_team_stack", context=self.context)
        from rclpy.executors import SingleThreadedExecutor
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.JointState, self.Imu, self.Odometry = JointState, Imu, Odometry
        self.pub_tether = self.node.create_publisher(JointState, "/my/tether", qos_profile_sensor_data)
        self.pub_imu = self.node.create_publisher(Imu, "/my/imu", qos_profile_sensor_data)
        self.pub_odom = self.node.create_publisher(Odometry, "/my/odom", 10)
        self.reel: dict[int, np.ndarray] = {}
        self.odom: dict[int, np.ndarray] = {}
        self.cov: list[np.ndarray] = []
        self.diags: list[dict[str, str]] = []
        self.node.create_subscription(PoseWithCovarianceStamped, "/uav/pose_reel",
                                      lambda m: self._pose(m, self.reel), qos_profile_sensor_data)
        self.node.create_subscription(PoseWithCovarianceStamped, "/uav/pose",
                                      lambda m: self._pose(m, self.odom), qos_profile_sensor_data)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._diag, 10)
        self.r = _readings()
        self.k = 0
        self.last_publish = -1.0
        self.truth_index: dict[tuple[int, int], int] = {}

    def _pose(self, msg, store) -> None:
        p = msg.pose.pose.position
        key = (msg.header.stamp.sec, msg.header.stamp.nanosec)
        store[key] = (np.array([p.x, p.y, p.z]), msg.header.frame_id)
        self.cov.append(np.array(msg.pose.covariance).reshape(6, 6))

    def _diag(self, msg) -> None:
        for st in msg.status:
            if "tether localizer" in st.name:
                self.diags.append({"level": int.from_bytes(st.level, "little") if isinstance(st.level, bytes)
                                   else int(st.level), "message": st.message,
                                   **{kv.key: kv.value for kv in st.values}})

    def publish(self, tether: bool = True, imu: bool = True, odom: bool = True) -> None:
        """One scripted reading; poses are matched to the truth by their stamp."""
        self.k += 1
        i = self.k % len(GEOMETRY)
        stamp = self.node.get_clock().now().to_msg()
        self.truth_index[(stamp.sec, stamp.nanosec)] = i
        if tether:
            js = self.JointState()
            js.header.stamp = stamp
            # order-free by name: send them shuffled
            js.name = ["tether_azimuth", "tether_length", "tether_elevation"]
            js.position = [float(self.r.azimuth[i]), float(self.r.length[i]), float(self.r.elevation[i])]
            js.effort = [float(self.r.tension[i])]
            self.pub_tether.publish(js)
        if imu:
            m = self.Imu()
            m.header.stamp = stamp
            q = self.r.quat[i]
            m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w = map(float, q)
            self.pub_imu.publish(m)
        if odom:
            o = self.Odometry()
            o.header.stamp = stamp
            o.header.frame_id, o.child_frame_id = "odom", "base_link"
            o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z = ODOM_T
            q = frames.quat_from_rpy(0, 0, ODOM_YAW)
            (o.pose.pose.orientation.x, o.pose.pose.orientation.y, o.pose.pose.orientation.z,
             o.pose.pose.orientation.w) = map(float, q)
            cov = np.zeros((6, 6))
            cov[0, 0] = cov[1, 1] = 0.01 ** 2
            cov[5, 5] = 0.02 ** 2
            o.pose.covariance = [float(v) for v in cov.reshape(-1)]
            self.pub_odom.publish(o)

    def spin_for(self, seconds: float, **publish) -> None:
        """Publish at 20 Hz while spinning, for a bounded time."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if publish.get("active", True) and time.monotonic() - self.last_publish >= 0.05:
                self.last_publish = time.monotonic()
                self.publish(tether=publish.get("tether", True), imu=publish.get("imu", True),
                             odom=publish.get("odom", True))
            self.executor.spin_once(timeout_sec=0.01)

    def spin_until(self, predicate, timeout: float, **publish) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if predicate():
                return True
            self.spin_for(0.05, **publish)
        return predicate()

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)


@pytest.fixture
def harness(ros_env):
    h = _Harness()
    try:
        yield h
    finally:
        h.close()


def _expected_odom(p_reel: np.ndarray) -> np.ndarray:
    p_base = np.asarray(MOUNT) + p_reel
    return frames.transform_point(ODOM_T, frames.quat_from_rpy(0, 0, ODOM_YAW), p_base)


def test_node_alone_publishes_correct_poses(ros_env, harness, tmp_path: Path) -> None:
    with Supervisor(tmp_path, StopTimeouts(sigint=8, sigterm=3, sigkill=2)) as sup:
        node = sup.start("localizer", localizer_cmd([]), env=ros_env)
        ok = harness.spin_until(lambda: len(harness.odom) >= 15, timeout=60)
        assert ok, node.log_tail()
        for key, (p, frame) in list(harness.reel.items())[-10:]:
            i = harness.truth_index[key]
            assert frame == "reel"
            np.testing.assert_allclose(p, harness.r.position[i], atol=1e-6)
        for key, (p, frame) in list(harness.odom.items())[-10:]:
            i = harness.truth_index[key]
            assert frame == "odom"
            np.testing.assert_allclose(p, _expected_odom(harness.r.position[i]), atol=1e-6)
        c = harness.cov[-1]
        assert np.all(np.linalg.eigvalsh(c[:3, :3]) > 0)
        assert harness.spin_until(lambda: any(d["level"] == 0 for d in harness.diags), timeout=10)

        # stop the IMU: the node must report it (stale) and stop publishing poses
        harness.diags.clear()
        n_before = len(harness.reel)
        harness.spin_until(lambda: any("imu: stale" in d["message"] for d in harness.diags), timeout=15,
                           imu=False)
        assert any("imu: stale" in d["message"] and d["level"] == 2 for d in harness.diags), harness.diags[-3:]
        n_after_gap = len(harness.reel)
        harness.spin_for(1.0, imu=False)
        assert len(harness.reel) - n_after_gap <= 1  # nothing new without IMU
        assert n_after_gap >= n_before
        # dropped readings are counted, not turned into poses
        assert int(harness.diags[-1]["dropped_unpaired_imu"]) + int(harness.diags[-1]["dropped_stale"]) > 0

        # everything stops: tether stale
        harness.diags.clear()
        harness.spin_until(lambda: any("tether: stale" in d["message"] for d in harness.diags),
                           timeout=15, active=False)
        assert any("tether: stale" in d["message"] for d in harness.diags)
        codes = sup.stop()
    assert codes["localizer"] == 0, node.log_tail()


def test_bad_parameter_is_a_clear_error(ros_env, tmp_path: Path) -> None:
    import subprocess

    exe = localizer_cmd([])[0]
    out = subprocess.run([exe, "--ros-args", "-p", "method:=spline"], env=ros_env, capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 2
    assert "method" in out.stderr and "spline" in out.stderr


# ----------------------------------------------------------------------------- pure parts (no ROS)


def test_joint_state_is_read_by_name() -> None:
    r = parse_tether_state(["tether_azimuth", "tether_length", "tether_elevation"], [0.1, 2.0, 0.5], [], 3.0)
    assert (r.length, r.elevation, r.azimuth) == (2.0, 0.5, 0.1) and math.isnan(r.tension)
    with pytest.raises(ValueError, match="tether_length"):
        parse_tether_state(["a", "b", "c"], [1, 2, 3], [], 0.0)


def test_stamp_buffer_nearest_within_skew() -> None:
    b = StampBuffer()
    for t in (1.0, 1.1, 1.2):
        b.push(t, t, now=t)
    assert b.nearest(1.12, 0.05) == 1.1
    assert b.nearest(1.5, 0.05) is None
    assert b.newest == 1.2


def test_core_drops_stale_and_unpaired_readings() -> None:
    from tether_localizer import LocalizerParams, SensorNoise
    from tether_localizer.node import TetherReading
    from ugv_carrier.mount import ReelMount

    r = _readings()
    core = LocalizerCore("catenary", 0.02, 0.5, LocalizerParams(), SensorNoise(), ReelMount(),
                         imu_reference="reel")
    reading = TetherReading(10.0, float(r.length[0]), float(r.elevation[0]), float(r.azimuth[0]),
                            float(r.tension[0]))
    core.add_tether(reading, now=10.0)
    assert core.process(now=10.01) == []          # waits for the IMU
    core.imu.push(10.1, tuple(r.quat[0]), now=10.1)  # a later IMU: this reading can never pair
    assert core.process(now=10.1) == [] and core.counters.unpaired_imu == 1
    core.add_tether(reading, now=10.2)
    assert core.process(now=11.0) == [] and core.counters.stale == 1   # too old to publish
    core.add_tether(TetherReading(10.1, reading.length, reading.elevation, reading.azimuth, reading.tension),
                    now=10.1)
    out = core.process(now=10.12)
    assert len(out) == 1 and out[0]["frame"] == "reel"
    np.testing.assert_allclose(out[0]["position"], r.position[0], atol=1e-9)


def test_core_rotates_an_odom_referenced_attitude_into_the_reel_frame() -> None:
    """imu_reference=odom: the attitude goes through odometry and mount before the estimate."""
    from tether_localizer import LocalizerParams, SensorNoise
    from tether_localizer.node import TetherReading
    from ugv_carrier.mount import ReelMount
    from ugv_carrier.pose import Pose3D

    r = _readings()
    mount = ReelMount.from_rpy((0.1, 0.0, 0.45), (0.0, 0.0, 0.3))
    odom = Pose3D(np.array(ODOM_T), frames.quat_from_rpy(0, 0, ODOM_YAW))
    q_odom_reel = frames.quat_multiply(odom.quaternion, mount.quaternion)
    core = LocalizerCore("catenary", 0.02, 0.5, LocalizerParams(), SensorNoise(), mount, imu_reference="odom")
    for i in range(len(GEOMETRY)):
        t = 20.0 + i
        core.imu.push(t, tuple(frames.quat_multiply(q_odom_reel, r.quat[i])), now=t)
        core.odom.push(t, odom, now=t)
        core.add_tether(TetherReading(t, float(r.length[i]), float(r.elevation[i]), float(r.azimuth[i]),
                                      float(r.tension[i])), now=t)
        out = core.process(now=t + 0.03)
        reel = [o for o in out if o["frame"] == "reel"]
        assert len(reel) == 1, core.counters
        np.testing.assert_allclose(reel[0]["position"], r.position[i], atol=1e-6)
    # without odometry the attitude cannot be used: no pose, counted
    core = LocalizerCore("catenary", 0.02, 0.5, LocalizerParams(), SensorNoise(), mount, imu_reference="odom")
    core.imu.push(30.0, tuple(r.quat[0]), now=30.0)
    core.add_tether(TetherReading(30.0, float(r.length[0]), float(r.elevation[0]), float(r.azimuth[0])), now=30.0)
    assert core.process(now=30.1) == [] and core.counters.no_odom == 1


def test_core_localizes_in_the_level_frame_when_the_reel_is_mounted_tilted() -> None:
    """A pitched/rolled mount: the readings are in the tilted reel frame, the catenary hangs along
    gravity; the node passes the tilt to the estimator and the pose comes back in the reel frame."""
    from tether_localizer import LocalizerParams, SensorNoise
    from tether_localizer.node import TetherReading
    from ugv_carrier.mount import ReelMount

    r = _readings()
    mount = ReelMount.from_rpy((0.0, 0.0, 0.45), (0.1, -0.15, 0.0))
    q_m = np.asarray(mount.quaternion, dtype=float)
    R = quat_to_matrix(q_m)                                   # reel -> level
    core = LocalizerCore("catenary", 0.02, 0.5, LocalizerParams(), SensorNoise(), mount, imu_reference="reel")
    for i in range(len(GEOMETRY)):
        c = np.cos(r.elevation[i])
        t_level = np.array([c * np.cos(r.azimuth[i]), c * np.sin(r.azimuth[i]), np.sin(r.elevation[i])])
        t_reel = R.T @ t_level
        q_reel = frames.quat_multiply(q_m * np.array([-1.0, -1.0, -1.0, 1.0]), r.quat[i])
        t = 40.0 + i
        core.imu.push(t, tuple(q_reel), now=t)
        core.add_tether(TetherReading(t, float(r.length[i]), float(np.arcsin(t_reel[2])),
                                      float(np.arctan2(t_reel[1], t_reel[0])), float(r.tension[i])), now=t)
        out = [o for o in core.process(now=t + 0.03) if o["frame"] == "reel"]
        assert len(out) == 1, core.counters
        np.testing.assert_allclose(out[0]["position"], R.T @ r.position[i], atol=1e-9)
