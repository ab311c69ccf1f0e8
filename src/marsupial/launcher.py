"""``marsupial mission run``: every node as its own OS process on a private ROS domain.

Order of events:

1. the mission file is validated completely (nothing starts on a bad file);
2. a private ``ROS_DOMAIN_ID`` with localhost-only discovery is chosen
   (:func:`marsupial.ros_env.isolated_ros_env`);
3. the recorder, the tether localizer, the ugv_carrier node, the mission executor and, last, the
   sim bridge (paused) are started through :class:`marsupial.supervisor.Supervisor`; the launcher's
   own small ROS node waits (bounded) until every node is in the graph and the recorder has
   subscribed to the sensor topics (and, with planned goals, to ``/uav/goal``), then un-pauses the sim
   (``/sim/pause`` False);
4. the mission runs (progress bar on sim time) until the executor exits with 0 at the mission's
   duration -- success -- or any process dies or the wall-clock bound passes -- failure;
5. everything is stopped in order (SIGINT, SIGTERM, SIGKILL per process group, bounded waits),
   also on Ctrl-C, SIGTERM and SIGHUP; the recorder stops last, so the bag holds everything; from
   the first signal on, further signals are only noted: the shutdown, ``summary.json`` and the
   report always finish;
6. the bag is evaluated offline (:mod:`marsupial.evaluation`) into ``summary.json``, and the
   verdict (:mod:`marsupial.verdict`) says ``ok`` only when the mission's ``expect`` section
   holds. While it runs, a watchdog (:func:`watch_rules`) fails the run when a node stops
   producing its output (stopped, hung, starved) and names it.

Several teams (a mission file with ``teams:``): one recorder and one sim bridge (its team list in
``sim_teams.yaml``, :func:`teams_file_data`) for the run, and each team's localizer, carrier,
executor (planner, navigation) in the team's namespace with its frame prefix
(``-r __ns:=/team1 -p frame_prefix:=team1/``; processes ``team1.localizer``, ...). Readiness, the
watchdog and the executors' exits are per team; the run succeeds when every team's executor has
finished. ``summary.json`` gets one section per team (``teams.team1``: localization, odometry,
drops, status, verdict) and the run's verdict is the worst team's
(:func:`marsupial.verdict.combine`).

Output folder: ``bag/`` (rosbag2, MCAP), ``summary.json``, ``mission.yaml`` (the file that ran),
``logs/NAME.log`` (each process's output), ``sim_teams.yaml`` (several teams).
"""

from __future__ import annotations

import json
import logging
import math
import os
import signal
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from marsupial.evaluation import physical_params
from marsupial.mission_executor import EXIT_PLAN_FAILED
from marsupial.mission import Mission
from marsupial.recording import bag_path, recover_bag
from marsupial.ros_env import isolated_ros_env, release_domain
from marsupial.supervisor import ChildExited, StopTimeouts, Supervisor, Watchdog, WatchRule, python_target

log = logging.getLogger(__name__)

#: process name -> ROS node name
NODE_NAMES = {"recorder": "mission_recorder", "localizer": "tether_localizer", "carrier": "ugv_carrier",
              "planner": "planner", "navigation": "navigation", "executor": "mission_executor",
              "sim": "sim_bridge", "viz": "viz"}
#: start order (the sim last, paused); planner and navigation only when the mission needs them
START_ORDER = ("recorder", "viz", "localizer", "carrier", "planner", "navigation", "executor", "sim")
#: stop order: the commanders first, then the sim (time stops), the recorder last (it must see everything)
STOP_ORDER = ("executor", "navigation", "planner", "sim", "localizer", "carrier", "viz", "recorder")
SENSOR_TOPICS = ("/tether/state", "/uav/imu", "/ugv/wheel_states", "/sim/ground_truth/tether_end")
#: topics whose messages are sent once (planned missions): the recorder must listen before the start
ONE_SHOT_TOPICS = ("/uav/goal",)


class MissionFailed(RuntimeError):
    """The mission did not complete; the message says why (``child``: the process at fault)."""

    def __init__(self, message: str, child: str | None = None) -> None:
        super().__init__(message)
        self.child = child


@dataclass
class RunOptions:
    """How to run a mission: output folder, ``speed`` (sim/wall; <= 0 = as fast as possible),
    ``gui``, ``progress`` bar, the stop timeouts, the ROS domain and ``viz_port``: the Foxglove live
    view's WebSocket port (``marsupial.viz``; None = no live view)."""

    out_dir: Path
    speed: float = 1.0
    gui: bool = False
    progress: bool = True
    timeouts: StopTimeouts = field(default_factory=StopTimeouts)
    domain_id: int | None = None
    viz_port: int | None = None


@dataclass
class RunResult:
    """Outcome of :func:`run_mission`: exit ``code`` (0 ok, 1 failed, 3 degraded -- see
    :mod:`marsupial.verdict` --, 130 Ctrl-C, 143 SIGTERM), ``reason``,
    ``summary`` (the content of summary.json), the child return codes and the ``report`` path
    (``report.md``; None when it could not be written)."""

    code: int
    reason: str
    summary: dict[str, Any]
    children: dict[str, int | None]
    report: Path | None = None


