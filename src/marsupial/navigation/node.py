"""``navigation`` ROS 2 node: a thin adapter around :class:`~marsupial.navigation.controller.NavigationController`.

Subscribes
    ``/uav/pose`` (geometry_msgs/PoseWithCovarianceStamped, ``odom``) — the localizer's estimate;
    ``/uav/pose_reel`` (same type, ``reel``) — used in ``tether`` mode;
    ``/ugv/odom`` (nav_msgs/Odometry) — carrier pose, places the reel;
    ``/tether/state`` (sensor_msgs/JointState) — the reel's tension, for the tension trim;
    ``/uav/goal`` (geometry_msgs/PoseStamped) — frame ``reel`` = relative to the reel, anything
    else is taken as ``odom``;
    ``/uav/path``, ``/ugv/path`` (nav_msgs/Path, ``odom``) and ``/tether/length_schedule``
    (std_msgs/Float64MultiArray, one length [m] per ``/uav/path`` pose) — the planner's output.
Publishes
    ``/uav/cmd`` (geometry_msgs/PoseStamped, ``odom``) — UAV position set point;
    ``/tether/length_cmd`` (std_msgs/Float64) — reel length [m];
    ``/ugv/cmd_vel`` (geometry_msgs/Twist) — while a UGV path is followed (zero once done);
    ``/diagnostics`` — status ``navigation`` (OK / WARN stale estimate or clamped set point /
    ERROR missing inputs), once per second and on every change of level.
Parameters
    ``mode`` (``position`` | ``tether``), ``control_rate`` [Hz] (20), ``ki`` [1/s] (0.8),
    ``kp`` (0.0), ``max_correction`` [m] (1.5), ``world`` (world name/path for the set point
    bounds; empty = none), ``map_to_odom`` ([x, y, yaw] of ``odom`` in ``map``, [0, 0, 0]),
    ``margin`` [m] (0.1), ``reel_mount`` ([x, y, z] in ``base_link``, [0, 0, 0.45]; the carrier's
    latched ``/ugv/reel_mount`` overrides it once received),
    ``command_reel`` (true), ``length_slack`` (0.05), ``horizontal_tension`` [N] (1.0),
    ``length_source`` (``schedule``: the planner's lengths along a path; ``catenary``: always the
    general catenary's arc to the target at ``horizontal_tension``), ``tension_trim_gain`` [m/s]
    (0.05; with ``catenary``, the reel's load cell on ``/tether/state`` trims that arc toward the
    design catenary's reel tension at this rate per unit of ``ln(T / T_ref)``; 0 = off),
    ``tension_trim_limit`` [m] (0.1: the trim only takes up slack, at most this much),
    ``stale_timeout`` [s] (0.5), ``max_estimate_sigma`` [m] (0.3: an estimate whose position
    standard deviation is larger is not followed), ``ki_length`` / ``ki_elevation`` / ``ki_azimuth`` (0.6, tether
    mode), ``lookahead`` [m] (0.5), ``max_linear`` [m/s] (0.3), ``max_angular`` [rad/s] (0.8),
    ``cruise_speed`` [m/s] (0.4), ``max_rate`` [m/s] (0 = none: the set point may jump; otherwise
    it moves toward a new target at most this fast), ``estimate_offset`` ([x, y, z] [m] added to
    ``/uav/pose`` before use, [0, 0, 0]; ``[0, 0, 0.05]`` turns the sim's tether attachment point
    into the UAV centre that ``/uav/cmd`` commands).

Every parameter has a descriptor (units, range or choices) and is read-only (the controller is built
once); a bad value is one line and exit 2. ``frame_prefix`` ("") prefixes the ``odom`` frame of its
set points; a goal in ``reel`` / ``odom`` with or without this node's prefix is taken as this
team's; a goal in another team's frame is refused with a diagnostic. Topic names are relative (a
namespace moves them; ``/diagnostics`` is global).

Run alone: ``python -m marsupial.navigation.node --ros-args -p mode:=position -p world:=studio``.
"""

from __future__ import annotations

import math
import sys

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import JointState
from rclpy.node import Node
from std_msgs.msg import Float64, Float64MultiArray

from marsupial_core import frames
from marsupial_core.tether import TetherStateError
from marsupial_core import transforms as tf
from marsupial_ros import diagnostics
from marsupial_ros import params as rp
from marsupial_ros.health import OutputHealth
from marsupial_ros.qos import LATCHED, RELIABLE, SENSOR_SUB
from marsupial_ros.messages import pose_stamped, tether_reading_of, xyz_of, xyzw_of
from marsupial_ros.node_main import run_node

