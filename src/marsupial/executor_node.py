"""The mission executor node: drives a mission file's plan over the topics.

It plays the role a team's own planner and controllers would; the timeline itself is the pure
:class:`marsupial.mission_executor.MissionExecutor` (route follower, rate-limited UAV targets,
reel policy, planned-goal bookkeeping), and this node only turns messages into its ``on_*()``
calls and its :class:`~marsupial.mission_executor.ExecutorOutput` into messages. It runs on sim
time and exits with 0 once the mission's duration has passed (the launcher takes that as success).

Subscribes: ``/ugv/odom`` (nav_msgs/Odometry), ``/ugv/reel_mount`` (PoseStamped, latched: the
carrier's mount replaces the mission file's), ``/uav/pose`` (PoseWithCovarianceStamped, closed
loop only: the tether attachment point), ``/diagnostics`` (the planner's status ``planner``).
Publishes: ``/ugv/cmd_vel`` (Twist: the UGV route), ``/uav/cmd`` (PoseStamped in ``odom``: the
open-loop set point), ``/navigation/hold`` (PoseStamped in ``odom``: the closed-loop target for the
navigation node, whose ``/uav/goal`` input is remapped there), ``/uav/goal`` (PoseStamped, ``map``
or ``odom``: each planned goal, once per attempt), ``/tether/length_cmd`` / ``/tether/tension_cmd``
(Float64 [m] / [N]), ``/diagnostics`` (status ``mission_executor: mission``; ERROR with the
reason when planning failed, and exit code 3).

Parameters: ``mission`` (built-in name or path; required), ``rate`` [Hz] (20, in 0.1..1000),
``team`` ("": the team of a ``teams`` mission file to execute; required for such a file),
``frame_prefix`` ("": prefixes the ``odom`` frame of its set points and goals; ``map`` is shared),
``use_sim_time``; all read-only, with descriptors. Topic names are relative (a namespace moves
them; ``/diagnostics`` is global, and the planner status it follows is the one of its own
namespace: ``planner``, or ``team1/planner`` in ``/team1``).
"""

from __future__ import annotations

import sys

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
from nav_msgs.msg import Odometry
from rclpy.node import Node
from std_msgs.msg import Float64

from marsupial_core import frames
from marsupial_core.world import load_world
from marsupial_ros import diagnostics
from marsupial_ros import params as rp
from marsupial_ros.health import OutputHealth
from marsupial_ros.qos import LATCHED, RELIABLE, SENSOR_SUB
from marsupial_ros.messages import pose_stamped, xyz_of, xyzw_of
from marsupial_ros.node_main import run_node

from marsupial.mission import load_mission
from marsupial.mission_executor import HOLD_TOPIC, MissionExecutor

#: the node's parameters (read-only)
PARAMS: tuple[rp.Spec, ...] = (
    rp.Spec("mission", "", "mission file: built-in name or path (required)"),
    rp.Spec("rate", 20.0, "command rate [Hz]", low=0.1, high=1000.0),
    rp.Spec("team", "", "the team of a several-team mission file to execute (\"\" = the single team)"),
    rp.FRAME_PREFIX,
)
#: diagnostic status name of the executor (in the root namespace)
STATUS_NAME = "mission_executor: mission"


