"""The sim bridge alone (no carrier, no launcher): driven by /ugv/cmd_vel, /uav/cmd and the reel."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest

from marsupial.supervisor import StopTimeouts, Supervisor, python_target
from marsupial_sim.bridge_node import build_config, wheel_speeds_to_twist

pytestmark = pytest.mark.ros


def test_wheel_speeds_to_twist() -> None:
    v, w = wheel_speeds_to_twist(2.0, 2.0, 0.1, 0.5)
    assert (v, w) == pytest.approx((0.2, 0.0))
    v, w = wheel_speeds_to_twist(-1.0, 1.0, 0.1, 0.5)
    assert (v, w) == pytest.approx((0.0, 0.4))


def test_build_config_names_bad_parameters() -> None:
    values = {"noise_angle": -1.0}
    with pytest.raises(ValueError, match="angle_noise_rad"):
        build_config(lambda n, d: values.get(n, d))
    values = {"reel_mount": [0.0, 0.0]}
    with pytest.raises(ValueError, match="reel_mount"):
        build_config(lambda n, d: values.get(n, d))
    values = {"control_rate": 7.0}
    with pytest.raises(ValueError, match="control_hz"):
        build_config(lambda n, d: values.get(n, d))
    cfg = build_config(lambda n, d: {"uav_start": [0.5, 0.0, 1.0], "tether_initial_length": 1.2}.get(n, d))
    assert cfg.uav.start_offset_reel_m == (0.5, 0.0, 1.0) and cfg.tether.initial_length_m == 1.2


@pytest.mark.slow
def test_bridge_alone_driven_by_cmd_vel(ros_env: dict[str, str], tmp_path: Path) -> None:
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped, Twist
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import qos_profile_sensor_data
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("bridge_test_driver", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    got: dict[str, list] = {"clock": [], "ugv": [], "uav": [], "tether": [], "diag": []}
    node.create_subscription(Clock, "/clock", lambda m: got["clock"].append(m.clock.sec + 1e-9 * m.clock.nanosec), 10)
    node.create_subscription(PoseStamped, "/sim/ground_truth/ugv",
                             lambda m: got["ugv"].append((m.pose.position.x, m.pose.position.y)),
                             qos_profile_sensor_data)
    node.create_subscription(PoseStamped, "/sim/ground_truth/uav",
                             lambda m: got["uav"].append((m.pose.position.x, m.pose.position.y, m.pose.position.z)),
                             qos_profile_sensor_data)
    node.create_subscription(JointState, "/tether/state", lambda m: got["tether"].append(m), qos_profile_sensor_data)
    node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: got["diag"].extend(m.status), 10)
    cmd_vel = node.create_publisher(Twist, "/ugv/cmd_vel", 10)
    uav_cmd = node.create_publisher(PoseStamped, "/uav/cmd", 10)
    length = node.create_publisher(Float64, "/tether/length_cmd", 10)
    try:
        with Supervisor(tmp_path, StopTimeouts(sigint=8, sigterm=3, sigkill=2)) as sup:
            bridge = sup.start("sim", python_target(
                "marsupial_sim.bridge_node:main", "--ros-args", "-p", "ugv_input:=cmd_vel", "-p", "speed:=2.0",
                "-p", "uav_start:=[0.6, 0.0, 1.0]"), env=ros_env)

            def spin_until(pred, timeout):
                end = time.monotonic() + timeout
                while time.monotonic() < end and not pred():
                    tw = Twist()
                    tw.linear.x = 0.3
                    cmd_vel.publish(tw)
                    cmd = PoseStamped()
                    cmd.header.frame_id = "odom"
                    cmd.pose.position.x, cmd.pose.position.z = 1.0, 1.45   # 0.4 m ahead of the start
                    uav_cmd.publish(cmd)
                    length.publish(Float64(data=1.3))
                    executor.spin_once(timeout_sec=0.02)
                    if not bridge.alive():
                        raise AssertionError(bridge.log_tail())
                return pred()

            # 4 s of sim time *seen by this driver*: on a loaded machine discovery can take longer
            # than the first 4 s of a sim that starts running at once
            assert spin_until(lambda: got["clock"] and got["clock"][-1] > got["clock"][0] + 4.0, 90), \
                bridge.log_tail()
            assert len(got["ugv"]) > 20
            x0, y0 = got["ugv"][0]
            x1, y1 = got["ugv"][-1]
            assert x1 - x0 > 0.3, got["ugv"][::20]          # drove forward about 0.3 m/s x 4 s
            assert abs(y1 - y0) < 0.1
            ux, uy, uz = got["uav"][-1]
            assert abs(ux - (x0 + 1.0)) < 0.5 and uz > 1.0  # follows the odom set point
            js = got["tether"][-1]
            assert list(js.name) == ["tether_length", "tether_elevation", "tether_azimuth"]
            assert len(js.effort) == 1 and math.isfinite(js.effort[0])
            assert np.diff(got["clock"]).min() >= 0
            # a set point in an unknown frame is rejected and counted
            bad = PoseStamped()
            bad.header.frame_id = "reel"
            uav_cmd.publish(bad)

            def rejected() -> bool:
                for st in got["diag"]:
                    vals = {kv.key: kv.value for kv in st.values}
                    if st.name.startswith("sim_bridge") and int(vals.get("rejected_commands", 0)) > 0:
                        return True
                return False

            end = time.monotonic() + 30
            while time.monotonic() < end and not rejected():
                executor.spin_once(timeout_sec=0.05)
            assert rejected()
            codes = sup.stop()
        assert codes["sim"] == 0, bridge.log_tail()
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