from marsupial.navigation.controller import LENGTH_SOURCES, NavControllerParams, NavigationController
from marsupial.navigation.path_follow import PurePursuitParams, UavPathParams
from marsupial.navigation.pid import PIDGains
from marsupial.navigation.position_mode import SetpointCorrectorParams
from marsupial.navigation.tether_nav import TensionTrimParams, TetherNavParams

_V3 = dict(low=-1e6, high=1e6, lengths=(3,))
#: the node's parameters (read-only; units in the descriptions)
PARAMS: tuple[rp.Spec, ...] = (
    rp.Spec("mode", "position", "position (set point corrector) or tether (tether-space loops)",
            choices=("position", "tether")),
    rp.Spec("control_rate", 20.0, "control rate [Hz]", low=0.1, high=1000.0),
    rp.Spec("ki", 0.8, "integral gain of the set point corrector [1/s]", low=0.0, high=100.0),
    rp.Spec("kp", 0.0, "proportional gain of the set point corrector [-]", low=0.0, high=100.0),
    rp.Spec("max_correction", 1.5, "largest correction of the set point [m]", low=0.0, high=100.0),
    rp.Spec("world", "", "world name or path for the set point bounds; empty = none"),
    rp.Spec("map_to_odom", [0.0, 0.0, 0.0], "pose of odom in map: x [m], y [m], yaw [rad]", **_V3),
    rp.Spec("margin", 0.1, "margin inside the world bounds [m]", low=0.0, high=100.0),
    rp.Spec("reel_mount", list(frames.DEFAULT_REEL_MOUNT_XYZ), "reel in base_link, xyz [m] (ugv/reel_mount "
            "overrides it)", low=-100.0, high=100.0, lengths=(3,)),
    rp.Spec("command_reel", True, "command the reel length (tether/length_cmd)"),
    rp.Spec("length_slack", 0.05, "tether length above the chord [-]", low=0.0, high=10.0),
    rp.Spec("horizontal_tension", 1.0, "horizontal tension of the reel length's catenary, and the set point "
            "of tether mode [N]", low=0.0, high=1000.0),
    rp.Spec("length_source", "schedule", "reel length in position mode: the planner's schedule along a path, "
            "or always the catenary arc at horizontal_tension", choices=LENGTH_SOURCES),
    rp.Spec("tension_trim_gain", 0.05, "length_source catenary: trim rate of the reel length per unit of "
            "ln(reel tension / design catenary's reel tension) [m/s]; 0 = off", low=0.0, high=10.0),
    rp.Spec("tension_trim_limit", 0.1, "largest tension trim of the reel length: reeled in below the arc [m]",
            low=0.0, high=10.0),
    rp.Spec("stale_timeout", 0.5, "an estimate older than this is not followed [s]", low=0.0, high=60.0,
            low_open=True),
    rp.Spec("max_estimate_sigma", 0.3, "an estimate with a larger position sigma is not followed [m]", low=0.0,
            high=1000.0, low_open=True),
    rp.Spec("ki_length", 0.6, "integral gain of the length loop (tether mode) [1/s]", low=0.0, high=100.0),
    rp.Spec("ki_elevation", 0.6, "integral gain of the elevation loop (tether mode) [1/s]", low=0.0, high=100.0),
    rp.Spec("ki_azimuth", 0.6, "integral gain of the azimuth loop (tether mode) [1/s]", low=0.0, high=100.0),
    rp.Spec("lookahead", 0.5, "pure pursuit lookahead of the UGV path [m]", low=0.0, high=100.0, low_open=True),
    rp.Spec("max_linear", 0.3, "UGV speed limit [m/s]", low=0.0, high=100.0, low_open=True),
    rp.Spec("max_angular", 0.8, "UGV yaw rate limit [rad/s]", low=0.0, high=100.0, low_open=True),
    rp.Spec("cruise_speed", 0.4, "UAV speed along a planned path [m/s]", low=0.0, high=100.0, low_open=True),
    rp.Spec("max_rate", 0.0, "set point rate limit [m/s]; 0 = none", low=0.0, high=1000.0),
    rp.Spec("estimate_offset", [0.0, 0.0, 0.0], "added to uav/pose before use, xyz [m]", low=-100.0, high=100.0,
            lengths=(3,)),
    rp.FRAME_PREFIX,
)


