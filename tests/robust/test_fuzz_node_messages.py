"""Fuzz over real DDS: generated /tether/state, /uav/imu and /ugv/odom messages (hypothesis) sent
to a running localizer node. The node never dies, and whatever it publishes is finite, with an
orientation variance that is either measured or marked unknown (issue #13)."""

from __future__ import annotations

import math
import os
import random
import shutil
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from marsupial.ros_env import isolated_ros_env, release_domain
from marsupial.supervisor import StopTimeouts, Supervisor
from tether_localizer.pairing import UNKNOWN_ROTATION_VARIANCE

pytestmark = pytest.mark.ros

floats = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.floats(-3.0, 3.0),
                   st.sampled_from([0.0, 1e300, -1e300, math.nan, math.inf]))
names = st.lists(st.sampled_from(["tether_length", "tether_elevation", "tether_azimuth", "x", ""]), max_size=5)
messages = st.lists(st.one_of(
    st.tuples(st.just("tether"), names, st.lists(floats, max_size=5), st.lists(floats, max_size=2),
              st.floats(-200.0, 200.0)),
    st.tuples(st.just("tether_ok"), st.floats(0.3, 5.0), st.floats(0.1, 1.4), st.floats(-3.0, 3.0),
              st.floats(-200.0, 200.0)),
    st.tuples(st.just("imu"), st.tuples(floats, floats, floats, floats), st.floats(-200.0, 200.0)),
    st.tuples(st.just("odom"), st.tuples(floats, floats, floats), st.tuples(floats, floats, floats, floats),
              st.floats(-200.0, 200.0)),
), min_size=1, max_size=8)


class _Fuzzer:
    def __init__(self) -> None:
        import rclpy
        from geometry_msgs.msg import PoseWithCovarianceStamped
        from nav_msgs.msg import Odometry
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import qos_profile_sensor_data
        from sensor_msgs.msg import Imu, JointState

        self.rclpy, self.JointState, self.Imu, self.Odometry = rclpy, JointState, Imu, Odometry
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("message_fuzzer", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.pubs = {"tether": self.node.create_publisher(JointState, "/tether/state", qos_profile_sensor_data),
                     "imu": self.node.create_publisher(Imu, "/uav/imu", qos_profile_sensor_data),
                     "odom": self.node.create_publisher(Odometry, "/ugv/odom", 10)}
        self.poses: list = []
        for topic in ("/uav/pose_reel", "/uav/pose"):
            self.node.create_subscription(PoseWithCovarianceStamped, topic, self.poses.append, qos_profile_sensor_data)

    def stamp(self, offset: float):
        from rclpy.time import Time

        ns = self.node.get_clock().now().nanoseconds + int(offset * 1e9)
        return Time(nanoseconds=max(ns, 0)).to_msg()

    def send(self, msgs) -> None:
        for m in msgs:
            kind = m[0]
            if kind in ("tether", "tether_ok"):
                js = self.JointState()
                if kind == "tether":
                    _, nm, pos, eff, off = m
                    js.name, js.position, js.effort = nm, [float(v) for v in pos], [float(v) for v in eff]
                else:
                    _, length, el, az, off = m
                    js.name = ["tether_length", "tether_elevation", "tether_azimuth"]
                    js.position = [length, el, az]
                js.header.stamp = self.stamp(off)
                self.pubs["tether"].publish(js)
            elif kind == "imu":
                msg = self.Imu()
                msg.header.stamp = self.stamp(m[2])
                msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = map(float, m[1])
                self.pubs["imu"].publish(msg)
            else:
                o = self.Odometry()
                o.header.stamp = self.stamp(m[3])
                o.header.frame_id = "odom"
                p, q = o.pose.pose.position, o.pose.pose.orientation
                p.x, p.y, p.z = map(float, m[1])
                q.x, q.y, q.z, q.w = map(float, m[2])
                self.pubs["odom"].publish(o)
            self.executor.spin_once(timeout_sec=0.0)

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.02)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)


@pytest.fixture(scope="module")
def running(tmp_path_factory):
    env = isolated_ros_env(seed=random.SystemRandom().randrange(1 << 30))
    saved = {k: os.environ.get(k) for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "RMW_IMPLEMENTATION")}
    for k in saved:
        os.environ[k] = env[k]
    exe = shutil.which("marsupial-tether-localizer", path=str(Path(sys.executable).parent))
    sup = Supervisor(tmp_path_factory.mktemp("logs"), StopTimeouts(sigint=8, sigterm=3, sigkill=2))
    child = sup.start("localizer", [exe, "--ros-args", "-p", "method:=catenary", "-p", "imu_reference:=odom"],
                      env=env)
    fuzzer = _Fuzzer()
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and fuzzer.node.count_subscribers("/tether/state") < 1:
            fuzzer.spin(0.1)
        yield fuzzer, child
    finally:
        fuzzer.close()
        codes = sup.stop()
        release_domain(env["ROS_DOMAIN_ID"])
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        assert codes["localizer"] == 0, child.log_tail()


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(messages)
def test_generated_messages_never_kill_the_node_nor_give_bad_poses(running, msgs) -> None:
    fuzzer, child = running
    fuzzer.send(msgs)
    fuzzer.spin(0.15)
    assert child.alive(), child.log_tail()
    for pose in fuzzer.poses:
        p = pose.pose.pose.position
        cov = np.asarray(pose.pose.covariance, dtype=float).reshape(6, 6)
        assert np.isfinite([p.x, p.y, p.z]).all() and np.isfinite(cov).all()
        rot = cov[3, 3]
        assert rot == UNKNOWN_ROTATION_VARIANCE or rot < 1.0
        q = pose.pose.pose.orientation
        assert abs(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w - 1.0) < 1e-6
    fuzzer.poses.clear()
    assert "Traceback" not in child.log_tail(20000)
