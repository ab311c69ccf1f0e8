"""ROS 2 node ``sim_bridge``: steps the PyBullet world and speaks the project's topics.

The node owns the simulation loop: it steps :class:`marsupial_sim.simulation.MarsupialSim` at
``speed`` times the wall clock (``speed`` <= 0 or very large: as fast as the machine allows),
publishes ``/clock`` every step and the sensors and ground truth at ``sensor_rate``, and applies
the latest commands before each step. Sim time starts at 0; every message is stamped with it.

Topic names are relative (``tether/state``): ``--ros-args -r __ns:=/team1`` moves all of them;
``/clock`` and ``/diagnostics`` stay global. ``frame_prefix`` prefixes the frame ids the bridge
stamps for the team (``team1/reel`` on ``tether/state``, ``team1/uav`` on ``uav/imu``); ground truth
and the tether chain are in the shared ``map``. Every parameter has a descriptor (units, range,
read-only: the sim is built once) and a bad value is one line and exit 2, never a traceback.

Several teams: ``teams_file`` names a YAML file (``{teams: [{name, start, reel_mount, uav_start,
tether_initial_length, reel_tension_gain}, ...]}``, :func:`marsupial_sim.bridge_loop.parse_bridge_teams`;
the launcher writes it) and the world holds one team per item. Team ``team1``'s topics are the
names below under ``team1/`` (``team1/tether/state``, ``team1/uav/cmd``, ``team1/sim/ground_truth/uav``,
...), its frames ``team1/reel``, ``team1/uav``, ``team1/odom`` (its odometry origin: the team's own
start pose); ``map``, ``/clock`` and ``/diagnostics`` are shared, with one status per team
(``team1/sim_bridge: simulation``, its own published counts and output health). Without a teams
file there is one unnamed team and everything is as described below.

Publishes (system default QoS: reliable, depth 10, so any subscriber connects (REP-2003)):
  ``/clock`` (rosgraph_msgs/Clock, reliable depth 10), ``/tether/state`` (sensor_msgs/JointState:
  ``tether_length`` [m], ``tether_elevation`` [rad], ``tether_azimuth`` [rad] in the reel frame;
  ``effort[0]`` = reel tension [N]), ``/uav/imu`` (sensor_msgs/Imu: orientation of the UAV body
  *relative to the reel frame*, as the sim's tether sensor head reports it -- run the localizer
  with ``imu_reference:=reel``; angular velocity in the body frame), ``/ugv/wheel_states``
  (sensor_msgs/JointState ``left_wheel``/``right_wheel`` encoder angles [rad]),
  ``/sim/ground_truth/{ugv,reel,uav,tether_end}`` (geometry_msgs/PoseStamped in ``map``:
  carrier ``base_link``, reel exit, UAV body, tether attachment point on the UAV -- the point the
  tether localizer estimates; evaluation only), ``/sim/tether`` (nav_msgs/Path in ``map``: the
  tether's chain nodes, reel first, at ``tether_shape_rate`` [Hz] (5); for viewers),
  ``/diagnostics`` (reliable; real-time factor, step count, per-topic published counts as
  ``published./topic`` keys).
Subscribes (reliable, depth 10):
  ``/ugv/wheel_cmd`` (sensor_msgs/JointState ``velocity`` [rad/s] of ``left_wheel``/``right_wheel``,
  from the ugv_carrier node) when ``ugv_input`` = ``wheel_cmd`` (default), or ``/ugv/cmd_vel``
  (geometry_msgs/Twist) when ``ugv_input`` = ``cmd_vel`` (no carrier node). A command older than
  ``cmd_timeout`` [s sim] stops the UGV.
  ``/tether/length_cmd`` (std_msgs/Float64 [m]: length mode), ``/tether/tension_cmd``
  (std_msgs/Float64 [N]: constant-tension mode).
  ``/uav/cmd`` (geometry_msgs/PoseStamped position set point; ``header.frame_id`` ``map`` (or
  empty) or ``odom``, where ``odom`` is the frame the carrier's odometry starts in: the carrier's
  start pose in ``map``; any other frame is rejected with a warning).
  ``/sim/pause`` (std_msgs/Bool, reliable transient local): True holds the sim (``/clock`` keeps
  being published at the held time), False runs it. Parameter ``start_paused`` (false).

Parameters: ``world`` (name or path), ``seed``, ``physics_rate`` [Hz] (240), ``control_rate`` [Hz]
(the sim's default, 60: one step), ``sensor_rate`` [Hz] (0, the default: half the control rate), ``speed`` (1.0), ``gui`` (false), ``duration`` [s sim]
(0 = run until stopped; otherwise the node exits 0 at that time), ``pause_at`` [s sim] (0 = never;
otherwise the sim pauses itself at that time, as after a ``/sim/pause`` True), ``noise_length`` [m],
``noise_angle`` [rad], ``noise_tension`` [N], ``noise_attitude`` [rad] (defaults: the sim's),
``wind_mean`` [m/s] (3 numbers), ``wind_turbulence`` [m/s], ``reel_mount`` (xyz [m] + rpy [rad]),
``uav_start`` (3 numbers: start offset from the reel, reel frame [m]),
``tether_initial_length`` [m] (0 = the sim's default, 1.15 x the start distance), ``ugv_input``,
``cmd_timeout`` [s] (0.5), ``start_paused``, ``pre_roll_tension`` [N] (0; > 0: a length-mode reel winches
at this tension during the pre-roll and then holds the settled length), ``pre_roll`` [s sim] (0: the sim runs this long
before its clock starts, the UAV holding its start, so the tether is at rest at t = 0),
``reel_tension_gain`` [m/s/N] (the sim's 0.2: the
constant-tension winch's pay-out speed per newton above the set point; it reels in at
``gain x set point`` at most when the tether goes slack), ``tether_shape_rate`` [Hz] (5),
``frame_prefix`` (""), ``health_warn_age`` / ``health_error_age`` [s sim] (1, 3: no sensor output
for that long while running -> WARN / ERROR in ``/diagnostics``; a paused sim is never late).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import replace

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Path as PathMsg
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.time import Time
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Bool, Float64

from marsupial_core import frames, validate
from marsupial_core.tether import TETHER_FRAME, TetherReading
from marsupial_core.transforms import quat_to_matrix
from marsupial_ros import diagnostics
from marsupial_ros import params as rp
from marsupial_ros.health import OutputHealth
from marsupial_ros.qos import LATCHED, RELIABLE, SENSOR_PUB
from marsupial_ros.messages import pose_stamped, tether_state_msg
from marsupial_ros.node_main import run_node
from marsupial_sim.bridge_loop import BridgeLoop, BridgeTeam, parse_bridge_teams
from marsupial_sim.config import GustConfig, ReelConfig, SimConfig, TeamConfig, UavConfig

SENSOR_QOS = SENSOR_PUB
_BASE = SimConfig()
#: the bridge's parameters (all read-only: the sim is built once); units in the descriptions
PARAMS: tuple[rp.Spec, ...] = (
    rp.Spec("world", _BASE.world, "world: built-in name or YAML path"),
    rp.Spec("seed", int(_BASE.seed), "seed of every noise source", low=0, high=2**32 - 1),
    rp.Spec("physics_rate", float(_BASE.physics_hz), "physics step rate [Hz]", low=1.0, high=100000.0),
    rp.Spec("control_rate", float(_BASE.control_hz), "control rate, one sim step [Hz] (divides physics_rate)",
            low=1.0, high=10000.0),
    rp.Spec("sensor_rate", 0.0, "sensor publication rate [Hz] (divides control_rate); 0 = half the control rate",
            low=0.0, high=10000.0),
    rp.Spec("speed", 1.0, "sim time per wall time [-]; 0 = as fast as possible", low=0.0, high=1e6),
    rp.Spec("gui", False, "open the PyBullet GUI"),
    rp.Spec("duration", 0.0, "the node exits 0 at this sim time [s]; 0 = run until stopped", low=0.0, high=1e7),
    rp.Spec("pause_at", 0.0, "the sim pauses itself at this sim time [s]; 0 = never", low=0.0, high=1e7),
    rp.Spec("noise_length", _BASE.noise.reel_encoder_noise_m, "reel encoder noise std [m]", low=0.0, high=10.0),
    rp.Spec("noise_angle", _BASE.noise.angle_noise_rad, "tether angle noise std [rad]", low=0.0, high=math.pi),
    rp.Spec("noise_tension", _BASE.noise.tension_noise_n, "reel tension noise std [N]", low=0.0, high=1000.0),
    rp.Spec("noise_attitude", _BASE.noise.imu_attitude_noise_rad, "IMU attitude noise std [rad]", low=0.0,
            high=math.pi),
    rp.Spec("wind_mean", [0.0, 0.0, 0.0], "mean wind in map [m/s]", low=-100.0, high=100.0, lengths=(3,)),
    rp.Spec("wind_turbulence", 0.0, "wind turbulence std [m/s]", low=0.0, high=100.0),
    rp.Spec("reel_mount", [*frames.DEFAULT_REEL_MOUNT_XYZ, *frames.DEFAULT_REEL_MOUNT_RPY],
            "base_link -> reel: xyz [m] or xyz + rpy [rad]", low=-100.0, high=100.0, lengths=(3, 6)),
    rp.Spec("reel_tension_gain", ReelConfig().tension_gain_m_s_per_n,
            "constant-tension winch pay-out speed per newton [m/s/N]", low=0.0, high=100.0, low_open=True),
    rp.Spec("uav_start", [float(v) for v in UavConfig().start_offset_reel_m],
            "UAV start offset from the reel, reel frame [m]", low=-1000.0, high=1000.0, lengths=(3,)),
    rp.Spec("tether_initial_length", 0.0, "initial paid-out length [m]; 0 = 1.15 x the start distance",
            low=0.0, high=10000.0),
    rp.Spec("ugv_input", "wheel_cmd", "UGV command topic: wheel_cmd (carrier node) or cmd_vel",
            choices=("wheel_cmd", "cmd_vel")),
    rp.Spec("cmd_timeout", 0.5, "a UGV command older than this stops the UGV [s sim]", low=0.0, high=60.0,
            low_open=True),
    rp.Spec("start_paused", False, "start paused (sim/pause False runs it)"),
    rp.Spec("pre_roll", 0.0, "sim time run before the clock starts, the UAV holding its start, so "
            "the tether is at rest at t = 0 [s]", low=0.0, high=60.0),
    rp.Spec("pre_roll_tension", 0.0, "a length-mode reel winches at this tension during the pre-roll, then "
            "holds the settled length [N]; 0 = it holds its initial length", low=0.0, high=100.0),
    rp.Spec("tether_shape_rate", 5.0, "rate of sim/tether [Hz]", low=0.0, high=10000.0, low_open=True),
    rp.Spec("teams_file", "", "YAML with the team list (several teams; see parse_bridge_teams); \"\" = one team"),
    rp.FRAME_PREFIX,
    *rp.health_specs(warn_age=1.0, error_age=3.0),
)
#: ground-truth topics ``/sim/ground_truth/<key>``
GROUND_TRUTH_KEYS = ("ugv", "reel", "uav", "tether_end")


def build_config(get, teams: list[BridgeTeam] | None = None) -> SimConfig:
    """A :class:`SimConfig` from parameter values (``get(name, default)``) and, for several teams,
    the team list (each team's own start, reel mount, UAV start, initial length and winch gain over
    the parameters); ValueError names the field (the shared validators of
    :mod:`marsupial_core.validate`)."""
    base = SimConfig()
    n = base.noise

    def noise_value(param: str, name: str) -> float:
        return validate.number(get(param, getattr(n, name)), f"noise parameter {param} ({name})", nonneg=True,
                               error=ValueError)

    noise = replace(n, reel_encoder_noise_m=noise_value("noise_length", "reel_encoder_noise_m"),
                    angle_noise_rad=noise_value("noise_angle", "angle_noise_rad"),
                    tension_noise_n=noise_value("noise_tension", "tension_noise_n"),
                    imu_attitude_noise_rad=noise_value("noise_attitude", "imu_attitude_noise_rad"))
    wind = validate.vector(list(get("wind_mean", [0.0, 0.0, 0.0])), "parameter wind_mean [m/s]", 3, error=ValueError)
    turb = validate.number(get("wind_turbulence", 0.0), "parameter wind_turbulence [m/s]", nonneg=True,
                           error=ValueError)
    gusts = replace(GustConfig(), enabled=any(wind) or turb > 0, mean_wind_m_s=tuple(wind),
                    turbulence_std_m_s=turb)
    mount = list(get("reel_mount", [*frames.DEFAULT_REEL_MOUNT_XYZ, *frames.DEFAULT_REEL_MOUNT_RPY]))
    if len(mount) not in (3, 6):
        raise ValueError("parameter reel_mount: expected xyz [m] or xyz + rpy [rad] (3 or 6 numbers)")
    mount = validate.vector(mount, "parameter reel_mount", len(mount), error=ValueError)
    gain = validate.number(get("reel_tension_gain", ReelConfig().tension_gain_m_s_per_n),
                           "parameter reel_tension_gain [m/s/N]", positive=True, error=ValueError)
    reel = replace(ReelConfig(), mount_xyz_m=tuple(mount[:3]),
                   mount_rpy_rad=tuple(mount[3:6]) if len(mount) == 6 else (0.0, 0.0, 0.0),
                   tension_gain_m_s_per_n=gain)
    start = validate.vector(list(get("uav_start", list(UavConfig().start_offset_reel_m))), "parameter uav_start [m]",
                            3, error=ValueError)
    uav = replace(UavConfig(), start_offset_reel_m=tuple(start))
    initial = float(get("tether_initial_length", 0.0))
    tether = replace(base.tether, initial_length_m=initial if initial > 0 else None)
    cfg = replace(base, tether=tether, world=str(get("world", base.world)), seed=int(get("seed", base.seed)),
                  physics_hz=float(get("physics_rate", base.physics_hz)),
                  control_hz=float(get("control_rate", base.control_hz)),
                  noise=noise, gusts=gusts, reel=reel, uav=uav)
    if teams:
        cfg = replace(cfg, teams=[_team_config(cfg, t) for t in teams])
    cfg.validate()
    return cfg


def _team_config(cfg: SimConfig, t: BridgeTeam) -> TeamConfig:
    """A sim team from a bridge team: every field it leaves out is the bridge's parameter."""
    reel = cfg.reel
    if t.reel_mount is not None:
        reel = replace(reel, mount_xyz_m=tuple(t.reel_mount[:3]),
                       mount_rpy_rad=tuple(t.reel_mount[3:6]) if len(t.reel_mount) == 6 else (0.0, 0.0, 0.0))
    if t.reel_tension_gain is not None:
        reel = replace(reel, tension_gain_m_s_per_n=float(t.reel_tension_gain))
    uav = cfg.uav if t.uav_start is None else replace(cfg.uav, start_offset_reel_m=tuple(t.uav_start))
    tether = cfg.tether
    if t.tether_initial_length:
        tether = replace(tether, initial_length_m=float(t.tether_initial_length))
    return TeamConfig(name=t.name, start=t.start, tether=tether, reel=reel, uav=uav)