def _bounds_in_odom(world: str, map_to_odom: list[float]) -> tuple[tuple, tuple] | tuple[None, None]:
    """World bounds (map) expressed in ``odom`` (axis-aligned box around the rotated box)."""
    if not world:
        return None, None
    from marsupial_core.world import load_world

    w = load_world(world)
    map_in_odom = tf.se2_invert((list(map_to_odom) + [0.0, 0.0, 0.0])[:3])
    corners = [tf.se2_transform_point(map_in_odom, x, y)
               for x in (w.bounds_min[0], w.bounds_max[0]) for y in (w.bounds_min[1], w.bounds_max[1])]
    arr = np.array(corners)
    lo = (float(arr[:, 0].min()), float(arr[:, 1].min()), float(w.bounds_min[2]))
    hi = (float(arr[:, 0].max()), float(arr[:, 1].max()), float(w.bounds_max[2]))
    return lo, hi


class NavigationNode(Node):
    """ROS adapter of :class:`NavigationController` (see the module docstring)."""

    def __init__(self, **kwargs) -> None:
        super().__init__("navigation", **kwargs)
        v = rp.declare(self, PARAMS)
        self.prefix = frames.normalize_prefix(v["frame_prefix"])
        self.odom_frame = frames.prefixed(frames.ODOM, self.prefix)
        try:
            bounds = _bounds_in_odom(v["world"], list(v["map_to_odom"]))
        except (OSError, ValueError) as exc:
            raise ValueError(f"parameter world: {exc}") from None
        corrector = SetpointCorrectorParams(
            kp=v["kp"], ki=v["ki"], max_correction=v["max_correction"],
            bounds_min=bounds[0], bounds_max=bounds[1], margin=v["margin"], max_rate=(v["max_rate"] or None))
        # /uav/pose is the tether's attachment point on the UAV; /uav/cmd is the UAV's centre
        self.estimate_offset = np.array(v["estimate_offset"], dtype=float)

        def loop(name: str, limit: float) -> PIDGains:
            return PIDGains(kp=0.0, ki=v[f"ki_{name}"], out_min=-limit, out_max=limit)

        tension = v["horizontal_tension"]
        params = NavControllerParams(
            mode=v["mode"], corrector=corrector,
            tether_nav=TetherNavParams(length_gains=loop("length", 1.0), elevation_gains=loop("elevation", 0.6),
                                       azimuth_gains=loop("azimuth", 0.6), horizontal_tension=tension),
            pursuit=PurePursuitParams(lookahead=v["lookahead"], max_linear=v["max_linear"],
                                      max_angular=v["max_angular"]),
            uav_path=UavPathParams(cruise_speed=v["cruise_speed"]),
            reel_mount_xyz=tuple(v["reel_mount"]), command_reel=v["command_reel"],
            length_slack=v["length_slack"], horizontal_tension=tension, length_source=v["length_source"],
            tension_trim=TensionTrimParams(gain=v["tension_trim_gain"], max_in=v["tension_trim_limit"],
                                           stale_timeout=v["stale_timeout"]),
            tether_offset=tuple(-float(a) for a in v["estimate_offset"]),
            stale_timeout=v["stale_timeout"], max_estimate_sigma=v["max_estimate_sigma"])
        self.ctl = NavigationController(params)
        rate = v["control_rate"]
        reliable = RELIABLE
        self.health = OutputHealth("uav/cmd", start=self._now())
        self.cmd_pub = self.create_publisher(PoseStamped, "uav/cmd", reliable)
        self.len_pub = self.create_publisher(Float64, "tether/length_cmd", reliable)
        self.vel_pub = self.create_publisher(Twist, "ugv/cmd_vel", reliable)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", RELIABLE)
        self.create_subscription(PoseWithCovarianceStamped, "uav/pose", self._on_pose, SENSOR_SUB)
        self.create_subscription(PoseWithCovarianceStamped, "uav/pose_reel", self._on_pose_reel, SENSOR_SUB)
        self.create_subscription(Odometry, "ugv/odom", self._on_odom, SENSOR_SUB)
        self.create_subscription(JointState, "tether/state", self._on_tether, SENSOR_SUB)
        self.create_subscription(PoseStamped, "uav/goal", self._on_goal, reliable)
        # volatile reliable: matches the planner's latched paths and any other reliable publisher
        self.create_subscription(Path, "uav/path", self._on_uav_path, reliable)
        self.create_subscription(Path, "ugv/path", self._on_ugv_path, reliable)
        self.create_subscription(Float64MultiArray, "tether/length_schedule", self._on_schedule, reliable)
        # the carrier's latched mount wins over the parameter
        self.create_subscription(PoseStamped, "ugv/reel_mount", self._on_reel_mount, LATCHED)
        self.create_timer(1.0 / rate, self._tick)
        self._last_diag = -math.inf
        self._last_level = -1
        self._ugv_was_active = False
        self._pending_schedule: list[float] | None = None

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _stamp(self, header) -> float:
        t = header.stamp.sec + header.stamp.nanosec * 1e-9
        return t if t > 0 else self._now()

    def _on_pose(self, msg) -> None:
        self.ctl.on_uav_pose(self._stamp(msg.header), xyz_of(msg.pose.pose.position) + self.estimate_offset,
                             list(msg.pose.covariance))

    def _on_pose_reel(self, msg) -> None:
        p = msg.pose.pose.position
        self.ctl.on_uav_pose_reel(self._stamp(msg.header), (p.x, p.y, p.z), list(msg.pose.covariance))

    def _on_odom(self, msg) -> None:
        p = msg.pose.pose.position
        self.ctl.on_odom(self._stamp(msg.header), p.x, p.y, tf.yaw_of(xyzw_of(msg.pose.pose.orientation)))

    def _on_tether(self, msg) -> None:
        try:
            reading = tether_reading_of(msg)
        except TetherStateError:
            return  # the localizer reports a malformed reading; the trim holds
        self.ctl.on_reel_tension(self._stamp(msg.header), reading.tension)

    def _on_reel_mount(self, msg) -> None:
        try:
            self.ctl.on_reel_mount(xyz_of(msg.pose.position))
        except ValueError as exc:
            self._diagnose(diagnostics.ERROR, f"/ugv/reel_mount ignored: {exc}", {})

    def _on_goal(self, msg) -> None:
        p = msg.pose.position
        frame = frames.unprefixed(msg.header.frame_id or frames.ODOM, self.prefix)
        if frame is None:
            self._diagnose(diagnostics.ERROR, f"goal rejected: frame {msg.header.frame_id!r} is not this team's "
                           f"(frame_prefix {self.prefix!r})", {})
            return
        try:
            self.ctl.on_goal((p.x, p.y, p.z), frames.REEL if frame == frames.REEL else frames.ODOM)
        except ValueError as exc:
            self._diagnose(diagnostics.ERROR, f"goal rejected: {exc}", {})

    def _on_uav_path(self, msg) -> None:
        pts = [(ps.pose.position.x, ps.pose.position.y, ps.pose.position.z) for ps in msg.poses]
        if not pts:
            return
        try:
            sched = self._pending_schedule if self._pending_schedule and len(self._pending_schedule) == len(pts) \
                else None
            self.ctl.on_uav_path(np.array(pts), sched)
        except ValueError as exc:
            self._diagnose(diagnostics.ERROR, f"/uav/path rejected: {exc}", {})

    def _on_schedule(self, msg) -> None:
        self._pending_schedule = list(msg.data)
        try:
            self.ctl.on_length_schedule(np.array(msg.data))
        except ValueError:
            pass  # the schedule belongs to a path not received yet; kept for it

    def _on_ugv_path(self, msg) -> None:
        pts = np.array([(ps.pose.position.x, ps.pose.position.y) for ps in msg.poses]).reshape(-1, 2)
        try:
            self.ctl.on_ugv_path(pts)
        except ValueError as exc:
            self._diagnose(diagnostics.ERROR, f"/ugv/path rejected: {exc}", {})

    def _tick(self) -> None:
        now = self._now()
        out = self.ctl.step(now)
        stamp = self.get_clock().now().to_msg()
        if out.uav_setpoint is not None:
            self.cmd_pub.publish(pose_stamped(out.uav_setpoint, self.odom_frame, stamp))
            self.health.published(now)
        if out.length_cmd is not None and math.isfinite(out.length_cmd):
            self.len_pub.publish(Float64(data=float(out.length_cmd)))
        if out.ugv_cmd is not None:
            tw = Twist()
            tw.linear.x, tw.angular.z = float(out.ugv_cmd[0]), float(out.ugv_cmd[1])
            self.vel_pub.publish(tw)
        if out.level != self._last_level or now - self._last_diag >= 1.0:
            self._diagnose(out.level, out.status.get("uav", "ok"), out.status)
            self._last_level, self._last_diag = out.level, now

    def _diagnose(self, level: int, message: str, values: dict) -> None:
        _, _, out = self.health.evaluate(self._now(), expected=False)   # reported, judged by the controller
        values = {**values, **{f"output.{k}": v for k, v in out.items()}}
        st = diagnostics.status(diagnostics.qualified("navigation", self.get_namespace()), level, message, values,
                                hardware_id="marsupial_navigation")
        self.diag_pub.publish(diagnostics.diagnostic_array(self.get_clock().now().to_msg(), st))


def main(args: list[str] | None = None) -> int:
    """Console entry point (Jazzy pattern)."""
    return run_node(NavigationNode, args, prog="navigation")


if __name__ == "__main__":
    sys.exit(main())
