"""``planner`` ROS 2 node: a thin adapter from topics and parameters to :func:`tether_planner.planning.plan`.

Subscribes
    ``/uav/goal`` (geometry_msgs/PoseStamped, reliable) — a new goal triggers planning;
    ``/uav/pose`` (geometry_msgs/PoseWithCovarianceStamped, frame ``odom``) — UAV start;
    ``/ugv/odom`` (nav_msgs/Odometry, ``odom`` -> ``base_link``) — UGV start.
Publishes (reliable, transient local so late joiners get the last plan)
    ``/uav/path`` (nav_msgs/Path) — UAV positions;
    ``/ugv/path`` (nav_msgs/Path) — UGV poses, one per UAV pose (same index, same stamp);
    ``/tether/length_schedule`` (std_msgs/Float64MultiArray) — planned paid-out tether length [m]
    for each pose of ``/uav/path`` (``layout.dim[0].label = "tether_length"``, size = number of poses);
    ``/diagnostics`` (diagnostic_msgs/DiagnosticArray) — one status named ``planner`` per goal: OK
    with the planner and time, or ERROR with the reason (no pose yet, start in collision, goal out
    of tether reach, goal invalid, no solution within the budget). Never silence.
Parameters
    ``world`` (str, ``cluttered``): world name or YAML path (map frame);
    ``planner`` (str, ``RRTConnect``); ``time_budget`` (float s, 1.0); ``mode`` (``tether-aware`` |
    ``baseline``); ``kind`` (``marsupial`` | ``uav``); ``clearance`` (float m, 0.05);
    ``max_tether_length`` (float m, 10.0); ``slack`` (0.05); ``tether_model`` (``catenary`` |
    ``straight``); ``reel_offset`` (float[3] m, [0, 0, 0.45]); ``path_step`` (float m, 0.25: spacing
    of published poses, 0 = vertices only); ``map_to_odom`` (float[3] ``x, y, yaw``, [0, 0, 0]: pose of
    ``odom`` in the world file's ``map`` frame); ``frame_id`` (str, ``odom``: frame of published paths).
``frame_prefix`` (str, ""): prefixes ``frame_id`` (``team1/odom``); ``map`` stays shared.
Every parameter has a descriptor (units, range or choices, read-only); ``planner``, ``time_budget``,
``mode``, ``path_step`` can change at run time (checked; refused with the reason otherwise), the
rest are read-only. Topic names are relative (``uav/goal``): a namespace moves all of them;
``/diagnostics`` is global. Estimates are subscribed with the sensor-data profile.
Goals in frame ``map`` are used as they are; ``odom`` (with or without this node's prefix) is taken
as ``odom``; a goal in another team's frame (``team2/odom``) is refused with a diagnostic.
"""

from __future__ import annotations

import math
import sys

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from marsupial_core import frames
from marsupial_core import transforms as tf
from marsupial_ros import params as rp
from marsupial_ros.diagnostics import qualified
from marsupial_ros.health import OutputHealth
from marsupial_ros.node_main import run_node
from marsupial_ros.qos import PLANS, RELIABLE, SENSOR_SUB
from nav_msgs.msg import Odometry, Path
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from tether_planner.world import WorldFileError, load_world
from tether_planner.checker import TeamChecker, TeamModel, TetherOptions, UavModel, UgvModel
from tether_planner.ompl_setup import PLANNER_NAMES, PROBLEM_KINDS
from tether_planner.planning import MODES, PlanRequest, densify, plan

#: the node's parameters (units in the descriptions); ``dynamic`` ones can change at run time
PARAMS: tuple[rp.Spec, ...] = (
    rp.Spec("world", "cluttered", "world name or YAML path (frame map)"),
    rp.Spec("planner", "RRTConnect", "OMPL planner", choices=tuple(PLANNER_NAMES), dynamic=True),
    rp.Spec("time_budget", 1.0, "planning time per goal [s]", low=0.0, high=3600.0, low_open=True, dynamic=True),
    rp.Spec("mode", "tether-aware", "tether-aware, or baseline (tether checked after planning)",
            choices=tuple(MODES), dynamic=True),
    rp.Spec("kind", "marsupial", "what is planned: marsupial (UGV + UAV) or uav (UAV only)",
            choices=tuple(PROBLEM_KINDS)),
    rp.Spec("clearance", 0.05, "clearance to obstacles of the robots and the tether [m]", low=0.0, high=10.0),
    rp.Spec("max_tether_length", 10.0, "longest tether the reel pays out [m]", low=0.0, high=1000.0,
            low_open=True),
    rp.Spec("slack", 0.05, "tether length above the straight chord [-]", low=0.0, high=10.0),
    rp.Spec("tether_model", "catenary", "tether shape checked: catenary or straight",
            choices=("catenary", "straight")),
    rp.Spec("reel_offset", [0.0, 0.0, 0.45], "reel exit in base_link, xyz [m]", low=-100.0, high=100.0,
            lengths=(3,)),
    rp.Spec("path_step", 0.25, "spacing of the published poses [m]; 0 = vertices only", low=0.0, high=100.0,
            dynamic=True),
    rp.Spec("map_to_odom", [0.0, 0.0, 0.0], "pose of odom in the world's map: x [m], y [m], yaw [rad]",
            low=-1e6, high=1e6, lengths=(3,)),
    rp.Spec("frame_id", frames.ODOM, "frame of the published paths: odom or map (frame_prefix is added to odom)",
            choices=(frames.ODOM, frames.MAP)),
    rp.FRAME_PREFIX,
)