def read_teams_file(path: str) -> list[BridgeTeam]:
    """The team list of ``path`` (:func:`parse_bridge_teams`); ValueError naming the file."""
    from marsupial_core.validate import load_yaml

    try:
        text = open(path, "rb").read()
    except OSError as exc:
        raise ValueError(f"parameter teams_file: cannot read {path!r}: {exc.strerror or exc}") from None
    return parse_bridge_teams(load_yaml(text, path, error=ValueError), f"teams_file {path}")


def wheel_speeds_to_twist(left: float, right: float, radius: float, track: float) -> tuple[float, float]:
    """Wheel angular speeds [rad/s] -> (forward speed [m/s], yaw rate [rad/s]) of a diff drive."""
    return 0.5 * radius * (left + right), radius * (right - left) / track


class _TeamIO:
    """One team's side of the bridge: its topics (``<name>/...``; the root names for the unnamed
    team), frame prefix, odometry origin (the team's start pose), output health and rejected
    commands. ``index`` is the team's place in ``sim.teams``."""

    def __init__(self, node: "SimBridge", team, index: int, decl: dict) -> None:
        self.team, self.index = team, index
        ns = f"{team.name}/" if team.name else ""
        self.ns = ns
        self.prefix = frames.normalize_prefix(node.prefix + team.name) if team.name else node.prefix
        #: the team's namespace (for the diagnostics status name): the node's, then the team's
        base = node.get_namespace().rstrip("/")
        self.namespace = f"{base}/{team.name}" if team.name else (node.get_namespace() or "/")
        # odom frame = the carrier's start pose (where its odometry starts at zero)
        self.odom_origin = frames.odom_in_map(team.start)
        self.pub_tether = node.create_publisher(JointState, f"{ns}tether/state", SENSOR_QOS)
        self.pub_imu = node.create_publisher(Imu, f"{ns}uav/imu", SENSOR_QOS)
        self.pub_wheels = node.create_publisher(JointState, f"{ns}ugv/wheel_states", SENSOR_QOS)
        self.pub_gt = {k: node.create_publisher(PoseStamped, f"{ns}sim/ground_truth/{k}", SENSOR_QOS)
                       for k in GROUND_TRUTH_KEYS}
        self.pub_tether_shape = node.create_publisher(PathMsg, f"{ns}sim/tether", SENSOR_QOS)
        self.topics = [p.topic_name for p in (self.pub_tether, self.pub_imu, self.pub_wheels,
                                              *self.pub_gt.values(), self.pub_tether_shape)]
        self.health = OutputHealth(f"{ns}tether/state", rp.thresholds_of(decl), start=0.0)
        self.rejected_cmds = 0
        if node.ugv_input == "wheel_cmd":
            node.create_subscription(JointState, f"{ns}ugv/wheel_cmd", lambda m: node.on_wheel_cmd(m, self),
                                     RELIABLE)
        else:
            node.create_subscription(Twist, f"{ns}ugv/cmd_vel", lambda m: node.on_cmd_vel(m, self), RELIABLE)
        node.create_subscription(Float64, f"{ns}tether/length_cmd",
                                 lambda m: team.set_reel_length_cmd(float(m.data)), RELIABLE)
        node.create_subscription(Float64, f"{ns}tether/tension_cmd",
                                 lambda m: team.set_reel_tension_cmd(float(m.data)), RELIABLE)
        node.create_subscription(PoseStamped, f"{ns}uav/cmd", lambda m: node.on_uav_cmd(m, self), RELIABLE)