def process_name(base: str, team: str = "") -> str:
    """The supervisor's name of a team's process: ``localizer`` (single team), ``team1.localizer``."""
    return f"{team}.{base}" if team else base


def split_process(name: str) -> tuple[str, str]:
    """``(team, base)`` of a process name (``("", "sim")``, ``("team1", "localizer")``)."""
    team, _, base = name.rpartition(".")
    return team, base


def node_full_name(name: str) -> str:
    """The ROS node (``/team1/tether_localizer``, ``/sim_bridge``) a process of the run is."""
    team, base = split_process(name)
    return (f"/{team}/" if team else "/") + NODE_NAMES[base]


def initial_uav_state(mission: Mission) -> tuple[tuple[float, float, float], float]:
    """UAV start offset in the reel frame [m] (at the first target, so the run starts in hover) and
    the initial paid-out length [m] (the executor's length policy, never shorter than the chord).
    ``mission``: a single team's view (its ``ugv.start`` places map-frame targets)."""
    import numpy as np

    from marsupial_core import frames
    from marsupial_core import transforms as tf

    first = mission.targets[0]
    p = np.asarray(first.position, dtype=float)
    if first.frame != "reel":
        mount = frames.reel_mount(mission.reel_mount.xyz, mission.reel_mount.rpy)
        if first.frame == "map":
            base = frames.odom_in_map(mission.ugv_start())
            p = tf.transform_point(*tf.invert(*tf.compose(*base, *mount)), p)
        else:  # odom = the start pose
            p = tf.transform_point(*tf.invert(*mount), p)
    # the tether ends at the UAV's attachment point, the target is the UAV's centre (level)
    end = frames.attachment_from_centre(p)
    chord = float(np.linalg.norm(end))
    t = mission.tether
    if t.mode == "length" and mission.uses_navigation:
        # what the navigation node will command (length_source catenary): the general catenary's
        # arc at the design tension, so the reel does not jump at the first command
        from marsupial.navigation.tether_nav import catenary_reel_length

        length = catenary_reel_length(end, t.design_tension, t.slack)
    else:
        length = chord * (1.0 + t.slack) + t.extra
    length = max(length, chord + 1e-3)
    return (float(p[0]), float(p[1]), float(p[2])), length


def _ros_args(params: dict[str, Any], remap: dict[str, str] | None = None, namespace: str = "/") -> list[str]:
    out = ["--ros-args"]
    if namespace.strip("/"):
        out += ["-r", f"__ns:=/{namespace.strip('/')}"]
    for src, dst in (remap or {}).items():
        out += ["-r", f"{src}:={dst}"]
    for k, v in params.items():
        if isinstance(v, bool):
            val = "true" if v else "false"
        elif isinstance(v, (list, tuple)):
            val = "[" + ", ".join(repr(float(x)) for x in v) + "]"
        else:
            val = str(v)
        out += ["-p", f"{k}:={val}"]
    return out


def teams_file_data(mission: Mission) -> dict[str, Any]:
    """The sim bridge's team list (``teams_file``) of a several-team mission: each team's name,
    start, reel mount, UAV start and initial tether length (and winch gain)."""
    items = []
    for view in mission.team_views():
        start, length0 = initial_uav_state(view)
        item = {"name": view.team, "start": [float(v) for v in view.ugv_start()],
                "reel_mount": [float(v) for v in (*view.reel_mount.xyz, *view.reel_mount.rpy)],
                "uav_start": list(start), "tether_initial_length": float(length0)}
        if view.tether.winch_gain > 0:
            item["reel_tension_gain"] = float(view.tether.winch_gain)
        items.append(item)
    return {"teams": items}


