"""The mission executor: a simple node that drives a mission file's plan over the topics.

It plays the role a team's own planner and controllers would: it follows the UGV route on
``/ugv/cmd_vel`` (a turn-then-drive waypoint follower on ``/ugv/odom``), sends the active UAV
target on ``/uav/cmd`` (PoseStamped in ``odom`` or ``map``) and commands the reel on
``/tether/length_cmd`` or ``/tether/tension_cmd``. It runs on sim time and exits with 0 once the
mission's duration has passed (the launcher takes that as success).

Route waypoints are in ``map``; the executor converts them into ``odom`` with the world's nominal
UGV start pose (where odometry starts), so odometry drift shows up as route error, as on a robot.
Reel-frame UAV targets move with the carrier: they are converted with the latest odometry and the
reel mount.

Set points never jump: a new target is approached at the mission's ``uav.max_speed`` [m/s]
(the rate limiter of :class:`marsupial.navigation.position_mode.SetpointCorrector`), and in
``length`` mode the reel command follows the moving set point, so the tether is not yanked.

Closed loop (``uav.closed_loop`` or planned ``uav.goals``): the executor does not command the UAV
itself. The navigation node owns ``/uav/cmd`` (closed on ``/uav/pose``) and, in ``length`` mode,
``/tether/length_cmd``; the executor sends it the active target on ``/navigation/hold``
(PoseStamped, ``odom``; the navigation node's ``/uav/goal`` input remapped there), moving at
``uav.max_speed`` from where the UAV is (``/uav/pose``) after a planned goal (a route then waits,
at most 30 s, until the UAV is back within 0.3 m of its target), and each planned
goal, once, on ``/uav/goal`` (for the planner node). It watches the planner's ``/diagnostics``
(status ``planner``): an ERROR is re-planned up to ``planner.retries`` times, then -- or when no
answer came within ``planner.answer_timeout`` -- the mission fails: an ERROR diagnostic
``mission_executor: mission`` with the reason, and exit code 3.

Parameters: ``mission`` (built-in name or path; required), ``rate`` [Hz] (20), ``use_sim_time``.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import numpy as np

from marsupial_core import frames
from marsupial_core import transforms as tf
from marsupial_core.transforms import wrap_angle
from marsupial.navigation.position_mode import SetpointCorrector, SetpointCorrectorParams

#: exit code of a mission whose planning failed
EXIT_PLAN_FAILED = 3
#: topic the navigation node's direct-goal input is remapped to in closed-loop missions
HOLD_TOPIC = "/navigation/hold"


def setpoint_rate_limiter(max_speed: float) -> SetpointCorrector:
    """A pure rate limiter [m/s] on set points: navigation's corrector with no correction gains."""
    return SetpointCorrector(SetpointCorrectorParams(kp=0.0, ki=0.0, max_rate=max_speed))


class GoalTracker:
    """Bookkeeping of one planned goal: attempts, the planner's answer, failure (pure, no ROS).

    Args:
        retries: re-plans allowed after a failed attempt.
        answer_timeout: [s] without an answer after sending = failure.
        retry_delay: [s] between a failed attempt and the next one.
    """

    def __init__(self, retries: int, answer_timeout: float, retry_delay: float = 1.0) -> None:
        self.retries, self.answer_timeout, self.retry_delay = retries, answer_timeout, retry_delay
        self.attempts = 0
        self.sent_at: float | None = None
        self.state = "pending"      # pending | waiting | planned | failed
        self.reason = ""
        self.last_error = ""
        self._retry_at: float | None = None

    def due(self, t: float) -> bool:
        """True when the goal must be (re)sent at time ``t`` [s]."""
        if self.state == "pending":
            return self._retry_at is None or t >= self._retry_at
        return False

    def sent(self, t: float) -> None:
        """The goal went out at ``t`` [s]."""
        self.attempts += 1
        self.sent_at = t
        self.state = "waiting"

    def answer(self, t: float, ok: bool, message: str) -> None:
        """The planner answered at ``t`` [s]: OK or ERROR with ``message``."""
        if self.state != "waiting":
            return
        if ok:
            self.state, self.reason = "planned", message
            return
        self.last_error = message
        if self.attempts > self.retries:
            self.state = "failed"
            self.reason = f"planner failed {self.attempts} time(s): {message}"
        else:
            self.state, self._retry_at = "pending", t + self.retry_delay

    def check_timeout(self, t: float) -> None:
        """Fail when the planner has not answered within ``answer_timeout``."""
        if self.state == "waiting" and self.sent_at is not None and t - self.sent_at > self.answer_timeout:
            self.state = "failed"
            self.reason = f"no answer from the planner within {self.answer_timeout:g} s" + (
                f" (last error: {self.last_error})" if self.last_error else "")