class MissionExecutorNode(Node):
    """ROS adapter of :class:`MissionExecutor` (see the module docstring)."""

    #: exit code when rclpy shuts down before the mission is done
    stopped_code = 1

    def __init__(self, **kwargs) -> None:
        super().__init__("mission_executor", **kwargs)
        p = rp.declare(self, PARAMS)
        name = p["mission"]
        if not name:
            raise ValueError("parameter 'mission' is required")
        self.prefix = frames.normalize_prefix(p["frame_prefix"])
        self.odom_frame = frames.prefixed(frames.ODOM, self.prefix)
        self.status_name = diagnostics.qualified(STATUS_NAME, self.get_namespace())
        self.planner_status = diagnostics.qualified("planner", self.get_namespace())
        mission = load_mission(name)
        if mission.teams or p["team"]:
            mission = mission.team_view(p["team"])   # MissionError (a ValueError) naming the teams
        rate = p["rate"]
        self.core = MissionExecutor(mission, load_world(mission.world))
        self.health = OutputHealth("commands", start=self.now())
        self.create_subscription(Odometry, "ugv/odom", self.on_odom, SENSOR_SUB)
        self.create_subscription(PoseStamped, "ugv/reel_mount", self.on_reel_mount, LATCHED)
        if mission.uses_navigation:
            self.create_subscription(PoseWithCovarianceStamped, "uav/pose", self.on_pose, SENSOR_SUB)
        self.pub_cmd_vel = self.create_publisher(Twist, "ugv/cmd_vel", RELIABLE)
        self.pub_uav = self.create_publisher(PoseStamped, "uav/cmd", RELIABLE)
        self.pub_hold = self.create_publisher(PoseStamped, HOLD_TOPIC.lstrip("/"), RELIABLE)
        self.pub_goal = self.create_publisher(PoseStamped, "uav/goal", RELIABLE)
        self.pub_len = self.create_publisher(Float64, "tether/length_cmd", RELIABLE)
        self.pub_ten = self.create_publisher(Float64, "tether/tension_cmd", RELIABLE)
        self.create_timer(1.0 / rate, self.tick)
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", RELIABLE)
        self.create_subscription(DiagnosticArray, "/diagnostics", self.on_diagnostics, 50)
        self.create_timer(1.0, self.publish_diagnostics)
        self.get_logger().info(f"mission {mission.name}: {len(self.core.route_odom)} waypoints, "
                               f"{len(mission.targets)} UAV targets, {len(mission.goals)} planned "
                               f"goals, {mission.duration} s"
                               + (", closed loop on /uav/pose" if mission.uses_navigation else ""))

    # the pure executor's state, for callers that read it off the node
    @property
    def mission(self):
        return self.core.mission

    @property
    def done(self) -> bool:
        return self.core.done

    @property
    def failure(self) -> str | None:
        return self.core.failure

    def exit_code(self) -> int | None:
        """0 when done, 3 when planning failed, None while running (for :func:`run_node`)."""
        return self.core.exit_code()

    def now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    # ------------------------------------------------------------------ inputs
    def on_odom(self, msg) -> None:
        self.core.on_odom(xyz_of(msg.pose.pose.position), xyzw_of(msg.pose.pose.orientation))

    def on_reel_mount(self, msg) -> None:
        self.core.on_reel_mount(xyz_of(msg.pose.position), xyzw_of(msg.pose.orientation))

    def on_pose(self, msg) -> None:
        self.core.on_uav_pose(xyz_of(msg.pose.pose.position), list(msg.pose.covariance))

    def on_diagnostics(self, msg) -> None:
        for st in msg.status:
            if st.name == self.planner_status:
                ok = diagnostics.level_of(st) == diagnostics.OK
                line = self.core.on_planner_status(self.now(), ok, st.message)
                # one call site per severity: rclpy refuses a call site that changes severity
                if line is not None and ok:
                    self.get_logger().info(line)
                elif line is not None:
                    self.get_logger().warning(line)

    # ------------------------------------------------------------------ outputs
    def tick(self) -> None:
        out = self.core.step(self.now())
        stamp = self.get_clock().now().to_msg()
        for line in out.info:
            self.get_logger().info(line)
        if out.cmd_vel is not None:
            tw = Twist()
            tw.linear.x, tw.angular.z = out.cmd_vel
            self.pub_cmd_vel.publish(tw)
        if out.tension_cmd is not None:
            self.pub_ten.publish(Float64(data=out.tension_cmd))
        if out.hold is not None:
            self.pub_hold.publish(pose_stamped(out.hold, self.odom_frame, stamp))
        if out.goal is not None:
            self.pub_goal.publish(pose_stamped(out.goal[0], frames.prefixed(out.goal[1], self.prefix), stamp))
        if out.uav_cmd is not None:
            self.pub_uav.publish(pose_stamped(out.uav_cmd, self.odom_frame, stamp))
        if out.length_cmd is not None:
            self.pub_len.publish(Float64(data=out.length_cmd))
        if any(v is not None for v in (out.cmd_vel, out.hold, out.uav_cmd, out.length_cmd, out.tension_cmd)):
            self.health.published(self.now())
        if out.failed:
            self.get_logger().error(f"mission failed: {self.core.failure}")
            self.publish_diagnostics()

    def publish_diagnostics(self) -> None:
        now = self.now()
        level, message, values = self.core.status(now)
        # reported, not judged: during a planned goal the executor rightly sends nothing for a while
        _, _, h_values = self.health.evaluate(now, expected=False)
        values = {**values, **{f"output.{k}": v for k, v in h_values.items()}}
        st = diagnostics.status(self.status_name, level, message, values, hardware_id="mission")
        self.pub_diag.publish(diagnostics.diagnostic_array(self.get_clock().now().to_msg(), st))

    def close(self) -> None:
        if self.core.failure is not None:
            sys.stderr.write(f"mission_executor: {self.core.failure}\n")


def main(args: list[str] | None = None) -> int:
    """Entry point (``python -m marsupial.executor_node --ros-args -p mission:=FILE``)."""
    return run_node(MissionExecutorNode, args, prog="mission_executor", interrupted_code=130)


if __name__ == "__main__":
    sys.exit(main())
