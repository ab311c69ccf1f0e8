"""Every parameter of the simulation, with units and defaults (pure Python, no pybullet).

Frames: ``map`` is the world (z up). The UGV base frame is the Husky's ``base_footprint`` (on the
ground under the chassis centre, x forward, y left, z up); the sim calls it ``base_link``. The
``reel`` frame is the UGV base frame moved by :attr:`ReelConfig.mount_xyz_m` /
:attr:`ReelConfig.mount_rpy_rad`; its origin is the tether exit point.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace

from marsupial_core import validate

#: PyBullet's shared-memory state holds at most 128 position coordinates per body
#: (MAX_DEGREE_OF_FREEDOM). Each tether segment's spherical joint uses 4 (a quaternion), the
#: floating base 7, and the UAV hangs on one more spherical joint: at most 29 segments.
MAX_TETHER_SEGMENTS = 29


#: Scalar settings that may be negative (everything else numeric must be >= 0).
_SIGNED_FIELDS = frozenset({"uav.start_yaw_rad", "noise.elevation_bias_rad", "noise.azimuth_bias_rad"})


@dataclass
class TetherConfig:
    """The tether: a chain of rigid segments of equal length (see :mod:`marsupial_sim.tether`).

    Attributes:
        linear_density_kg_m: mass per length [kg/m] (Fotokite-like 0.0061).
        diameter_m: tether diameter [m]; collision spheres at the nodes have this diameter.
        segment_length_m: target segment length [m]; the chain has
            ``round(length / segment_length_m)`` segments (``min_segments`` .. 29), each exactly
            ``length / count`` long. Much shorter segments make a taut tether's fastest mode
            too fast for the physics step (see :mod:`marsupial_sim.tether`).
        min_segments: fewest segments [-].
        min_length_m: shortest paid-out length the reel allows [m].
        max_length_m: longest paid-out length the reel allows (spool capacity) [m].
        initial_length_m: paid-out length at start [m]; None: 1.15 x reel-UAV distance.
        drag_per_s: velocity damping of the chain, a stand-in for air drag [1/s]
            (acts on velocity only, so it does not change any static shape).
        rebuild_step_m: the chain is rebuilt with a new segment length whenever the reel's
            paid-out length has moved this far from the built length [m].
        collide_with_ugv: whether the tether collides with the UGV's own links (default off: the
            spool sits on the UGV and the cable would jam against the chassis geometry).
        lateral_friction: friction coefficient of the tether against the world [-].
    """

    linear_density_kg_m: float = 0.0061
    diameter_m: float = 0.004
    segment_length_m: float = 0.25
    min_segments: int = 4
    min_length_m: float = 0.3
    max_length_m: float = 6.0
    initial_length_m: float | None = None
    drag_per_s: float = 0.3
    rebuild_step_m: float = 0.001
    collide_with_ugv: bool = False
    lateral_friction: float = 0.5


@dataclass
class ReelConfig:
    """The winch on the UGV.

    Attributes:
        mount_xyz_m: tether exit point in the UGV base frame [m] (default: 0.45 m above the ground,
            over the chassis centre; the Husky's top plate is at about 0.39 m).
        mount_rpy_rad: orientation of the reel frame in the UGV base frame (roll, pitch, yaw) [rad].
        max_speed_m_s: fastest pay-out / reel-in speed [m/s].
        tension_gain_m_s_per_n: constant-tension mode admittance: pay-out speed per newton of
            tension above the set point [m/s/N].
        tension_filter_tau_s: time constant of the tension low-pass the winch loop uses [s].
        mode: ``"length"`` or ``"tension"`` at start.
        spool_mass_kg: mass of the spool body welded to the UGV [kg] (also keeps the iterative
            weld stiff against the chain's pull).
        update_hz: the winch's control rate [Hz]: the reel's length moves (and the chain is
            rebuilt to it) once every ``round(control_hz / update_hz)`` control periods, by the
            whole interval's travel. 20 Hz: at full speed the chain is rebuilt every third
            control period instead of every one (a rebuild costs about four plain steps), so
            the sim keeps RTF >= 5 while the reel moves; the tether's built length stays the
            reel's length (within ``rebuild_step_m``) at every instant. ``control_hz``: every
            period, as before this setting existed.
    """

    mount_xyz_m: tuple[float, float, float] = (0.0, 0.0, 0.45)
    mount_rpy_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    max_speed_m_s: float = 0.5
    tension_gain_m_s_per_n: float = 0.2
    tension_filter_tau_s: float = 0.2
    mode: str = "length"
    spool_mass_kg: float = 1.0
    update_hz: float = 20.0


@dataclass
class GroundStationConfig:
    """A ground station in place of the UGV: the reel fixed on the floor, as the paper's Fotokite
    ground station (Xiao et al., SSRR 2018, Fig. 4).

    When enabled there is no Husky: a static base (no collision shape) stands on the floor at the
    world's ``ugv_start`` pose (x, y, yaw) and the reel frame is that pose raised by
    ``exit_height_m``, turned by :attr:`ReelConfig.mount_rpy_rad`
    (:attr:`ReelConfig.mount_xyz_m` is ignored). UGV commands are ignored (logged once), the wheel
    encoders read zero and the "UGV" ground truth is the base's fixed pose. The tether leaves the
    reel at floor height, so whatever of it is not held up lies on the floor: the chain's capsules
    collide with the ground plane with friction :attr:`TetherConfig.lateral_friction` (PyBullet
    multiplies it with the ground's 1.0).

    Attributes:
        enabled: use the ground station instead of the UGV.
        exit_height_m: height of the reel's tether exit above the floor [m]; None (default) = the
            tether's radius, i.e. the tether's centre line at the exit rests on the floor, and the
            floor is the plane ``z = 0`` of the reel frame for the tether's centre line.
    """

    enabled: bool = False
    exit_height_m: float | None = None


@dataclass
class UavConfig:
    """The quadrotor body and rotors (rigid body from ``models/quadrotor.urdf``).

    Attributes:
        mass_kg: total mass [kg] (0.61 kg = 6 N weight, the paper's figure).
        arm_length_m: centre-to-rotor distance [m]; X configuration, rotor 0 front-left,
            1 rear-left, 2 rear-right, 3 front-right.
        max_rotor_thrust_n: thrust limit of one rotor [N].
        rotor_time_constant_s: first-order lag of rotor thrust [s].
        yaw_moment_coeff_m: reaction torque per newton of thrust [N m / N].
        tether_attach_body_m: tether attachment point in the body frame [m].
        drag_area_m2: drag coefficient times frontal area for air drag and gusts [m^2].
        start_offset_reel_m: start position relative to the reel exit, in the reel frame [m].
        start_yaw_rad: start heading in ``map`` [rad].
    """

    mass_kg: float = 0.61
    arm_length_m: float = 0.15
    max_rotor_thrust_n: float = 4.0
    rotor_time_constant_s: float = 0.02
    yaw_moment_coeff_m: float = 0.016
    tether_attach_body_m: tuple[float, float, float] = (0.0, 0.0, -0.05)
    drag_area_m2: float = 0.05
    start_offset_reel_m: tuple[float, float, float] = (1.0, 0.0, 1.2)
    start_yaw_rad: float = 0.0


@dataclass
class ControllerGains:
    """Cascaded position -> attitude controller gains (see :mod:`marsupial_sim.uav_controller`).

    Attributes:
        pos_kp: position gain per axis [1/s^2] (commanded acceleration per metre of error).
        pos_kd: velocity gain per axis [1/s].
        pos_ki: integral gain per axis [1/s^3]; cancels the steady tether pull.
        integral_limit_m_s2: clamp of the integral term's acceleration [m/s^2].
        integral_error_clip_m: the integral only accumulates on axes whose position error is
            below this [m] (a far set point, or a tether holding the UAV back, does not wind it up).
        max_speed_m_s: the position loop asks for at most this speed toward the set point [m/s]
            (on top of the velocity feed-forward), so a set-point jump is flown, not leapt.
        max_tilt_rad: largest commanded tilt of the thrust axis [rad].
        max_accel_m_s2: clamp of the commanded horizontal acceleration [m/s^2].
        att_kp: attitude gain [1/s^2] (angular acceleration per radian of error).
        att_kd: body-rate gain [1/s].
        yaw_kp: yaw gain [1/s^2]; yaw_kd: yaw-rate gain [1/s].
    """

    pos_kp: tuple[float, float, float] = (6.0, 6.0, 8.0)
    pos_kd: tuple[float, float, float] = (4.5, 4.5, 5.0)
    pos_ki: tuple[float, float, float] = (3.0, 3.0, 4.0)
    integral_limit_m_s2: float = 6.0
    integral_error_clip_m: float = 0.5
    max_speed_m_s: float = 1.5
    max_tilt_rad: float = math.radians(35.0)
    max_accel_m_s2: float = 6.0
    att_kp: float = 250.0
    att_kd: float = 30.0
    yaw_kp: float = 30.0
    yaw_kd: float = 10.0


@dataclass
class SensorNoise:
    """Sensor noise figures (all Gaussian, seeded by :attr:`SimConfig.seed`).

    Attributes:
        reel_encoder_resolution_m: length quantum of the reel encoder [m].
        reel_encoder_noise_m: length noise std [m].
        angle_noise_rad: tether elevation / azimuth noise std [rad].
        elevation_bias_rad: constant elevation bias [rad].
        azimuth_bias_rad: constant azimuth bias [rad].
        tension_noise_n: reel tension noise std [N].
        imu_attitude_noise_rad: attitude noise std per axis (small rotation vector) [rad].
        gyro_noise_rad_s: body-rate noise std [rad/s].
        wheel_ticks_per_rev: wheel encoder resolution [ticks/rev].
        wheel_angle_noise_rad: wheel angle noise std [rad] (independent per reading).
        wheel_scale_error_std: per-side scale error drawn once per run (tyre radius mismatch) [-].
        wheel_slip_std_rad_per_rad: random-walk slip per radian turned, std [rad/sqrt(rad)].
    """

    reel_encoder_resolution_m: float = 0.001
    reel_encoder_noise_m: float = 0.001
    angle_noise_rad: float = math.radians(0.3)
    elevation_bias_rad: float = 0.0
    azimuth_bias_rad: float = 0.0
    tension_noise_n: float = 0.02
    imu_attitude_noise_rad: float = math.radians(0.2)
    gyro_noise_rad_s: float = 0.005
    wheel_ticks_per_rev: int = 4096
    wheel_angle_noise_rad: float = 0.001
    wheel_scale_error_std: float = 0.01
    wheel_slip_std_rad_per_rad: float = 0.01


@dataclass
class GustConfig:
    """Wind acting on the UAV (quadratic drag with :attr:`UavConfig.drag_area_m2`).

    Attributes:
        enabled: apply wind at all (air drag on the UAV's own motion is always applied).
        mean_wind_m_s: steady wind in ``map`` [m/s].
        turbulence_std_m_s: std of the Ornstein-Uhlenbeck turbulence per axis [m/s].
        turbulence_time_constant_s: correlation time of the turbulence [s].
        air_density_kg_m3: air density [kg/m^3].
    """

    enabled: bool = False
    mean_wind_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    turbulence_std_m_s: float = 0.5
    turbulence_time_constant_s: float = 1.0
    air_density_kg_m3: float = 1.2


@dataclass
class UgvConfig:
    """The carrier (Husky from ``pybullet_data``) and its wheel commands.

    Attributes:
        wheel_radius_m: wheel radius used to turn commands into wheel speeds [m] (Husky 0.17775).
        track_width_m: track used to turn the angular command into wheel speeds [m] (Husky
            0.5708 between wheel centres); skid steering turns slower than this predicts.
        skid_factor: multiplies the track when turning the angular command into a wheel speed
            difference (skid-steer compensation; 1.875 is the Husky ROS controller's
            ``wheel_separation_multiplier``) [-].
        wheel_lateral_friction_scale: anisotropic friction along the wheel axle relative to
            rolling direction (skid-steer tyres scrub sideways) [-].
        max_wheel_torque_nm: motor torque limit per wheel [N m].
        max_linear_m_s: clamp of the linear command [m/s].
        max_angular_rad_s: clamp of the angular command [rad/s].
        wheel_friction: lateral friction of the wheels [-].
    """

    wheel_radius_m: float = 0.17775
    track_width_m: float = 0.5708
    skid_factor: float = 1.875
    wheel_lateral_friction_scale: float = 1.0
    max_wheel_torque_nm: float = 60.0
    max_linear_m_s: float = 1.0
    max_angular_rad_s: float = 1.5
    wheel_friction: float = 0.8


@dataclass
class TeamConfig:
    """One marsupial team (UGV, reel, tether, UAV) in a world that may hold several.

    Every field left ``None`` takes the :class:`SimConfig`'s own value, so a team only states what
    differs. Teams share the world, the physics settings, the controller gains, the sensor noise
    figures and the gusts' settings; each draws its noise from its own seeded stream.

    Attributes:
        name: the team's name, also its ROS namespace and frame prefix for a bridge (``team1``):
            a letter, then letters, digits or ``_``; unique within the run.
        start: UGV start pose ``(x [m], y [m], yaw [rad])`` in ``map``; None: the world's
            ``ugv_start`` (allowed for the first team only).
        tether, reel, uav, ugv, ground_station: this team's settings; None: the SimConfig's.
    """

    name: str
    start: tuple[float, float, float] | None = None
    tether: TetherConfig | None = None
    reel: ReelConfig | None = None
    uav: UavConfig | None = None
    ugv: UgvConfig | None = None
    ground_station: GroundStationConfig | None = None


@dataclass
class GuiConfig:
    """The PyBullet window (used only with a GUI client).

    Attributes:
        follow_camera: aim the window's camera at the team at every window update.
        follow_team: index of the team to follow; None: the centroid of every team's UGV and UAV.
        camera_distance_m: camera distance from the centroid [m]; None: enough to see the UGV,
            the UAV (and the other teams when following all) with a margin, at least 3 m.
        camera_yaw_deg, camera_pitch_deg: camera heading and pitch [deg] (PyBullet's convention:
            pitch < 0 looks down); a steep pitch looks over walls.
        hide_panes: hide PyBullet's debug panes (``COV_ENABLE_GUI`` off).
        view_hz: at most how often per second of wall time the window's bodies follow the
            physics [Hz] (checked after every control period; the window renders inside its API
            calls, so this bounds the frames the sim waits for).
        shadows: draw shadows (costly with software OpenGL, e.g. under Xvfb).
    """

    follow_camera: bool = True
    follow_team: int | None = None
    camera_distance_m: float | None = None
    camera_yaw_deg: float = 0.0
    camera_pitch_deg: float = -55.0
    hide_panes: bool = True
    view_hz: float = 30.0
    shadows: bool = False


_TEAM_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


@dataclass
class SimConfig:
    """Top-level simulation settings.

    Attributes:
        world: built-in world name (``studio``, ``cluttered``, ``hall``) or a path to a YAML file.
        physics_hz: physics step rate [Hz].
        control_hz: control rate [Hz]: one :meth:`MarsupialSim.step` is one control period;
            must divide ``physics_hz``.
        gravity_m_s2: gravity [m/s^2].
        solver_iterations: PyBullet constraint solver iterations per physics step.
        seed: seeds every noise source (same seed, same run).
        tether, reel, uav, controller, noise, gusts, ugv: sub-configs (see their docs).
        ground_station: the reel fixed on the floor instead of the UGV (off by default; see
            :class:`GroundStationConfig`).
        teams: several teams in the one world (see :class:`TeamConfig`); None (default): one
            team, unnamed, built from the fields above exactly as a single-team sim.
        gui: the PyBullet window's camera and panes (see :class:`GuiConfig`).
        camera_rendering: keep PyBullet's TinyRenderer in the physics client, for code of yours
            that calls ``getCameraImage`` on it (a headless camera). Off by default: the sim
            renders nothing there (the window is a separate viewer client), and the renderer
            meshes every collider a body is created with, which halved the sim's speed while the
            reel moves (:func:`marsupial_sim.client.drop_renderer`).
    """

    world: str = "studio"
    physics_hz: float = 240.0
    control_hz: float = 60.0
    gravity_m_s2: float = 9.81
    solver_iterations: int = 10
    seed: int = 0
    tether: TetherConfig = field(default_factory=TetherConfig)
    reel: ReelConfig = field(default_factory=ReelConfig)
    uav: UavConfig = field(default_factory=UavConfig)
    controller: ControllerGains = field(default_factory=ControllerGains)
    noise: SensorNoise = field(default_factory=SensorNoise)
    gusts: GustConfig = field(default_factory=GustConfig)
    ugv: UgvConfig = field(default_factory=UgvConfig)
    ground_station: GroundStationConfig = field(default_factory=GroundStationConfig)
    teams: list[TeamConfig] | None = None
    gui: GuiConfig = field(default_factory=GuiConfig)
    camera_rendering: bool = False

    @property
    def substeps(self) -> int:
        """Physics steps per control period."""
        return int(round(self.physics_hz / self.control_hz))

    @property
    def reel_every(self) -> int:
        """Control periods per reel update (``ReelConfig.update_hz``, at least 1)."""
        return max(1, int(round(self.control_hz / self.reel.update_hz)))

    def team_configs(self) -> list[tuple[TeamConfig, "SimConfig"]]:
        """Each team with its effective settings: a SimConfig (``teams=None``) whose tether, reel,
        uav, ugv and ground_station are the team's. One unnamed team when ``teams`` is None."""
        if self.teams is None:
            return [(TeamConfig(name=""), self)]
        out = []
        for team in self.teams:
            eff = replace(self, teams=None, **{k: getattr(team, k) for k in
                                                ("tether", "reel", "uav", "ugv", "ground_station")
                                                if getattr(team, k) is not None})
            out.append((team, eff))
        return out

    def validate(self) -> None:
        """Raise ``ValueError`` naming the field for settings the sim cannot run with."""
        validate.boolean(self.camera_rendering, "SimConfig.camera_rendering", error=ValueError)
        if self.teams is not None:
            self._validate_teams()
            return
        self._validate_one()

    def _validate_teams(self) -> None:
        if not isinstance(self.teams, (list, tuple)) or not self.teams:
            raise ValueError(f"SimConfig.teams: expected a non-empty list of TeamConfig, got {self.teams!r}")
        names = set()
        for i, (team, eff) in enumerate(self.team_configs()):
            where = f"SimConfig.teams[{i}]"
            if not isinstance(team, TeamConfig):
                raise ValueError(f"{where}: expected a TeamConfig, got {type(team).__name__}")
            if not (isinstance(team.name, str) and _TEAM_NAME.match(team.name)):
                raise ValueError(f"{where}.name: expected a letter then letters, digits or '_', got {team.name!r}")
            if team.name in names:
                raise ValueError(f"{where}.name: {team.name!r} is used by an earlier team")
            names.add(team.name)
            if team.start is None:
                if i > 0:
                    raise ValueError(f"{where}.start: required (x, y, yaw) for every team but the first")
            else:
                validate.vector(team.start, f"{where}.start", 3, error=ValueError)
            try:
                eff._validate_one()
            except ValueError as exc:
                raise ValueError(str(exc).replace("SimConfig.", f"{where}.", 1)) from None

    def _validate_one(self) -> None:
        def finite_pos(name: str, value: float) -> None:
            validate.number(value, f"SimConfig.{name}", positive=True, error=ValueError)

        finite_pos("physics_hz", self.physics_hz)
        finite_pos("control_hz", self.control_hz)
        ratio = self.physics_hz / self.control_hz
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(f"SimConfig.control_hz: {self.control_hz} must divide physics_hz {self.physics_hz}")
        t = self.tether
        finite_pos("tether.segment_length_m", t.segment_length_m)
        if not (isinstance(t.min_segments, int) and 1 <= t.min_segments <= MAX_TETHER_SEGMENTS):
            raise ValueError(f"SimConfig.tether.min_segments: expected 1..{MAX_TETHER_SEGMENTS}, "
                             f"got {t.min_segments!r}")
        finite_pos("tether.linear_density_kg_m", t.linear_density_kg_m)
        finite_pos("tether.diameter_m", t.diameter_m)
        finite_pos("tether.min_length_m", t.min_length_m)
        finite_pos("tether.max_length_m", t.max_length_m)
        if t.max_length_m <= t.min_length_m:
            raise ValueError("SimConfig.tether.max_length_m must exceed min_length_m")
        if t.initial_length_m is not None and not (t.min_length_m <= t.initial_length_m <= t.max_length_m):
            raise ValueError(f"SimConfig.tether.initial_length_m: {t.initial_length_m} outside "
                             f"[{t.min_length_m}, {t.max_length_m}]")
        finite_pos("uav.mass_kg", self.uav.mass_kg)
        finite_pos("uav.max_rotor_thrust_n", self.uav.max_rotor_thrust_n)
        if 4 * self.uav.max_rotor_thrust_n <= self.uav.mass_kg * self.gravity_m_s2:
            raise ValueError("SimConfig.uav.max_rotor_thrust_n: four rotors cannot lift the UAV")
        def vec3(name: str, value) -> None:
            validate.vector(value, f"SimConfig.{name}", 3, error=ValueError)

        def non_negative(name: str, value) -> None:
            validate.number(value, f"SimConfig.{name}", nonneg=True, error=ValueError)

        vec3("reel.mount_xyz_m", self.reel.mount_xyz_m)
        vec3("reel.mount_rpy_rad", self.reel.mount_rpy_rad)
        vec3("uav.start_offset_reel_m", self.uav.start_offset_reel_m)
        vec3("uav.tether_attach_body_m", self.uav.tether_attach_body_m)
        vec3("gusts.mean_wind_m_s", self.gusts.mean_wind_m_s)
        finite_pos("gusts.turbulence_time_constant_s", self.gusts.turbulence_time_constant_s)
        finite_pos("uav.rotor_time_constant_s", self.uav.rotor_time_constant_s)
        finite_pos("uav.arm_length_m", self.uav.arm_length_m)
        finite_pos("reel.spool_mass_kg", self.reel.spool_mass_kg)
        finite_pos("reel.update_hz", self.reel.update_hz)
        finite_pos("reel.tension_filter_tau_s", self.reel.tension_filter_tau_s)
        finite_pos("tether.rebuild_step_m", t.rebuild_step_m)
        finite_pos("ugv.wheel_radius_m", self.ugv.wheel_radius_m)
        finite_pos("ugv.track_width_m", self.ugv.track_width_m)
        finite_pos("ugv.skid_factor", self.ugv.skid_factor)
        for group, obj in (("noise", self.noise), ("gusts", self.gusts), ("uav", self.uav),
                           ("reel", self.reel), ("tether", t), ("ugv", self.ugv)):
            for key, value in vars(obj).items():
                if isinstance(value, (int, float)) and not isinstance(value, bool):
                    if f"{group}.{key}" in _SIGNED_FIELDS:
                        if not math.isfinite(value):
                            raise ValueError(f"SimConfig.{group}.{key}: expected a finite number, got {value!r}")
                    else:
                        non_negative(f"{group}.{key}", value)
        for key, value in vars(self.controller).items():
            if isinstance(value, tuple):
                vec3(f"controller.{key}", value)
                for v in value:
                    non_negative(f"controller.{key}", v)
            else:
                non_negative(f"controller.{key}", value)
        if self.reel.mode not in ("length", "tension"):
            raise ValueError(f"SimConfig.reel.mode: expected 'length' or 'tension', got {self.reel.mode!r}")
        finite_pos("reel.max_speed_m_s", self.reel.max_speed_m_s)
        gs = self.ground_station
        if not isinstance(gs.enabled, bool):
            raise ValueError(f"SimConfig.ground_station.enabled: expected true or false, got {gs.enabled!r}")
        if gs.exit_height_m is not None:
            h = gs.exit_height_m
            if not (isinstance(h, (int, float)) and not isinstance(h, bool) and math.isfinite(h)
                    and 0.5 * t.diameter_m - 1e-12 <= h <= 1.0):
                raise ValueError(f"SimConfig.ground_station.exit_height_m: expected a number from the tether's "
                                 f"radius ({0.5 * t.diameter_m:g} m, the tether on the floor) to 1 m, got {h!r}")
        g = self.gui
        if g.follow_team is not None and not (isinstance(g.follow_team, int) and g.follow_team >= 0):
            raise ValueError(f"SimConfig.gui.follow_team: expected a team index >= 0 or None, got {g.follow_team!r}")
        if g.camera_distance_m is not None:
            finite_pos("gui.camera_distance_m", g.camera_distance_m)
        finite_pos("gui.view_hz", g.view_hz)
        validate.number(g.camera_yaw_deg, "SimConfig.gui.camera_yaw_deg", error=ValueError)
        validate.number(g.camera_pitch_deg, "SimConfig.gui.camera_pitch_deg", error=ValueError)

    @property
    def reel_exit_height_m(self) -> float | None:
        """Height of the reel exit above the UGV base / station base [m] for the ground station
        (``exit_height_m`` or the tether's radius); None without a ground station."""
        gs = self.ground_station
        if not gs.enabled:
            return None
        return float(gs.exit_height_m) if gs.exit_height_m is not None else 0.5 * self.tether.diameter_m