@dataclass(frozen=True)
class FollowerGains:
    """Waypoint follower: ``k_v`` [1/s], ``k_w`` [1/s], ``reach`` [m], ``turn_in_place`` [rad]."""

    k_v: float = 1.0
    k_w: float = 2.0
    reach: float = 0.05
    turn_in_place: float = 0.5


def follow_waypoint(x: float, y: float, yaw: float, goal: tuple[float, float], max_speed: float,
                    max_turn: float, gains: FollowerGains = FollowerGains()) -> tuple[float, float, bool]:
    """Command toward ``goal`` from pose (``x``, ``y`` [m], ``yaw`` [rad]).

    Returns:
        ``(v [m/s], w [rad/s], reached)``.
    """
    dx, dy = goal[0] - x, goal[1] - y
    dist = math.hypot(dx, dy)
    if dist < gains.reach:
        return 0.0, 0.0, True
    err = wrap_angle(math.atan2(dy, dx) - yaw)
    w = max(-max_turn, min(max_turn, gains.k_w * err))
    v = 0.0 if abs(err) > gains.turn_in_place else min(max_speed, gains.k_v * dist) * math.cos(err)
    return v, w, False


def main(args: list[str] | None = None) -> int:
    """Entry point (``python -m marsupial.executor_node --ros-args -p mission:=FILE``)."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from geometry_msgs.msg import PoseStamped, Twist
    from nav_msgs.msg import Odometry
    from rclpy.executors import ExternalShutdownException
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
    from std_msgs.msg import Float64

    from marsupial.mission import load_mission
    from marsupial_core.world import load_world

    reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)

    class Executor(Node):
        def __init__(self) -> None:
            super().__init__("mission_executor")
            name = self.declare_parameter("mission", "").value
            if not name:
                raise ValueError("parameter 'mission' is required")
            self.mission = load_mission(name)
            rate = float(self.declare_parameter("rate", 20.0).value)
            self.odom_in_map = frames.odom_in_map(load_world(self.mission.world).ugv_start)
            m = self.mission.reel_mount
            self.mount = frames.reel_mount(m.xyz, m.rpy)
            self.route_odom = []
            map_to_odom = tf.invert(*self.odom_in_map)
            for x, y in self.mission.ugv.route:
                p = tf.transform_point(*map_to_odom, [x, y, 0.0])
                self.route_odom.append((float(p[0]), float(p[1])))
            self.next_wp = 0
            self.odom = None
            self.started = False
            self.done = False
            self.failure: str | None = None
            self.limiter = setpoint_rate_limiter(self.mission.uav_max_speed)
            self.schedule = self.mission.schedule()
            pl = self.mission.planner
            self.goal_trackers = [GoalTracker(pl.retries, pl.answer_timeout) for _ in self.mission.goals]
            self.active_goal: int | None = None
            self.create_subscription(Odometry, "/ugv/odom", self.on_odom, qos_profile_sensor_data)
            self.estimate = None   # /uav/pose + attachment offset: the UAV centre in odom [m]
            self.hold_from_estimate = False
            # after a planned goal the UGV waits (at most 30 s) until the UAV is back on its target
            self.wait_for_uav = False
            self.wait_until = 0.0
            if self.mission.uses_navigation:
                from geometry_msgs.msg import PoseWithCovarianceStamped
                self.create_subscription(PoseWithCovarianceStamped, "/uav/pose", self.on_pose, qos_profile_sensor_data)
            self.pub_cmd_vel = self.create_publisher(Twist, "/ugv/cmd_vel", reliable)
            self.pub_uav = self.create_publisher(PoseStamped, "/uav/cmd", reliable)
            self.pub_hold = self.create_publisher(PoseStamped, HOLD_TOPIC, reliable)
            self.pub_goal = self.create_publisher(PoseStamped, "/uav/goal", reliable)
            self.pub_len = self.create_publisher(Float64, "/tether/length_cmd", reliable)
            self.pub_ten = self.create_publisher(Float64, "/tether/tension_cmd", reliable)
            self.create_timer(1.0 / rate, self.tick)
            self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
            self.create_subscription(DiagnosticArray, "/diagnostics", self.on_diagnostics, 50)
            self.create_timer(1.0, self.publish_diagnostics)
            self.get_logger().info(f"mission {self.mission.name}: {len(self.route_odom)} waypoints, "
                                   f"{len(self.mission.targets)} UAV targets, {len(self.mission.goals)} planned "
                                   f"goals, {self.mission.duration} s"
                                   + (", closed loop on /uav/pose" if self.mission.uses_navigation else ""))

        def now(self) -> float:
            return self.get_clock().now().nanoseconds * 1e-9

        def on_odom(self, msg) -> None:
            p, q = msg.pose.pose.position, msg.pose.pose.orientation
            self.odom = (np.array([p.x, p.y, p.z]), np.array([q.x, q.y, q.z, q.w]))

        def on_pose(self, msg) -> None:
            p = msg.pose.pose.position
            self.estimate = frames.centre_from_attachment([p.x, p.y, p.z])

        def on_diagnostics(self, msg) -> None:
            if self.active_goal is None:
                return
            for st in msg.status:
                if st.name == "planner":
                    level = st.level[0] if isinstance(st.level, (bytes, bytearray)) else int(st.level)
                    tracker = self.goal_trackers[self.active_goal]
                    tracker.answer(self.now(), level == 0, st.message)
                    if level == 0:
                        self.get_logger().info(f"goal {self.active_goal} planned: {st.message}")
                    else:
                        self.get_logger().warning(f"goal {self.active_goal}: planner: {st.message}")

        def carrier_pose(self):
            """base_link in odom: odometry, or the start (identity) before the first message."""
            return self.odom if self.odom is not None else (np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))

        def active_item(self, t: float) -> tuple[str, int]:
            kind, idx = "target", 0
            for t0, k, i in self.schedule:
                if t0 <= t:
                    kind, idx = k, i
            return kind, idx

        def to_odom(self, position, frame: str, reel_in_odom) -> np.ndarray:
            if frame == "reel":
                return tf.transform_point(*reel_in_odom, position)
            if frame == "odom":
                return np.asarray(position, dtype=float)
            return tf.transform_point(*tf.invert(*self.odom_in_map), position)

        def pose_msg(self, p, frame: str = "odom"):
            cmd = PoseStamped()
            cmd.header.stamp = self.get_clock().now().to_msg()
            cmd.header.frame_id = frame
            cmd.pose.position.x, cmd.pose.position.y, cmd.pose.position.z = (float(c) for c in p)
            cmd.pose.orientation.w = 1.0
            return cmd

        def fail(self, reason: str) -> None:
            self.failure = reason
            self.get_logger().error(f"mission failed: {reason}")
            self.publish_diagnostics()
            self.stop_base()

        def tick(self) -> None:
            t = self.now()
            if t <= 0.0:
                return  # no /clock yet (the sim is paused or not up)
            self.started = True
            if self.failure is not None:
                return
            if t >= self.mission.duration:
                self.stop_base()
                if not self.done:
                    self.get_logger().info(f"mission complete at t = {t:.2f} s")
                self.done = True
                return
            base = self.carrier_pose()
            kind, idx = self.active_item(t)
            # UGV route (parked while a planned goal is active: the plan assumed it parked)
            if self.route_odom or not self.mission.planned:
                v = w = 0.0
                waiting = kind == "goal" or (self.wait_for_uav and t < self.wait_until)
                if self.next_wp < len(self.route_odom) and not waiting:
                    yaw = tf.yaw_of(base[1])
                    v, w, reached = follow_waypoint(base[0][0], base[0][1], yaw, self.route_odom[self.next_wp],
                                                    self.mission.ugv.max_speed, self.mission.ugv.max_turn_rate)
                    if reached:
                        self.get_logger().info(f"waypoint {self.next_wp} reached at t = {t:.2f} s")
                        self.next_wp += 1
                tw = Twist()
                tw.linear.x, tw.angular.z = float(v), float(w)
                self.pub_cmd_vel.publish(tw)
            reel_in_odom = frames.reel_in_odom(base, self.mount)
            tether = self.mission.tether
            if tether.mode == "tension":
                self.pub_ten.publish(Float64(data=float(tether.tension)))
            if self.mission.uses_navigation:
                self.active_goal = idx if kind == "goal" else None
                if kind == "target":
                    target = self.mission.targets[idx]
                    p_odom = self.to_odom(target.position, target.frame, reel_in_odom)
                    if self.hold_from_estimate and self.estimate is not None:
                        # back from a planned goal: move off from where the UAV is, not from the old target
                        self.limiter.reset(keep_setpoint=False)
                        self.limiter.start_from(self.estimate)
                        self.hold_from_estimate = False
                        self.wait_for_uav, self.wait_until = True, t + 30.0
                    cmd = self.limiter.update(t, p_odom, p_odom)
                    if self.wait_for_uav and not cmd.moving and (
                            self.estimate is None or float(np.linalg.norm(self.estimate - p_odom)) < 0.3):
                        self.wait_for_uav = False
                    self.pub_hold.publish(self.pose_msg(cmd.setpoint))
                else:
                    self.hold_from_estimate = True
                    self.drive_goal(t, idx, reel_in_odom)
                return
            # open loop: the sim's controller flies the (rate-limited) set point
            target = self.mission.targets[idx]
            p_odom = self.to_odom(target.position, target.frame, reel_in_odom)
            sp = self.limiter.update(t, p_odom, p_odom).setpoint
            self.pub_uav.publish(self.pose_msg(sp, "odom"))
            if tether.mode == "length":
                # the tether ends at the UAV's attachment point, not at its centre (the set point)
                p_reel = frames.attachment_from_centre(tf.transform_point(*tf.invert(*reel_in_odom), sp))
                length = float(np.linalg.norm(p_reel)) * (1.0 + tether.slack) + tether.extra
                self.pub_len.publish(Float64(data=length))

        def drive_goal(self, t: float, idx: int, reel_in_odom) -> None:
            tracker = self.goal_trackers[idx]
            goal = self.mission.goals[idx]
            if tracker.due(t):
                if goal.frame == "map":
                    msg = self.pose_msg(goal.position, "map")
                else:
                    msg = self.pose_msg(self.to_odom(goal.position, goal.frame, reel_in_odom), "odom")
                self.pub_goal.publish(msg)
                tracker.sent(t)
                self.get_logger().info(f"goal {idx} sent to the planner (attempt {tracker.attempts}) at t = {t:.2f} s")
            tracker.check_timeout(t)
            if tracker.state == "failed":
                self.fail(f"goal {idx} {list(goal.position)} ({goal.frame}): {tracker.reason}")

        def publish_diagnostics(self) -> None:
            t = self.now()
            if self.failure is not None:
                level, message = DiagnosticStatus.ERROR, f"failed: {self.failure}"
            elif self.done:
                level, message = DiagnosticStatus.OK, "done"
            elif self.odom is None:
                level, message = DiagnosticStatus.WARN, "no /ugv/odom yet"
            else:
                level, message = DiagnosticStatus.OK, "running"
            st = DiagnosticStatus(level=level, name="mission_executor: mission", hardware_id="mission",
                                  message=message)
            kind, idx = self.active_item(t)
            values = {"mission": self.mission.name, "sim_time": f"{t:.2f}", "duration": self.mission.duration,
                      "waypoint": f"{min(self.next_wp, len(self.route_odom))}/{len(self.route_odom)}",
                      "uav_target" if kind == "target" else "uav_goal": idx}
            for i, tr in enumerate(self.goal_trackers):
                values[f"goal.{i}"] = f"{tr.state} after {tr.attempts} attempt(s)" + (
                    f": {tr.reason}" if tr.reason else "")
            st.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
            arr = DiagnosticArray(status=[st])
            arr.header.stamp = self.get_clock().now().to_msg()
            self.pub_diag.publish(arr)

        def stop_base(self) -> None:
            self.pub_cmd_vel.publish(Twist())

    rclpy.init(args=args)
    node = None
    try:
        node = Executor()
        while rclpy.ok() and not node.done and node.failure is None:
            rclpy.spin_once(node, timeout_sec=0.1)
        if node.failure is not None:
            sys.stderr.write(f"mission_executor: {node.failure}\n")
            return EXIT_PLAN_FAILED
        return 0 if node.done else 1
    except (KeyboardInterrupt, ExternalShutdownException):
        return 130
    except ValueError as exc:
        sys.stderr.write(f"mission_executor: {exc}\n")
        return 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