def _team_commands(view: Mission, mission_file: Path, opts: RunOptions) -> dict[str, list[str]]:
    """The command lines of one team's nodes (localizer, carrier, planner, navigation, executor),
    in the team's namespace with its frame prefix (the single team: the root, no prefix)."""
    ns, prefix = view.namespace, view.frame_prefix
    named = {"frame_prefix": prefix} if prefix else {}
    mount6 = list(view.reel_mount.xyz) + list(view.reel_mount.rpy)
    phys = physical_params()
    loc = view.localizer
    localizer_params = {
        "use_sim_time": True, "uav_weight": phys.uav_weight_n, "tether_density": phys.tether_density_kg_m,
        "gravity": phys.gravity_m_s2, "method": loc.method, "max_skew": loc.max_skew,
        "stale_timeout": loc.stale_timeout, "imu_reference": "reel",
        # the localizer's own noise model (not the sim's sensor noise: see LocalizerSettings)
        "noise_length": loc.noise_length, "noise_elevation": loc.noise_angle,
        "noise_azimuth": loc.noise_angle, "noise_lean": loc.noise_lean,
        "noise_tension": loc.noise_tension, "reel_mount": mount6, **named,
    }
    from marsupial_sim.config import SimConfig

    ugv_cfg = SimConfig().ugv
    carrier_params = {"use_sim_time": True, "reel_mount": mount6,
                      # the simulated Husky is skid-steered: it turns as a diff drive of track x
                      # skid_factor (1.07 m; measured from recorded turns: 1.02-1.07 m). With the
                      # geometric 0.57 m track the odometry's yaw ran ~1.9x ahead of the truth.
                      "wheel_radius": ugv_cfg.wheel_radius_m,
                      "track_width": ugv_cfg.track_width_m * ugv_cfg.skid_factor,
                      "max_linear_speed": max(view.ugv.max_speed, 0.01),
                      "max_angular_speed": max(view.ugv.max_turn_rate, 0.01), **named}
    executor_params = {"use_sim_time": True, "mission": str(mission_file), **named}
    if view.team:
        executor_params["team"] = view.team
    cmds = {
        "localizer": python_target("tether_localizer.node:main", *_ros_args(localizer_params, namespace=ns)),
        "carrier": python_target("ugv_carrier.node:main", *_ros_args(carrier_params, namespace=ns)),
        "executor": python_target("marsupial.executor_node:main", *_ros_args(executor_params, namespace=ns)),
    }
    map_to_odom = [float(v) for v in view.ugv_start()]
    if view.planned:
        pl = view.planner
        cmds["planner"] = python_target("tether_planner.node:main", *_ros_args({
            "use_sim_time": True, "world": view.world, "planner": pl.planner, "time_budget": pl.time_budget,
            "kind": pl.kind, "clearance": pl.clearance, "max_tether_length": pl.max_tether_length,
            "slack": pl.slack, "tether_model": "catenary", "reel_offset": list(view.reel_mount.xyz),
            "path_step": 0.25, "map_to_odom": map_to_odom, "frame_id": "odom", **named}, namespace=ns))
    if view.uses_navigation:
        from marsupial.mission_executor import HOLD_TOPIC
        from marsupial_core.frames import UAV_TETHER_ATTACHMENT

        nav = view.navigation
        attach = UAV_TETHER_ATTACHMENT
        # a relative remap: an absolute one only matches in the root namespace
        cmds["navigation"] = python_target("marsupial.navigation.node:main", *_ros_args({
            "use_sim_time": True, "mode": "position", "world": view.world, "map_to_odom": map_to_odom,
            "ki": nav.ki, "kp": 0.0, "reel_mount": list(view.reel_mount.xyz),
            "command_reel": view.tether.mode == "length", "length_slack": view.tether.slack,
            "length_source": "catenary", "horizontal_tension": view.tether.design_tension,
            "tension_trim_gain": view.tether.tension_trim,
            "lookahead": nav.lookahead, "max_linear": view.ugv.max_speed,
            "max_angular": view.ugv.max_turn_rate, "cruise_speed": nav.cruise_speed,
            "max_rate": max(view.uav_max_speed, 2.0 * nav.cruise_speed),
            "estimate_offset": [-float(a) for a in attach],
            "stale_timeout": max(1.0, view.localizer.stale_timeout), **named},
            remap={"uav/goal": HOLD_TOPIC.lstrip("/")}, namespace=ns))
    return cmds


def node_commands(mission: Mission, mission_file: Path, opts: RunOptions,
                  teams_file: Path | None = None) -> dict[str, list[str]]:
    """Command line of every process of the run (start order): the recorder, every team's nodes
    (``team1.localizer``, ... in ``/team1``; the single team's as ``localizer``, ... in the root),
    the one sim bridge last. A several-team mission needs ``teams_file`` (where
    :func:`teams_file_data` is written for the bridge)."""
    n = mission.noise
    w = mission.wind
    sim_params = {
        "world": mission.world, "seed": mission.seed, "physics_rate": mission.sim.physics_rate,
        "control_rate": mission.sim.control_rate, "sensor_rate": mission.sim.sensor_rate,
        "speed": opts.speed if opts.speed > 0 else 0.0, "gui": opts.gui,
        "noise_length": n.length, "noise_angle": n.angle, "noise_tension": n.tension,
        "noise_attitude": n.attitude, "wind_mean": list(w.mean), "wind_turbulence": w.turbulence,
        "ugv_input": "wheel_cmd", "start_paused": True, "pre_roll": mission.sim.pre_roll,
        # hold the clock at the mission's end even if the executor lags behind a fast sim
        "pause_at": mission.duration + 0.1,
    }
    if mission.teams:
        if teams_file is None:
            raise ValueError("node_commands: a several-team mission needs teams_file")
        sim_params["teams_file"] = str(teams_file)
    else:
        start, length0 = initial_uav_state(mission)
        sim_params.update({"reel_mount": list(mission.reel_mount.xyz) + list(mission.reel_mount.rpy),
                           "uav_start": list(start), "tether_initial_length": length0})
        t = mission.tether
        if t.mode == "length" and mission.uses_navigation and t.tension_trim > 0:
            # the tension trim's reference at the start, held while the world settles
            from marsupial_core import frames
            from marsupial.navigation.tether_nav import catenary_reel_tension

            t0 = catenary_reel_tension(frames.attachment_from_centre(start), t.design_tension)
            if math.isfinite(t0):   # a start straight above the reel has no catenary
                sim_params["pre_roll_tension"] = float(t0)
        if mission.tether.winch_gain > 0:
            sim_params["reel_tension_gain"] = mission.tether.winch_gain
    cmds: dict[str, list[str]] = {
        "recorder": python_target("marsupial.recorder_node:main", *_ros_args(
            {"use_sim_time": True, "output": str(bag_path(opts.out_dir)), "world": mission.world})),
    }
    if opts.viz_port is not None:
        from marsupial.viz.cli import viz_ros_args

        cmds["viz"] = python_target("marsupial.viz.node:main",
                                    *viz_ros_args(opts.viz_port, world=mission.world, use_sim_time=True))
    for view in mission.team_views():
        team_cmds = _team_commands(view, mission_file, opts)
        for base in START_ORDER:
            if base in team_cmds:
                cmds[process_name(base, view.team)] = team_cmds[base]
    cmds["sim"] = python_target("marsupial_sim.bridge_node:main", *_ros_args(sim_params))
    return cmds


