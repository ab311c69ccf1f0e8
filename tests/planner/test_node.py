"""The planner node over real DDS in this process: scripted inputs, bounded waits."""

from __future__ import annotations

import time

import pytest

pytestmark = pytest.mark.ros

import rclpy


def _spin_until(executor, cond, timeout: float = 20.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
        if cond():
            return True
    return False


def test_planner_node_publishes_paths_and_diagnoses_failures(ros_env) -> None:
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
    from nav_msgs.msg import Odometry, Path
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64MultiArray

    from tether_planner.node import PlannerNode

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    executor = SingleThreadedExecutor(context=ctx)
    planner = tester = None
    try:
        planner = PlannerNode(context=ctx, parameter_overrides=[
            Parameter("world", value="cluttered"), Parameter("kind", value="uav"),
            Parameter("max_tether_length", value=6.0), Parameter("time_budget", value=1.0),
            Parameter("path_step", value=0.3)])
        tester = rclpy.create_node("planner_tester", context=ctx)
        executor.add_node(planner)
        executor.add_node(tester)
        got: dict[str, list] = {"uav": [], "ugv": [], "sched": [], "diag": []}
        latched = QoSProfile(depth=5, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        tester.create_subscription(Path, "/uav/path", got["uav"].append, latched)
        tester.create_subscription(Path, "/ugv/path", got["ugv"].append, latched)
        tester.create_subscription(Float64MultiArray, "/tether/length_schedule", got["sched"].append, latched)
        tester.create_subscription(DiagnosticArray, "/diagnostics", got["diag"].append, 10)
        goal_pub = tester.create_publisher(PoseStamped, "/uav/goal",
                                           QoSProfile(depth=5, reliability=ReliabilityPolicy.RELIABLE))
        pose_pub = tester.create_publisher(PoseWithCovarianceStamped, "/uav/pose", 10)
        odom_pub = tester.create_publisher(Odometry, "/ugv/odom", 10)

        def goal(x, y, z) -> PoseStamped:
            g = PoseStamped()
            g.header.frame_id = "odom"
            g.pose.position.x, g.pose.position.y, g.pose.position.z = x, y, z
            g.pose.orientation.w = 1.0
            return g

        assert _spin_until(executor, lambda: goal_pub.get_subscription_count() > 0
                           and pose_pub.get_subscription_count() > 0)
        # 1. a goal before any pose: diagnosed, not ignored
        goal_pub.publish(goal(2.0, 0.3, 1.2))
        assert _spin_until(executor, lambda: len(got["diag"]) >= 1)
        st = got["diag"][-1].status[0]
        assert st.level == DiagnosticStatus.ERROR and "/uav/pose" in st.message

        # 2. poses arrive, then a goal through the doorway: paths and schedule
        def feed() -> None:
            p = PoseWithCovarianceStamped()
            p.header.frame_id = "odom"
            p.pose.pose.position.x, p.pose.pose.position.z = -2.5, 1.45
            pose_pub.publish(p)
            o = Odometry()
            o.header.frame_id = "odom"
            o.pose.pose.position.x = -2.5
            o.pose.pose.orientation.w = 1.0
            odom_pub.publish(o)

        assert _spin_until(executor, lambda: (feed(), planner.uav_pose is not None and planner.ugv_pose is not None)[1])
        goal_pub.publish(goal(2.0, 0.3, 1.2))
        assert _spin_until(executor, lambda: got["uav"] and got["ugv"] and got["sched"] and len(got["diag"]) >= 2)
        uav_path, ugv_path, sched = got["uav"][-1], got["ugv"][-1], got["sched"][-1]
        assert uav_path.header.frame_id == "odom"
        n = len(uav_path.poses)
        assert n >= 2 and len(ugv_path.poses) == n and len(sched.data) == n
        assert sched.layout.dim[0].label == "tether_length" and sched.layout.dim[0].size == n
        last = uav_path.poses[-1].pose.position
        assert (last.x, last.y, last.z) == pytest.approx((2.0, 0.3, 1.2))
        assert all(0.3 <= L <= 6.0 for L in sched.data)
        ok = got["diag"][-1].status[0]
        assert ok.level == DiagnosticStatus.OK and ok.name == "planner"

        # 3. a goal beyond the 6 m tether: an ERROR diagnostic with the reason
        goal_pub.publish(goal(3.5, -2.0, 1.5))
        assert _spin_until(executor, lambda: len(got["diag"]) >= 3)
        bad = got["diag"][-1].status[0]
        assert bad.level == DiagnosticStatus.ERROR and "out of tether reach" in bad.message
    finally:
        executor.shutdown()
        for node in (planner, tester):
            if node is not None:
                node.destroy_node()
        rclpy.try_shutdown(context=ctx)
