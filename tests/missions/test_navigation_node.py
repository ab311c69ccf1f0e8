"""The navigation node over real DDS: a scripted localizer and goal in, /uav/cmd and reel command out."""

from __future__ import annotations

import subprocess
import sys
import time

import pytest

pytestmark = pytest.mark.ros


def test_node_closes_the_set_point_on_the_estimate(ros_env):
    import rclpy
    from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
    from nav_msgs.msg import Odometry
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64
    from diagnostic_msgs.msg import DiagnosticArray

    proc = subprocess.Popen([sys.executable, "-m", "marsupial.navigation.node", "--ros-args",
                             "-p", "mode:=position", "-p", "world:=studio", "-p", "ki:=1.0"],
                            env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    rclpy.init()
    node = rclpy.create_node("nav_test_driver")
    try:
        reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        pose_pub = node.create_publisher(PoseWithCovarianceStamped, "/uav/pose", 10)
        odom_pub = node.create_publisher(Odometry, "/ugv/odom", 10)
        goal_pub = node.create_publisher(PoseStamped, "/uav/goal", reliable)
        cmds, lengths, diags = [], [], []
        node.create_subscription(PoseStamped, "/uav/cmd", lambda m: cmds.append(m), reliable)
        node.create_subscription(Float64, "/tether/length_cmd", lambda m: lengths.append(m.data), reliable)
        node.create_subscription(DiagnosticArray, "/diagnostics",
                                 lambda m: diags.extend(s for s in m.status if s.name == "navigation"), 10)
        # the "localizer" reads 0.2 m high; the UAV is wherever the last command put it
        uav = [0.2, 0.0, 1.0]
        deadline = time.monotonic() + 60.0
        goal_sent = False
        while time.monotonic() < deadline:
            now = node.get_clock().now().to_msg()
            odom = Odometry()
            odom.header.stamp, odom.header.frame_id = now, "odom"
            odom.pose.pose.orientation.w = 1.0
            odom_pub.publish(odom)
            est = PoseWithCovarianceStamped()
            est.header.stamp, est.header.frame_id = now, "odom"
            est.pose.pose.position.x, est.pose.pose.position.y, est.pose.pose.position.z = uav[0], uav[1], uav[2] + 0.2
            pose_pub.publish(est)
            if not goal_sent and goal_pub.get_subscription_count() > 0:
                goal = PoseStamped()
                goal.header.frame_id = "odom"
                goal.pose.position.x, goal.pose.position.z = 0.5, 1.2
                goal_pub.publish(goal)
                goal_sent = True
            rclpy.spin_once(node, timeout_sec=0.05)
            if cmds:
                c = cmds[-1].pose.position
                uav = [c.x, c.y, c.z]
            if goal_sent and cmds and abs(uav[2] - 1.0) < 0.01 and abs(uav[0] - 0.5) < 0.01:
                break
        assert goal_sent, "node never subscribed to /uav/goal"
        assert cmds, "no /uav/cmd received"
        assert abs(uav[0] - 0.5) < 0.01 and abs(uav[2] - 1.0) < 0.01, uav   # estimate on the goal
        assert cmds[-1].header.frame_id == "odom"
        assert lengths and all(v > 0.5 for v in lengths[-3:])
        assert diags
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    assert proc.returncode in (0, -15), proc.stderr.read()
