"""Two teams in one recording (#11): every topic under its namespace, ``/tf`` with one tree per
team under the shared ``map``, and the evaluation reading one team of it."""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from marsupial import evaluation
from marsupial.recording import read_messages, topic_counts
from marsupial.supervisor import StopTimeouts, Supervisor, python_target

pytestmark = pytest.mark.ros

# a team's scripted streams on RELATIVE names, frames with the team's prefix; map -> odom = +OFFSET m in x
TEAM = textwrap.dedent("""
    import sys
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.qos import QoSProfile, DurabilityPolicy
    from nav_msgs.msg import Odometry
    from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
    prefix, offset = sys.argv[1], float(sys.argv[2])
    rclpy.init(args=sys.argv)
    node = rclpy.create_node("scripted_team")
    odom = node.create_publisher(Odometry, "ugv/odom", 10)
    gt = node.create_publisher(PoseStamped, "sim/ground_truth/ugv", 10)
    est = node.create_publisher(PoseWithCovarianceStamped, "uav/pose_reel", 10)
    mount = node.create_publisher(PoseStamped, "ugv/reel_mount",
                                  QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    m = PoseStamped(); m.header.frame_id = prefix + "base_link"; m.pose.position.z = 0.3; m.pose.orientation.w = 1.0
    mount.publish(m)
    k = 0
    def tick():
        global k
        k += 1
        stamp = node.get_clock().now().to_msg()
        o = Odometry(); o.header.stamp = stamp
        o.header.frame_id = prefix + "odom"; o.child_frame_id = prefix + "base_link"
        o.pose.pose.position.x = 0.01 * k; o.pose.pose.orientation.w = 1.0
        odom.publish(o)
        g = PoseStamped(); g.header.stamp = stamp; g.header.frame_id = "map"
        g.pose.position.x = offset + 0.01 * k; g.pose.orientation.w = 1.0
        gt.publish(g)
        e = PoseWithCovarianceStamped(); e.header.stamp = stamp; e.header.frame_id = prefix + "reel"
        e.pose.pose.position.x = offset; e.pose.pose.position.z = 1.0; e.pose.pose.orientation.w = 1.0
        est.publish(e)
    node.create_timer(0.02, tick)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
""")
OFFSETS = {"team1": 1.0, "team2": 3.0}


def test_recording_of_two_teams(ros_env: dict[str, str], tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    with Supervisor(tmp_path / "logs", StopTimeouts(sigint=10, sigterm=3, sigkill=2)) as sup:
        rec = sup.start("recorder", python_target("marsupial.recorder_node:main", "--ros-args",
                                                   "-p", f"output:={bag}", "-p", "flush_period:=0.2"),
                        env=ros_env)
        for team, off in OFFSETS.items():
            sup.start(team, [sys.executable, "-c", TEAM, f"{team}/", str(off), "--ros-args", "-r",
                             f"__ns:=/{team}"], env=ros_env)
        want = [f"/{t}/{n}" for t in OFFSETS for n in ("ugv/odom", "sim/ground_truth/ugv", "uav/pose_reel",
                                                        "ugv/reel_mount")]
        assert sup.wait_until(lambda: all(f"recording {t} " in rec.log_tail(40000) for t in want), 60), \
            rec.log_tail()
        mcap = bag / "bag.mcap"
        assert sup.wait_until(lambda: mcap.exists() and mcap.stat().st_size > 60000, 60)
        codes = sup.stop(["team1", "team2", "recorder"])
    assert codes["recorder"] == 0, rec.log_tail()

    counts = topic_counts(bag)
    assert not any(t in counts for t in ("/ugv/odom", "/uav/pose_reel")), counts
    edges: dict[tuple[str, str], list[float]] = {}
    for topic, _, _, msg in read_messages(bag, ["/tf", "/tf_static"]):
        for tr in msg.transforms:
            edges.setdefault((tr.header.frame_id, tr.child_frame_id), []).append(tr.transform.translation.x)
    for team, off in OFFSETS.items():
        p = f"{team}/"
        assert {("map", p + "odom"), (p + "odom", p + "base_link"), (p + "base_link", p + "reel"),
                (p + "reel", p + "uav")} <= set(edges), sorted(edges)
        # one tree per team under the shared map: map -> teamN/odom is that team's offset only
        assert np.allclose(edges[("map", p + "odom")], off, atol=1e-9)
    assert not any(child in ("odom", "reel", "uav") for _, child in edges), sorted(edges)

    # the evaluation reads one team of the recording
    for team, off in OFFSETS.items():
        r = evaluation.load_recording(bag, f"/{team}")
        assert len(r.odom) > 20 and len(r.ugv) > 20 and len(r.pose_reel) > 20
        assert np.allclose([p[0] for p, _ in r.pose_reel.values()], off)
        t, q = evaluation.odom_in_map(r)
        assert abs(t[0] - off) < 1e-6
    assert not evaluation.load_recording(bag).odom   # the root namespace has no team here

    # and the mission report's reader (one team at a time)
    from marsupial.mission_report.data import load_mission
    from marsupial.mission_report.report import write_report

    for team in OFFSETS:
        data = load_mission(tmp_path, namespace=f"/{team}")
        assert data.namespace == f"/{team}" and len(data.odom) > 20 and len(data.gt_ugv) > 20
        assert np.allclose(data.pose_reel.v[:, 0], OFFSETS[team])
    report = write_report(tmp_path, namespace="/team2")
    assert report.exists() and "report" in report.read_text().lower()
