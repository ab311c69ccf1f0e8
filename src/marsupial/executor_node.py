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

Parameters: ``mission`` (built-in name or path; required), ``rate`` [Hz] (20), ``use_sim_time``.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import numpy as np

from marsupial import frames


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
    err = math.atan2(math.sin(math.atan2(dy, dx) - yaw), math.cos(math.atan2(dy, dx) - yaw))
    w = max(-max_turn, min(max_turn, gains.k_w * err))
    v = 0.0 if abs(err) > gains.turn_in_place else min(max_speed, gains.k_v * dist) * math.cos(err)
    return v, w, False


def main(args: list[str] | None = None) -> int:
    """Entry point (``python -m marsupial.executor_node --ros-args -p mission:=FILE``)."""
    import rclpy
    from geometry_msgs.msg import PoseStamped, Twist
    from nav_msgs.msg import Odometry
    from rclpy.executors import ExternalShutdownException
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
    from std_msgs.msg import Float64

    from marsupial.mission import load_mission
    from marsupial_sim.world_file import load_world

    reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)

    class Executor(Node):
        def __init__(self) -> None:
            super().__init__("mission_executor")
            name = self.declare_parameter("mission", "").value
            if not name:
                raise ValueError("parameter 'mission' is required")
            self.mission = load_mission(name)
            rate = float(self.declare_parameter("rate", 20.0).value)
            w = load_world(self.mission.world)
            s = w.ugv_start
            self.odom_in_map = (np.array([s.x, s.y, 0.0]), frames.quat_from_rpy(0.0, 0.0, s.yaw))
            m = self.mission.reel_mount
            self.mount = (np.array(m.xyz, dtype=float), frames.quat_from_rpy(*m.rpy))
            from marsupial_sim.config import UavConfig
            self.attach = np.asarray(UavConfig().tether_attach_body_m, dtype=float)  # level UAV
            self.route_odom = []
            map_to_odom = frames.invert(*self.odom_in_map)
            for x, y in self.mission.ugv.route:
                p = frames.transform_point(*map_to_odom, [x, y, 0.0])
                self.route_odom.append((float(p[0]), float(p[1])))
            self.next_wp = 0
            self.odom = None
            self.started = False
            self.done = False
            self.create_subscription(Odometry, "/ugv/odom", self.on_odom, qos_profile_sensor_data)
            self.pub_cmd_vel = self.create_publisher(Twist, "/ugv/cmd_vel", reliable)
            self.pub_uav = self.create_publisher(PoseStamped, "/uav/cmd", reliable)
            self.pub_len = self.create_publisher(Float64, "/tether/length_cmd", reliable)
            self.pub_ten = self.create_publisher(Float64, "/tether/tension_cmd", reliable)
            self.create_timer(1.0 / rate, self.tick)
            from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
            self._diag_types = (DiagnosticArray, DiagnosticStatus, KeyValue)
            self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
            self.create_timer(1.0, self.publish_diagnostics)
            self.get_logger().info(f"mission {self.mission.name}: {len(self.route_odom)} waypoints, "
                                   f"{len(self.mission.targets)} UAV targets, {self.mission.duration} s")

        def on_odom(self, msg) -> None:
            p, q = msg.pose.pose.position, msg.pose.pose.orientation
            self.odom = (np.array([p.x, p.y, p.z]), np.array([q.x, q.y, q.z, q.w]))

        def carrier_pose(self):
            """base_link in odom: odometry, or the start (identity) before the first message."""
            return self.odom if self.odom is not None else (np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))

        def tick(self) -> None:
            t = self.get_clock().now().nanoseconds * 1e-9
            if t <= 0.0:
                return  # no /clock yet (the sim is paused or not up)
            self.started = True
            if t >= self.mission.duration:
                self.stop_base()
                if not self.done:
                    self.get_logger().info(f"mission complete at t = {t:.2f} s")
                self.done = True
                return
            base = self.carrier_pose()
            # UGV route
            v = w = 0.0
            if self.next_wp < len(self.route_odom):
                yaw = frames.yaw_of(base[1])
                v, w, reached = follow_waypoint(base[0][0], base[0][1], yaw, self.route_odom[self.next_wp],
                                                self.mission.ugv.max_speed, self.mission.ugv.max_turn_rate)
                if reached:
                    self.get_logger().info(f"waypoint {self.next_wp} reached at t = {t:.2f} s")
                    self.next_wp += 1
            tw = Twist()
            tw.linear.x, tw.angular.z = float(v), float(w)
            self.pub_cmd_vel.publish(tw)
            # UAV target and reel
            target = self.mission.target_at(t)
            reel_in_odom = frames.compose(*base, *self.mount)
            if target.frame == "reel":
                p_odom = frames.transform_point(*reel_in_odom, target.position)
                frame, p_out = "odom", p_odom
            elif target.frame == "odom":
                p_odom = np.asarray(target.position, dtype=float)
                frame, p_out = "odom", p_odom
            else:
                p_odom = frames.transform_point(*frames.invert(*self.odom_in_map), target.position)
                frame, p_out = "map", np.asarray(target.position, dtype=float)
            cmd = PoseStamped()
            cmd.header.stamp = self.get_clock().now().to_msg()
            cmd.header.frame_id = frame
            cmd.pose.position.x, cmd.pose.position.y, cmd.pose.position.z = (float(c) for c in p_out)
            cmd.pose.orientation.w = 1.0
            self.pub_uav.publish(cmd)
            tether = self.mission.tether
            if tether.mode == "length":
                # the tether ends at the UAV's attachment point, not at its centre (the set point)
                p_reel = frames.transform_point(*frames.invert(*reel_in_odom), p_odom) + self.attach
                length = float(np.linalg.norm(p_reel)) * (1.0 + tether.slack) + tether.extra
                self.pub_len.publish(Float64(data=length))
            else:
                self.pub_ten.publish(Float64(data=float(tether.tension)))

        def publish_diagnostics(self) -> None:
            DiagnosticArray, DiagnosticStatus, KeyValue = self._diag_types
            t = self.get_clock().now().nanoseconds * 1e-9
            level = DiagnosticStatus.OK if self.odom is not None else DiagnosticStatus.WARN
            st = DiagnosticStatus(level=level, name="mission_executor: mission", hardware_id="mission",
                                  message="done" if self.done else
                                  ("running" if self.odom is not None else "no /ugv/odom yet"))
            st.values = [KeyValue(key=k, value=str(v)) for k, v in {
                "mission": self.mission.name, "sim_time": f"{t:.2f}", "duration": self.mission.duration,
                "waypoint": f"{min(self.next_wp, len(self.route_odom))}/{len(self.route_odom)}",
                "uav_target": self.mission.targets.index(self.mission.target_at(t))}.items()]
            arr = DiagnosticArray(status=[st])
            arr.header.stamp = self.get_clock().now().to_msg()
            self.pub_diag.publish(arr)

        def stop_base(self) -> None:
            self.pub_cmd_vel.publish(Twist())

    rclpy.init(args=args)
    node = None
    try:
        node = Executor()
        while rclpy.ok() and not node.done:
            rclpy.spin_once(node, timeout_sec=0.1)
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