def stop_order(names) -> list[str]:
    """The processes ``names`` in stop order (:data:`STOP_ORDER` by kind, every team's alike)."""
    rank = {base: i for i, base in enumerate(STOP_ORDER)}
    return sorted(names, key=lambda n: (rank.get(split_process(n)[1], len(rank)), n))


#: wall seconds an output may pause at least before the watchdog blames its node (a loaded machine
#: pauses processes for a second or two; a stopped node stays silent)
MIN_STALL_WALL_S = 5.0


def watch_rules(mission: Mission, speed: float) -> list[WatchRule]:
    """What every node of a run must keep producing (see :class:`marsupial.supervisor.Watchdog`):
    the localizer poses while tether readings arrive, the carrier odometry while wheel states
    arrive, the sim ``/clock``, the recorder and the executor their diagnostics. Empty when
    ``limits.stall_timeout`` is 0."""
    from marsupial_core.frames import team_topic
    from marsupial_ros.diagnostics import qualified

    stall = mission.limits.stall_timeout
    if stall <= 0:
        return []
    wall = max(MIN_STALL_WALL_S, 1.5 * stall / speed if speed > 0 else MIN_STALL_WALL_S)
    rules = [WatchRule("sim", "/clock", None, wall, None, "/clock"),
             WatchRule("recorder", "diag:mission_recorder", None, wall, None, "its diagnostics")]
    for view in mission.team_views():
        ns, team = view.namespace, view.team
        pose, tether = team_topic("/uav/pose_reel", ns), team_topic("/tether/state", ns)
        odom, wheels = team_topic("/ugv/odom", ns), team_topic("/ugv/wheel_states", ns)
        rules += [
            WatchRule(process_name("localizer", team), pose, tether, wall, stall, f"poses ({pose})"),
            WatchRule(process_name("carrier", team), odom, wheels, wall, stall, f"odometry ({odom})"),
            WatchRule(process_name("executor", team), "diag:" + qualified("mission_executor", ns), None, wall,
                      stall, "its diagnostics"),
        ]
    return rules


#: the watched topics' message types (module, class)
_WATCH_TYPES = {"/uav/pose_reel": ("geometry_msgs.msg", "PoseWithCovarianceStamped"),
                "/tether/state": ("sensor_msgs.msg", "JointState"),
                "/ugv/odom": ("nav_msgs.msg", "Odometry"),
                "/ugv/wheel_states": ("sensor_msgs.msg", "JointState")}


def _watch_type(topic: str) -> tuple[str, str] | None:
    """The message type of a watched topic, in any team's namespace (``/team1/ugv/odom``)."""
    for root, typ in _WATCH_TYPES.items():
        if topic == root or topic.endswith(root):
            return typ
    return None