def _yaw_of(q) -> float:
    return float(tf.yaw_of((q.x, q.y, q.z, q.w)))


def _compose(base: np.ndarray, x: float, y: float, yaw: float) -> tuple[float, float, float]:
    return tf.se2_compose(base, (x, y, yaw))


class PlannerNode(Node):
    """See the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__("planner", **kwargs)
        self.p = p = rp.declare(self, PARAMS, apply=self._apply)
        self.prefix = frames.normalize_prefix(p["frame_prefix"])
        self.world_name = p["world"]
        self.planner_name = p["planner"]
        self.time_budget = p["time_budget"]
        self.mode = p["mode"]
        self.kind = p["kind"]
        clearance, max_len, slack, tmodel = p["clearance"], p["max_tether_length"], p["slack"], p["tether_model"]
        reel = list(p["reel_offset"])
        self.path_step = p["path_step"]
        self.map_to_odom = np.array(p["map_to_odom"], dtype=float)
        self.frame_id = frames.prefixed(p["frame_id"], self.prefix)
        # event-driven outputs: counted and aged, never judged by a rate
        self.health = OutputHealth("uav/path", start=self.get_clock().now().nanoseconds * 1e-9)
        self.uav_path_pub = self.create_publisher(Path, "uav/path", PLANS)
        self.ugv_path_pub = self.create_publisher(Path, "ugv/path", PLANS)
        self.schedule_pub = self.create_publisher(Float64MultiArray, "tether/length_schedule", PLANS)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", RELIABLE)
        self.uav_pose: tuple[float, float, float] | None = None
        self.ugv_pose: tuple[float, float, float] | None = None
        self.create_subscription(PoseStamped, "uav/goal", self._on_goal, RELIABLE)
        self.create_subscription(PoseWithCovarianceStamped, "uav/pose", self._on_uav_pose, SENSOR_SUB)
        self.create_subscription(Odometry, "ugv/odom", self._on_odom, SENSOR_SUB)
        self.world = None
        self.model = None
        try:
            self.model = TeamModel(ugv=UgvModel(reel_offset=tuple(reel), clearance=clearance),
                                   uav=UavModel(clearance=clearance),
                                   tether=TetherOptions(model=tmodel, slack=slack, max_length=max_len,
                                                        clearance=clearance))
            self.world = load_world(self.world_name)
            self.get_logger().info(f"planner ready: world {self.world.name}, {self.planner_name}, {self.mode}")
        except (WorldFileError, ValueError) as exc:
            self.get_logger().error(f"planner not ready: {exc}")
            self._diagnose(DiagnosticStatus.ERROR, f"configuration error: {exc}", {})

    def _apply(self, changes: dict) -> None:
        """A run-time change (already checked): the next goal uses it."""
        p = {**self.p, **changes}
        self.planner_name, self.time_budget, self.mode, self.path_step = (
            p["planner"], p["time_budget"], p["mode"], p["path_step"])
        self.get_logger().info(f"parameters changed: {changes}")

    # --- inputs ------------------------------------------------------------------------------
    def _odom_to_map(self, x: float, y: float, yaw: float) -> tuple[float, float, float]:
        return _compose(self.map_to_odom, x, y, yaw)

    def _on_uav_pose(self, msg: PoseWithCovarianceStamped) -> None:
        p = msg.pose.pose.position
        mx, my, _ = self._odom_to_map(p.x, p.y, 0.0)
        self.uav_pose = (mx, my, p.z)

    def _on_odom(self, msg: Odometry) -> None:
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        self.ugv_pose = self._odom_to_map(p.x, p.y, _yaw_of(q))

    def _on_goal(self, msg: PoseStamped) -> None:
        p = msg.pose.position
        frame = frames.unprefixed(msg.header.frame_id or frames.ODOM, self.prefix)
        if frame is None:
            self._diagnose(DiagnosticStatus.ERROR, f"goal in frame {msg.header.frame_id!r} refused: not this "
                           f"team's (frame_prefix {self.prefix!r})", {})
            return
        if frame == frames.MAP:
            goal = (p.x, p.y, p.z)
        else:
            gx, gy, _ = self._odom_to_map(p.x, p.y, 0.0)
            goal = (gx, gy, p.z)
        values = {"goal": f"{goal[0]:.2f} {goal[1]:.2f} {goal[2]:.2f}", "planner": self.planner_name,
                  "mode": self.mode}
        if self.world is None:
            self._diagnose(DiagnosticStatus.ERROR, "cannot plan: world not loaded", values)
            return
        if self.uav_pose is None or self.ugv_pose is None:
            missing = [n for n, v in (("/uav/pose", self.uav_pose), ("/ugv/odom", self.ugv_pose)) if v is None]
            self._diagnose(DiagnosticStatus.ERROR, f"cannot plan: no {' or '.join(missing)} received yet", values)
            return
        req = PlanRequest(uav_start=self.uav_pose, uav_goal=goal, ugv_start=self.ugv_pose, kind=self.kind,
                          planner=self.planner_name, time_budget=self.time_budget, mode=self.mode)
        result = plan(self.world, req, self.model)
        values.update({"status": result.status, "solve_time_s": f"{result.solve_time:.3f}"})
        if not result.ok:
            self._diagnose(DiagnosticStatus.ERROR, result.reason, values)
            return
        checker = TeamChecker(self.world, self.model, tether_aware=True, check_ugv=self.kind == "marsupial")
        wps = densify(checker, result.waypoints, self.path_step) if self.path_step > 0 else result.waypoints
        self._publish(wps, msg.header.stamp)
        values.update({"waypoints": str(len(wps)), "path_length_m": f"{result.path_length:.2f}",
                       "max_tether_length_m": f"{result.max_tether_length:.2f}"})
        self._diagnose(DiagnosticStatus.OK, result.reason, values)

    # --- outputs -----------------------------------------------------------------------------
    def _to_frame(self, x: float, y: float, yaw: float) -> tuple[float, float, float]:
        if self.frame_id == frames.MAP:
            return x, y, yaw
        return tf.se2_compose(tf.se2_invert(self.map_to_odom), (x, y, yaw))

    def _publish(self, waypoints, stamp) -> None:
        uav_path, ugv_path = Path(), Path()
        for path in (uav_path, ugv_path):
            path.header.frame_id = self.frame_id
            path.header.stamp = self.get_clock().now().to_msg()
        for w in waypoints:
            ux, uy, _ = self._to_frame(w.uav[0], w.uav[1], 0.0)
            gx, gy, gyaw = self._to_frame(*w.ugv)
            a = PoseStamped()
            a.header = uav_path.header
            a.pose.position.x, a.pose.position.y, a.pose.position.z = ux, uy, w.uav[2]
            a.pose.orientation.w = 1.0
            uav_path.poses.append(a)
            b = PoseStamped()
            b.header = ugv_path.header
            b.pose.position.x, b.pose.position.y = gx, gy
            b.pose.orientation.z, b.pose.orientation.w = math.sin(gyaw / 2), math.cos(gyaw / 2)
            ugv_path.poses.append(b)
        sched = Float64MultiArray()
        sched.layout.dim.append(MultiArrayDimension(label="tether_length", size=len(waypoints), stride=len(waypoints)))
        sched.data = [float(w.tether_length) for w in waypoints]
        self.uav_path_pub.publish(uav_path)
        self.ugv_path_pub.publish(ugv_path)
        self.schedule_pub.publish(sched)
        self.health.published(self.get_clock().now().nanoseconds * 1e-9)

    def _diagnose(self, level: int, message: str, values: dict[str, str]) -> None:
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        st = DiagnosticStatus(level=level, name=qualified("planner", self.get_namespace()), message=message,
                              hardware_id="tether_planner")
        _, _, out = self.health.evaluate(self.get_clock().now().nanoseconds * 1e-9, expected=False)
        values = {**values, **{f"output.{k}": v for k, v in out.items()}}
        st.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        arr.status.append(st)
        self.diag_pub.publish(arr)
        if level != DiagnosticStatus.OK:
            self.get_logger().warning(message)


def main(args: list[str] | None = None) -> int:
    """Console script ``marsupial-planner`` (Jazzy pattern; a bad parameter: one line, exit 2)."""
    return run_node(PlannerNode, args, prog="marsupial-planner")


if __name__ == "__main__":
    sys.exit(main())