class SimBridge(Node):
    """The simulation loop on ROS (see the module docstring). Builds the PyBullet world on
    construction (pybullet is imported then, not with this module)."""

    def __init__(self, **kwargs) -> None:
        # the bridge IS the clock: it never runs on sim time itself
        super().__init__("sim_bridge", **kwargs)
        decl = rp.declare(self, PARAMS)
        self.prefix = frames.normalize_prefix(decl["frame_prefix"])

        def get(name, default):
            return decl[name]

        teams_file = str(get("teams_file", ""))
        teams = read_teams_file(teams_file) if teams_file else None
        self.cfg = build_config(get, teams)
        speed = float(get("speed", 1.0))
        self.sensor_rate = float(get("sensor_rate", 0.0)) or self.cfg.control_hz / 2.0
        duration = float(get("duration", 0.0))
        pause_at = float(get("pause_at", 0.0))
        cmd_timeout = float(get("cmd_timeout", 0.5))
        self.ugv_input = str(get("ugv_input", "wheel_cmd"))
        gui = bool(get("gui", False))
        paused = bool(get("start_paused", False))
        if self.ugv_input not in ("wheel_cmd", "cmd_vel"):
            raise ValueError(f"parameter ugv_input: expected 'wheel_cmd' or 'cmd_vel', got {self.ugv_input!r}")
        if not (self.sensor_rate > 0):
            raise ValueError("parameter sensor_rate must be > 0 [Hz]")
        ratio = self.cfg.control_hz / self.sensor_rate
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(f"parameter sensor_rate: {self.sensor_rate} Hz must divide control_rate "
                             f"{self.cfg.control_hz} Hz")
        shape_every = max(1, int(round(self.cfg.control_hz / float(get("tether_shape_rate", 5.0)))))

        from marsupial_sim.client import connect
        from marsupial_sim.simulation import MarsupialSim
        try:
            self.client = connect(gui)
        except ValueError as exc:
            raise ValueError(f"parameter {exc}") from None
        self.sim = MarsupialSim(self.client, self.cfg)
        self.sim.pre_roll(float(get("pre_roll", 0.0)), float(get("pre_roll_tension", 0.0)))
        if gui and speed <= 0:
            speed = 1.0
        self.loop = BridgeLoop(sensor_every=int(round(ratio)), shape_every=shape_every,
                               diag_every=max(1, int(round(self.cfg.control_hz))), speed=speed,
                               duration=duration, pause_at=pause_at, cmd_timeout=cmd_timeout, paused=paused)

        self.pub_clock = self.create_publisher(Clock, "/clock", RELIABLE)
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", RELIABLE)
        self.counts: dict[str, int] = {}
        self.io = [_TeamIO(self, team, i, decl) for i, team in enumerate(self.sim.teams)]
        # the single-team names of before (tests and tools read them)
        first = self.io[0]
        self.odom_origin = first.odom_origin
        self.pub_tether, self.pub_imu, self.pub_wheels = first.pub_tether, first.pub_imu, first.pub_wheels
        self.pub_gt, self.pub_tether_shape, self.sensor_health = first.pub_gt, first.pub_tether_shape, first.health
        self.create_subscription(Bool, "sim/pause", self.on_pause, LATCHED)
        names = ", ".join(t.name for t in self.sim.teams if t.name)
        self.get_logger().info(
            f"world {self.cfg.world}, {self.cfg.control_hz:g} Hz steps, sensors {self.sensor_rate:g} Hz, "
            f"speed {'max' if speed <= 0 else speed}, ugv input {self.ugv_input}"
            + (f", teams {names}" if names else "") + (", paused" if paused else ""))

    @property
    def paused(self) -> bool:
        return self.loop.paused

    @property
    def rejected_cmds(self) -> int:
        """Rejected commands of every team."""
        return sum(io.rejected_cmds for io in self.io)

    # ------------------------------------------------------------------ commands
    def on_wheel_cmd(self, msg, io: _TeamIO | None = None) -> None:
        io = io or self.io[0]
        try:
            il, ir = list(msg.name).index("left_wheel"), list(msg.name).index("right_wheel")
            left, right = float(msg.velocity[il]), float(msg.velocity[ir])
        except (ValueError, IndexError):
            io.rejected_cmds += 1
            self.get_logger().warning(f"{io.ns}ugv/wheel_cmd needs velocity for left_wheel and right_wheel",
                                      throttle_duration_sec=5.0)
            return
        u = io.team.config.ugv
        v, w = wheel_speeds_to_twist(left, right, u.wheel_radius_m, u.track_width_m)
        io.team.set_ugv_cmd(v, w)
        self.loop.on_ugv_cmd(self.sim.time, io.index)

    def on_cmd_vel(self, msg, io: _TeamIO | None = None) -> None:
        io = io or self.io[0]
        io.team.set_ugv_cmd(float(msg.linear.x), float(msg.angular.z))
        self.loop.on_ugv_cmd(self.sim.time, io.index)

    def on_length_cmd(self, msg) -> None:
        self.sim.set_reel_length_cmd(float(msg.data))

    def on_tension_cmd(self, msg) -> None:
        self.sim.set_reel_tension_cmd(float(msg.data))

    def on_uav_cmd(self, msg, io: _TeamIO | None = None) -> None:
        io = io or self.io[0]
        p = msg.pose.position
        pos = np.array([p.x, p.y, p.z], dtype=float)
        frame = frames.unprefixed(msg.header.frame_id or frames.MAP, io.prefix)
        if frame == frames.ODOM:
            t0, q0 = io.odom_origin
            pos = t0 + quat_to_matrix(q0) @ pos
        elif frame != frames.MAP:
            io.rejected_cmds += 1
            self.get_logger().warning(f"{io.ns}uav/cmd in frame {msg.header.frame_id!r} rejected: use map or "
                                      f"{frames.prefixed(frames.ODOM, io.prefix)}", throttle_duration_sec=5.0)
            return
        io.team.set_uav_setpoint(pos)

    def on_pause(self, msg) -> None:
        if bool(msg.data) != self.loop.paused:
            self.loop.paused = bool(msg.data)
            self.get_logger().info("paused" if self.loop.paused else "running")
            if self.loop.paused:  # final counts for whoever records the run
                self.publish_diagnostics(0.0)

    # ------------------------------------------------------------------ outputs
    def _stamp(self):
        return Time(nanoseconds=int(round(self.sim.time * 1e9))).to_msg()

    def _pub(self, pub, topic: str, msg) -> None:
        """Publish and count under the resolved name (``/team1/tether/state`` in a namespace;
        ``topic`` is the name in the root namespace, for the reader)."""
        pub.publish(msg)
        name = pub.topic_name
        self.counts[name] = self.counts.get(name, 0) + 1

    def publish_clock(self) -> None:
        self._pub(self.pub_clock, "/clock", Clock(clock=self._stamp()))

    def publish_sensors(self) -> None:
        stamp = self._stamp()
        for io in self.io:
            self._publish_team_sensors(io, stamp)

    def _publish_team_sensors(self, io: _TeamIO, stamp) -> None:
        s = io.team.read_sensors()
        cfg = io.team.config
        reading = TetherReading(s.tether_length, s.tether_elevation, s.tether_azimuth, s.tension)
        self._pub(io.pub_tether, "/tether/state",
                  tether_state_msg(reading, stamp, frames.prefixed(TETHER_FRAME, io.prefix)))
        io.health.published(self.sim.time)
        imu = Imu()
        imu.header.stamp = stamp
        imu.header.frame_id = frames.prefixed(frames.UAV, io.prefix)
        (imu.orientation.x, imu.orientation.y, imu.orientation.z, imu.orientation.w) = s.imu_orientation
        (imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z) = s.imu_angular_velocity
        var_a = cfg.noise.imu_attitude_noise_rad ** 2
        imu.orientation_covariance = [var_a, 0.0, 0.0, 0.0, var_a, 0.0, 0.0, 0.0, var_a]
        var_g = cfg.noise.gyro_noise_rad_s ** 2
        imu.angular_velocity_covariance = [var_g, 0.0, 0.0, 0.0, var_g, 0.0, 0.0, 0.0, var_g]
        imu.linear_acceleration_covariance = [-1.0] + [0.0] * 8  # not provided
        self._pub(io.pub_imu, "/uav/imu", imu)
        wh = JointState()
        wh.header.stamp = stamp
        wh.name = ["left_wheel", "right_wheel"]
        wh.position = [s.wheel_left_angle, s.wheel_right_angle]
        self._pub(io.pub_wheels, "/ugv/wheel_states", wh)
        gt = io.team.ground_truth()
        # the tether attachment point on the UAV: the point the localizer estimates
        attach = np.array(gt.reel_position) + quat_to_matrix(np.array(gt.reel_orientation)) @ \
            np.array(gt.uav_position_reel)
        for key, (pos, orn) in (("ugv", (gt.ugv_position, gt.ugv_orientation)),
                                ("reel", (gt.reel_position, gt.reel_orientation)),
                                ("uav", (gt.uav_position, gt.uav_orientation)),
                                ("tether_end", (tuple(attach), gt.uav_orientation))):
            self._pub(io.pub_gt[key], f"/sim/ground_truth/{key}", pose_stamped(pos, frames.MAP, stamp, orn))

    def publish_tether_shape(self) -> None:
        for io in self.io:
            path = PathMsg()
            path.header.stamp = self._stamp()
            path.header.frame_id = frames.MAP
            for pt in io.team.tether_points():
                path.poses.append(pose_stamped(pt, frames.MAP, path.header.stamp))
            self._pub(io.pub_tether_shape, "/sim/tether", path)

    def publish_diagnostics(self, rtf: float) -> None:
        """One status per team (``sim_bridge: simulation``, ``team1/sim_bridge: simulation``):
        the shared clock's figures, the team's reel, rejected commands and published counts."""
        statuses = []
        for io in self.io:
            values = {"sim_time": f"{self.sim.time:.3f}", "real_time_factor": f"{rtf:.3f}",
                      "reel_mode": io.team.reel_mode, "reel_length": f"{io.team.reel_length:.3f}",
                      "rejected_commands": io.rejected_cmds}
            mine = set(io.topics) | {self.pub_clock.topic_name}
            values.update({f"published.{k}": v for k, v in sorted(self.counts.items())
                           if len(self.io) == 1 or k in mine})
            # sim time: a paused sim is never late
            level, why, out = io.health.evaluate(self.sim.time, expected=not self.loop.paused)
            values.update({f"output.{k}": v for k, v in out.items()})
            message = "paused" if self.loop.paused else f"running x{rtf:.2f}" + (f"; {why}" if why else "")
            statuses.append(diagnostics.status(diagnostics.qualified("sim_bridge: simulation", io.namespace),
                                               level, message, values, hardware_id="pybullet"))
        self.pub_diag.publish(diagnostics.diagnostic_array(self._stamp(), *statuses))

    # ------------------------------------------------------------------ loop
    def run(self, stop=lambda: False) -> int:
        """Step the sim until ``duration`` (exit code 0), rclpy shuts down or ``stop()``."""
        executor = SingleThreadedExecutor()
        executor.add_node(self)
        try:
            period = self.sim.control_period
            loop = self.loop
            loop.start_run(time.monotonic(), self.sim.time)
            self.publish_clock()
            while rclpy.ok() and not stop():
                executor.spin_once(timeout_sec=0.0)
                if loop.paused:
                    self.publish_clock()
                    executor.spin_once(timeout_sec=0.05)
                    loop.start(time.monotonic(), self.sim.time)
                    continue
                for io in self.io:
                    if loop.ugv_cmd_timed_out(self.sim.time, io.index):
                        io.team.set_ugv_cmd(0.0, 0.0)  # command timeout: stop the carrier
                self.sim.step()
                due = loop.after_step(self.sim.time, time.monotonic())
                self.publish_clock()
                if due.sensors:
                    self.publish_sensors()
                if due.shape:
                    self.publish_tether_shape()
                if due.rtf is not None:
                    self.publish_diagnostics(due.rtf)
                if due.pause:
                    self.get_logger().info(f"paused at t = {self.sim.time:.3f} s (pause_at)")
                    self.publish_diagnostics(0.0)
                    continue
                if due.finished:
                    self.publish_diagnostics(0.0)
                    self.get_logger().info(f"duration {loop.duration} s reached")
                    return 0
                deadline = loop.wall_deadline(self.sim.time)
                while deadline is not None and rclpy.ok():
                    remaining = deadline - time.monotonic()
                    if remaining <= 0:
                        break
                    executor.spin_once(timeout_sec=min(remaining, period))
            return 0
        finally:
            executor.remove_node(self)
            executor.shutdown()

    def close(self) -> None:
        self.sim.close()


def main(args: list[str] | None = None) -> int:
    """Console script ``marsupial-sim-bridge``."""
    return run_node(SimBridge, args, prog="marsupial-sim-bridge", loop=lambda node, stop: node.run(stop))


if __name__ == "__main__":
    sys.exit(main())