class _LauncherNode:
    """The launcher's own ROS participant: graph checks, /sim/pause, /clock for progress."""

    def __init__(self, env: dict[str, str], watchdog: Watchdog | None = None,
                 namespaces: tuple[str, ...] = ("/",)) -> None:
        self.watchdog = watchdog
        from marsupial_ros.diagnostics import qualified

        #: status name -> team namespace, for the executors' and planners' errors of every team
        self._executor_status = {qualified("mission_executor: mission", ns): ns for ns in namespaces}
        self._planner_status = {qualified("planner", ns): ns for ns in namespaces}
        self.executor_errors: dict[str, str] = {}
        self.planner_errors: dict[str, str] = {}
        for key in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "RMW_IMPLEMENTATION"):
            os.environ[key] = env[key]
        os.environ.pop("ROS_LOCALHOST_ONLY", None)
        import rclpy
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from rclpy.signals import SignalHandlerOptions
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import Bool

        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node("mission_launcher", context=self.context)
        from rclpy.executors import SingleThreadedExecutor
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.pause_pub = self.node.create_publisher(Bool, "/sim/pause", latched)
        self.Bool = Bool
        self.sim_time = 0.0
        self.sim_paused_ack = False
        self.executor_error = ""
        self.planner_error = ""
        self.node.create_subscription(Clock, "/clock", self._on_clock,
                                      QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
        from diagnostic_msgs.msg import DiagnosticArray
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 10)
        if watchdog is not None:
            import importlib

            from rclpy.qos import qos_profile_sensor_data
            topics = {n for r in watchdog.rules for n in (r.output, r.input) if n and _watch_type(n)}
            for topic in sorted(topics):
                module, cls = _watch_type(topic)
                msg_type = getattr(importlib.import_module(module), cls)
                self.node.create_subscription(msg_type, topic, lambda _m, t=topic: self._saw(t),
                                              qos_profile_sensor_data)

    def _saw(self, name: str) -> None:
        if self.watchdog is not None:
            self.watchdog.saw(name, self.sim_time, time.monotonic())

    def _on_diag(self, msg) -> None:
        from marsupial_ros.diagnostics import level_of

        for st in msg.status:
            self._saw("diag:" + st.name.split(":", 1)[0])
            if st.name.split(":", 1)[0].rpartition("/")[2] == "sim_bridge" and st.message == "paused":
                self.sim_paused_ack = True
            level = level_of(st)
            if level >= 2 and st.name in self._executor_status:
                self.executor_error = st.message
                self.executor_errors[self._executor_status[st.name]] = st.message
            elif level >= 2 and st.name in self._planner_status:
                self.planner_error = st.message
                self.planner_errors[self._planner_status[st.name]] = st.message

    def _on_clock(self, msg) -> None:
        self.sim_time = msg.clock.sec + 1e-9 * msg.clock.nanosec
        self._saw("/clock")

    def spin(self, timeout: float = 0.05) -> None:
        self.executor.spin_once(timeout_sec=timeout)

    def nodes(self) -> set[str]:
        """Full names of the nodes in the graph (``/sim_bridge``, ``/team1/tether_localizer``)."""
        return {(ns.rstrip("/") + "/" + name) for name, ns in self.node.get_node_names_and_namespaces()}

    def subscribers(self, topic: str) -> int:
        """Subscribers of ``topic`` other than this launcher's own (its watchdog listens too)."""
        own = self.node.get_name()
        return sum(1 for i in self.node.get_subscriptions_info_by_topic(topic) if i.node_name != own)

    def recorded(self, topic: str) -> bool:
        """True once the recorder subscribes to ``topic``."""
        return any(i.node_name == NODE_NAMES["recorder"] for i in self.node.get_subscriptions_info_by_topic(topic))

    def unpause(self) -> None:
        self.sim_paused_ack = False
        self.pause_pub.publish(self.Bool(data=False))

    def pause(self, timeout: float = 3.0) -> bool:
        """Hold the sim and wait (bounded) for its final diagnostics (published counts)."""
        self.sim_paused_ack = False
        self.pause_pub.publish(self.Bool(data=True))
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not self.sim_paused_ack:
            self.spin(0.05)
        return self.sim_paused_ack

    def close(self) -> None:
        try:
            self.executor.shutdown()
            self.node.destroy_node()
        finally:
            self.rclpy.try_shutdown(context=self.context)


class _Interrupted(Exception):
    pass


def run_mission(mission: Mission, mission_text: str, opts: RunOptions) -> RunResult:
    """Run a validated mission (see the module docstring). Never leaves a process behind."""
    env = isolated_ros_env(domain_id=opts.domain_id, seed=None)
    try:
        return _run_mission(mission, mission_text, opts, env)
    finally:
        release_domain(env["ROS_DOMAIN_ID"])


