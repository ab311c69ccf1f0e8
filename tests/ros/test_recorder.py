"""The recorder node writes a real rosbag2/MCAP folder over DDS, /tf included, and reads back."""

from __future__ import annotations

import json
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from marsupial.recording import read_messages, topic_counts
from marsupial.supervisor import StopTimeouts, Supervisor, python_target

pytestmark = pytest.mark.ros

PUBLISHER = textwrap.dedent("""
    import math, sys
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.qos import QoSProfile, DurabilityPolicy, qos_profile_sensor_data
    from sensor_msgs.msg import JointState
    from nav_msgs.msg import Odometry
    from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
    rclpy.init()
    node = rclpy.create_node("scripted_publisher")
    tether = node.create_publisher(JointState, "/tether/state", qos_profile_sensor_data)
    odom = node.create_publisher(Odometry, "/ugv/odom", 10)
    gt = node.create_publisher(PoseStamped, "/sim/ground_truth/ugv", qos_profile_sensor_data)
    est = node.create_publisher(PoseWithCovarianceStamped, "/uav/pose_reel", 10)
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    mount = node.create_publisher(PoseStamped, "/ugv/reel_mount", latched)
    m = PoseStamped(); m.header.frame_id = "base_link"; m.pose.position.z = 0.3; m.pose.orientation.w = 1.0
    mount.publish(m)
    k = 0
    def tick():
        global k
        k += 1
        stamp = node.get_clock().now().to_msg()
        js = JointState(); js.header.stamp = stamp
        js.name = ["tether_length", "tether_elevation", "tether_azimuth"]; js.position = [1.0 + 0.01 * k, 0.8, 0.0]
        js.effort = [0.5, 0.0, 0.0]
        tether.publish(js)
        o = Odometry(); o.header.stamp = stamp; o.header.frame_id = "odom"; o.child_frame_id = "base_link"
        o.pose.pose.position.x = 0.01 * k; o.pose.pose.orientation.w = 1.0
        odom.publish(o)
        g = PoseStamped(); g.header.stamp = stamp; g.header.frame_id = "map"
        g.pose.position.x = 1.0 + 0.01 * k; g.pose.orientation.w = 1.0   # map->odom = +1 m in x
        gt.publish(g)
        e = PoseWithCovarianceStamped(); e.header.stamp = stamp; e.header.frame_id = "reel"
        e.pose.pose.position.x = 0.5; e.pose.pose.position.z = 1.0; e.pose.pose.orientation.w = 1.0
        est.publish(e)
        if k % 20 == 0:
            print("tick", k, flush=True)
    node.create_timer(0.02, tick)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
""")


def test_recorder_writes_readable_mcap_with_tf(ros_env: dict[str, str], tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    with Supervisor(tmp_path / "logs", StopTimeouts(sigint=10, sigterm=3, sigkill=2)) as sup:
        rec = sup.start("recorder", python_target("marsupial.recorder_node:main", "--ros-args",
                                                   "-p", f"output:={bag}", "-p", "flush_period:=0.2"),
                        env=ros_env)
        sup.start("publisher", [sys.executable, "-c", PUBLISHER], env=ros_env)
        # bounded wait: the recorder logs each topic it subscribes to; then let data flow
        want = ["/tether/state", "/ugv/odom", "/sim/ground_truth/ugv", "/uav/pose_reel", "/ugv/reel_mount"]
        assert sup.wait_until(lambda: all(f"recording {t} " in rec.log_tail(20000) for t in want), 60), \
            rec.log_tail()
        mcap = bag / "bag.mcap"
        assert sup.wait_until(lambda: mcap.exists() and mcap.stat().st_size > 20000, 60)
        codes = sup.stop(["publisher", "recorder"])
    assert codes["recorder"] == 0, rec.log_tail()
    assert rec.stop_signal == "SIGINT"

    counts = topic_counts(bag)
    for topic in want + ["/tf", "/tf_static"]:
        assert counts.get(topic, 0) > 0, (topic, counts)
    map_odom = []
    for topic, msgtype, _, msg in read_messages(bag, ["/tf"]):
        assert msgtype == "tf2_msgs/msg/TFMessage"
        for tr in msg.transforms:
            if tr.header.frame_id == "map" and tr.child_frame_id == "odom":
                map_odom.append(tr.transform.translation.x)
    assert map_odom and np.allclose(map_odom, 1.0, atol=1e-9)
    meta = (bag / "metadata.yaml").read_text()
    assert "storage_identifier: mcap" in meta
    assert "marsupial.recorded_counts" in meta
    # the other library in the venv reads the same file
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    with (bag / "bag.mcap").open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        decoded = [m for _, _, _, m in reader.iter_decoded_messages(topics=["/tether/state"])]
    assert decoded[0].name == ["tether_length", "tether_elevation", "tether_azimuth"]
    n = len(decoded)
    assert n == counts["/tether/state"]
    assert json.loads(json.dumps(counts))