def _run_mission(mission: Mission, mission_text: str, opts: RunOptions,
                 env: dict[str, str]) -> RunResult:
    out = Path(opts.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if bag_path(out).exists():
        raise FileExistsError(f"{bag_path(out)} exists: choose another --out folder")
    mission_file = out / "mission.yaml"
    mission_file.write_text(mission_text)
    if mission.world.endswith((".yaml", ".yml")):
        # the copy must still find a world given relative to the original file
        import yaml

        from marsupial_core.validate import load_yaml
        data = load_yaml(mission_text, "mission.yaml")   # as the mission was read (5e-1 a number)
        data["world"] = str(Path(mission.world).resolve())
        mission_file.write_text(yaml.safe_dump(data, sort_keys=False))
    teams_file = None
    if mission.teams:
        import yaml

        teams_file = out / "sim_teams.yaml"
        teams_file.write_text(yaml.safe_dump(teams_file_data(mission), sort_keys=False))
    cmds = node_commands(mission, mission_file, opts, teams_file)
    namespaces = tuple(v.namespace for v in mission.team_views())

    t_wall0 = time.monotonic()
    timings: dict[str, float] = {}
    reason = "ok"
    code = 0
    wall_limit = mission.limits.wall_timeout or (
        60.0 + mission.duration * (3.0 / opts.speed if opts.speed > 0 else 3.0))
    #: SIGTERM and SIGHUP (the terminal closed) take the same clean path as Ctrl-C
    caught = (signal.SIGTERM, signal.SIGHUP)
    old_handlers = {sig: signal.getsignal(sig) for sig in caught}

    def _on_sigterm(signum, frame):
        raise _Interrupted(signum)

    if threading_main():
        for sig in caught:
            signal.signal(sig, _on_sigterm)
    sup = Supervisor(out / "logs", opts.timeouts)
    ros: _LauncherNode | None = None
    children: dict[str, int | None] = {}
    failed: str | None = None
    bar = None
    watchdog = Watchdog([r for r in watch_rules(mission, opts.speed) if r.node in cmds])
    try:
        from marsupial_core.frames import team_topic

        ros = _LauncherNode(env, watchdog, namespaces)
        for name in cmds:
            sup.start(name, cmds[name], env=env)
        # ---- wait until every node is up (bounded)
        expect = {node_full_name(name) for name in cmds}
        sensor_topics = [(team_topic(t, v.namespace), t) for v in mission.team_views() for t in SENSOR_TOPICS]
        one_shot = [team_topic(t, v.namespace) for v in mission.team_views() if v.planned for t in ONE_SHOT_TOPICS]

        def ready() -> bool:
            ros.spin(0.02)
            if not expect <= ros.nodes():
                return False
            # one-shot messages (a planned goal is sent once) must not go out before the recorder listens
            return all(ros.subscribers(full) >= (2 if t in ("/tether/state", "/uav/imu") else 1)
                       for full, t in sensor_topics) and all(ros.recorded(t) for t in one_shot)

        if not sup.wait_until(ready, mission.limits.startup_timeout, poll=0.05):
            missing = sorted(expect - ros.nodes())
            raise MissionFailed(f"not every node came up within {mission.limits.startup_timeout:g} s"
                                + (f"; missing: {missing}" if missing else "; recorder not subscribed"))
        timings["startup_wall_s"] = time.monotonic() - t_wall0
        ros.unpause()
        t_run0 = time.monotonic()
        watchdog.start(ros.sim_time, t_run0)
        # ---- run
        if opts.progress:
            from tqdm import tqdm
            bar = tqdm(total=round(mission.duration, 1), unit="s sim", desc=mission.name,
                       bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s sim [{elapsed}<{remaining}]",
                       file=sys.stderr, disable=None)
        executors = {v.namespace: sup.children[process_name("executor", v.team)] for v in mission.team_views()}
        while True:
            ros.spin(0.05)
            if bar is not None:
                bar.n = round(min(ros.sim_time, mission.duration), 1)
                bar.refresh()
            for ns, executor in executors.items():
                if executor.alive() or executor.returncode == 0:
                    continue
                team = ns.strip("/")
                who = f"team {team}: " if team else ""
                if executor.returncode == EXIT_PLAN_FAILED:
                    why = ros.executor_errors.get(ns) or _last_line(executor.log_tail(2000), "mission_executor: ") \
                        or ros.planner_errors.get(ns) or "planning failed"
                    raise MissionFailed(f"{who}planning failed at sim time {ros.sim_time:.2f} s: "
                                        f"{why.removeprefix('failed: ')}", executor.name)
                raise MissionFailed(f"{who}mission executor exited with code {executor.returncode}", executor.name)
            if all(not e.alive() and e.returncode == 0 for e in executors.values()):
                ros.pause()
                break
            dead = [c for c in sup.children.values() if split_process(c.name)[1] != "executor" and not c.alive()]
            if dead:
                c = dead[0]
                raise MissionFailed(f"{c.name} exited with code {c.returncode} at sim time "
                                    f"{ros.sim_time:.2f} s", c.name)
            if time.monotonic() - t_wall0 > wall_limit:
                raise MissionFailed(f"wall-clock limit of {wall_limit:.0f} s passed at sim time "
                                    f"{ros.sim_time:.2f} s")
            stalled = watchdog.stalled(ros.sim_time, time.monotonic())
            if stalled:
                node, why = stalled[0]
                state = sup.children[node].state()
                detail = {"stopped": "; the process is stopped (SIGSTOP)", "disk-wait": "; the process is in disk wait",
                          "zombie": "; the process is a zombie"}.get(state, f"; process state: {state}")
                raise MissionFailed(f"watchdog: {why} at sim time {ros.sim_time:.2f} s{detail}", node)
        timings["run_wall_s"] = time.monotonic() - t_run0
    except MissionFailed as exc:
        reason, code, failed = str(exc), 1, exc.child
    except ChildExited as exc:
        reason, code = f"{exc.child.name} exited with code {exc.child.returncode} during start-up", 1
        failed = exc.child.name
    except KeyboardInterrupt:
        reason, code = "interrupted (SIGINT)", 130
    except _Interrupted as exc:
        reason, code = f"interrupted (signal {exc.args[0]})", 128 + int(exc.args[0])
    except Exception as exc:  # noqa: BLE001 - a launcher fault still stops everything and summarizes
        log.exception("mission run failed")
        reason, code = f"launcher error: {type(exc).__name__}: {exc}", 1
    finally:
        # from here on, signals never cut the shutdown, the summary or the report short: a second
        # Ctrl-C (or a SIGTERM) is noted and the orderly path goes on (each step is bounded)
        restore = _defer_signals() if threading_main() else None
        if bar is not None:
            bar.close()
        try:
            children = sup.stop(stop_order(sup.children))
        finally:
            sup.stop()  # anything not in the order
            if ros is not None:
                try:
                    ros.close()
                except Exception as exc:  # noqa: BLE001 - closing ROS must not cost the summary
                    log.warning("launcher ROS node not closed cleanly: %s", exc)
    try:
        timings["total_wall_s"] = time.monotonic() - t_wall0
        summary = _summarize(mission, out, reason, code, timings, children, sup, opts)
        if code == 0:
            verdict = _verdict(mission, out, summary)
            code = verdict.exit_code
            summary["status"], summary["exit_code"] = verdict.status, code
            if verdict.reasons:
                reason = "; ".join(verdict.reasons)
            summary["reason"] = reason
            summary["verdict"] = verdict.as_dict()
        if failed is not None and failed in sup.children:
            summary["failed_process"] = {"name": failed, "log": str(sup.children[failed].log_path),
                                         "log_tail": sup.children[failed].log_tail(1500)}
        if restore is not None and restore.signals:
            summary["signals_during_shutdown"] = list(restore.signals)
        _write_summary(out, summary)
        report = write_mission_report(out) if bag_path(out).exists() else None
        if report is not None:
            summary["report"] = str(report)
            _write_summary(out, summary)
    finally:
        if restore is not None:
            restore()
            for sig, handler in old_handlers.items():
                signal.signal(sig, handler if handler is not None else signal.SIG_DFL)
    return RunResult(code=code, reason=reason, summary=summary, children=children, report=report)


def _write_summary(out: Path, summary: dict[str, Any]) -> None:
    """summary.json, written whole (a temporary file renamed over it: never half a file)."""
    tmp = out / "summary.json.tmp"
    tmp.write_text(json.dumps(summary, indent=2, default=_json_default) + "\n")
    os.replace(tmp, out / "summary.json")


class _DeferredSignals:
    """SIGINT / SIGTERM / SIGHUP handlers that only note the signal (and say so on stderr) while
    the shutdown runs; calling the object restores the previous handlers."""

    def __init__(self) -> None:
        self.signals: list[str] = []
        self.old = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
        for sig in self.old:
            signal.signal(sig, self._note)

    def _note(self, signum, frame) -> None:
        name = signal.Signals(signum).name
        self.signals.append(name)
        try:
            os.write(2, f"\n{name}: finishing the shutdown, summary.json and the report first "
                        f"(bounded)\n".encode())
        except OSError:
            pass

    def __call__(self) -> None:
        for sig, handler in self.old.items():
            signal.signal(sig, handler if handler is not None else signal.SIG_DFL)


def _defer_signals() -> _DeferredSignals:
    return _DeferredSignals()


def _verdict(mission: Mission, out: Path, summary: dict[str, Any]):
    """:func:`marsupial.verdict.judge` of a run that went to its end, with the true tracks of the
    recording (``/sim/ground_truth/uav`` and ``ugv``). Several teams: each team judged on its own
    section of the summary (its verdict written there), the run's verdict the worst of them
    (:func:`marsupial.verdict.combine`)."""
    if not mission.teams:
        return _team_verdict(mission, out, summary)
    from marsupial.verdict import combine

    verdicts = {}
    for view in mission.team_views():
        section = summary.setdefault("teams", {}).setdefault(view.team, {})
        shared = {k: summary[k] for k in ("bag_error", "evaluation_error", "bag") if k in summary}
        v = _team_verdict(view, out, {**shared, **section}, view.namespace)
        section["status"], section["verdict"] = v.status, v.as_dict()
        verdicts[view.team] = v
    return combine(verdicts)


def _team_verdict(mission: Mission, out: Path, summary: dict[str, Any], namespace: str = "/"):
    """:func:`marsupial.verdict.judge` of one team (the tracks under ``namespace``)."""
    from marsupial.verdict import Check, judge

    world = uav = ugv = None
    try:
        from marsupial_core.world import load_world

        world = load_world(mission.world)
        bag = Path(summary.get("bag") or bag_path(out))
        if bag.exists() and not summary.get("bag_error"):
            from marsupial.evaluation import load_recording

            rec = load_recording(bag, namespace)
            uav = [p for p, _ in rec.uav.values()]
            ugv = [p for p, _ in rec.ugv.values()]
    except Exception as exc:  # noqa: BLE001 - a verdict that cannot look is not ok
        v = judge(summary, mission, None)
        v.add(Check("tracks", False, f"{type(exc).__name__}: {exc}", None, "failed",
                    f"the robots' tracks could not be read: {type(exc).__name__}: {exc}"))
        return v
    if not uav or not ugv:
        v = judge(summary, mission, world, uav or None, ugv or None)
        v.add(Check("tracks", False, {"uav": len(uav or []), "ugv": len(ugv or [])}, None, "failed",
                    "no ground truth of the UAV or the UGV was recorded"))
        return v
    return judge(summary, mission, world, uav, ugv)


def write_mission_report(out: Path) -> Path | None:
    """:func:`marsupial.mission_report.write_report` into ``out``; a failure is logged as a
    warning and gives None (a report must never cost the run its exit code or summary)."""
    try:
        from marsupial.mission_report import write_report

        return write_report(out)
    except Exception as exc:  # noqa: BLE001 - any report failure is only a warning
        log.warning("mission report not written: %s: %s", type(exc).__name__, exc)
        return None


def _last_line(text: str, prefix: str) -> str:
    lines = [ln[len(prefix):].strip() for ln in text.splitlines() if ln.startswith(prefix)]
    return lines[-1] if lines else ""


def threading_main() -> bool:
    import threading
    return threading.current_thread() is threading.main_thread()


def _json_default(o):
    if isinstance(o, float) and not math.isfinite(o):
        return None
    if isinstance(o, Path):
        return str(o)
    raise TypeError(type(o).__name__)


def _summarize(mission: Mission, out: Path, reason: str, code: int, timings: dict[str, float],
               children: dict[str, int | None], sup: Supervisor, opts: RunOptions) -> dict[str, Any]:
    bag = bag_path(out)
    summary: dict[str, Any] = {
        "mission": mission.name, "status": "ok" if code == 0 else ("interrupted" if code > 128 else "failed"),
        "reason": reason, "exit_code": code, "speed": opts.speed, "bag": str(bag), "storage": "mcap",
        "durations": {"mission_s": mission.duration, **timings},
        "processes": {n: {"returncode": rc, "stop_signal": sup.children[n].stop_signal or None}
                      for n, rc in children.items()},
        "localizer_method": mission.localizer.method,
    }
    if not (bag / "metadata.yaml").exists() and bag.exists():
        try:  # the recorder died without closing the bag: salvage the flushed chunks
            recovered = recover_bag(bag)
            # the recovered recording takes the bag's place, so the report, `mission evaluate
            # OUT/bag` and every reader count what was recovered; the truncated file stays beside
            truncated = _free_name(bag.with_name(bag.name + ".truncated"))
            bag.rename(truncated)
            recovered.rename(bag)
            summary["bag_recovered_from_truncated_file"] = str(bag)
            summary["bag_truncated"] = str(truncated)
        except Exception as exc:  # noqa: BLE001
            summary["bag_error"] = f"unreadable: {exc}"
            return summary
    if not bag.exists():
        summary["bag_error"] = "no recording"
        return summary
    if not mission.teams:
        _evaluate_team(mission, bag, code, summary)
        summary["durations"]["sim_s"] = summary.get("sim_time_s")
        return summary
    # several teams: one section per team (its namespace's topics), the shared figures at the top
    summary["teams"] = {}
    for view in mission.team_views():
        section: dict[str, Any] = {"namespace": view.namespace, "frame_prefix": view.frame_prefix,
                                   "localizer_method": view.localizer.method}
        _evaluate_team(view, bag, code, section, view.namespace)
        summary["teams"][view.team] = section
        if section.get("sim_time_s") is not None:
            summary["sim_time_s"] = max(summary.get("sim_time_s") or 0.0, section["sim_time_s"])
    summary["durations"]["sim_s"] = summary.get("sim_time_s")
    return summary


def _evaluate_team(view: Mission, bag: Path, code: int, summary: dict[str, Any], namespace: str = "/") -> None:
    """One team's evaluation (and planning figures) into ``summary`` (errors as ``*_error`` keys)."""
    try:
        from marsupial.evaluation import evaluate, localizer_noise

        result = evaluate(bag, physical_params(), localizer_noise(view.localizer), in_loop_method=view.localizer.method,
                          settle_time=view.settle_time, namespace=namespace)
        summary.update(result)
    except Exception as exc:  # noqa: BLE001 - a summary with the error beats no summary
        log.exception("evaluation failed")
        summary["evaluation_error"] = f"{type(exc).__name__}: {exc}"
    for topic, d in (summary.get("drops") or {}).items() if code != 0 else ():
        if isinstance(d, dict) and isinstance(d.get("published"), int) and d.get("recorded", 0) > d["published"]:
            # the sim's last published-count diagnostic predates its last messages (an abnormal
            # stop): the recorded count is the better lower bound
            d["published_at_least"] = d["recorded"]
            d["published_count_is_stale"] = True
    if not view.planned:
        return
    try:
        from marsupial.planning_eval import planning_summary

        summary["planning"] = planning_summary(bag, view, namespace)
    except Exception as exc:  # noqa: BLE001 - a summary with the error beats no summary
        log.exception("planning evaluation failed")
        summary["planning_error"] = f"{type(exc).__name__}: {exc}"


def _free_name(path: Path) -> Path:
    """``path``, or ``path.1``, ``path.2``... whichever does not exist yet."""
    candidate, i = path, 0
    while candidate.exists():
        i += 1
        candidate = path.with_name(f"{path.name}.{i}")
    return candidate


def default_out_dir(mission: Mission, root: Path | str = "missions_out") -> Path:
    """``<root>/<safe name>-<UTC time>`` (root: ``missions_out`` in the current folder). The
    mission's name is made one safe path component (:func:`marsupial.mission.safe_folder_name`),
    so the folder is always under ``root``."""
    from marsupial.mission import safe_folder_name

    stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime())
    return Path(root) / f"{safe_folder_name(mission.name)}-{stamp}"


__all__ = ["MissionFailed", "RunOptions", "RunResult", "default_out_dir", "node_commands", "run_mission",
           "physical_params"]
