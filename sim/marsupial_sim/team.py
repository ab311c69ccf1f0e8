"""One marsupial team in the PyBullet world: a UGV (or ground station), its reel, the chain
tether and the UAV the tether holds (see :mod:`marsupial_sim.simulation` for the world and the
stepping, :mod:`marsupial_sim.tether` for the chain).

A :class:`Team` owns everything one team has: bodies, reel state, UAV controller memory, rotor
thrusts, wheel-encoder error model and its own seeded noise stream. The simulation steps every
team together in one PyBullet world, so tethers, UGVs and UAVs of different teams touch each
other physically. A bridge publishes each team under its own namespace from ``sim.teams[i]``
(``name``, ``read_sensors()``, ``ground_truth()``, ``tether_points()``, ``uav_state()``).

Reel
    ``length`` mode: paid-out length follows the command at most ``max_speed_m_s``.
    ``tension`` mode: a winch admittance loop pays out when the (low-passed) tension at the reel
    exceeds the set point and reels in when below, at ``tension_gain_m_s_per_n`` per newton.
    Tension at the reel is the reaction force of the chain's first joint, i.e. what a load cell
    at the spool would read.
"""

from __future__ import annotations

import logging
import math
from importlib import resources
from pathlib import Path
from typing import Callable

import numpy as np

from marsupial_sim.config import SimConfig
from marsupial_sim.geometry import (quat_conjugate, quat_from_rpy, quat_multiply, quat_to_matrix,
                                    sag_polyline)
from marsupial_sim.gust_model import drag_force, turbulence_step
from marsupial_sim.readings import GroundTruth, SensorFrame
from marsupial_sim.reel_model import filter_tension, reel_length_step
from marsupial_sim.sensor_model import noisy_readings
from marsupial_sim.tether import GROUP_TETHER, GROUP_UGV, TetherChain, fabrik
from marsupial_sim.uav_controller import (ROTOR_SPIN, QuadrotorParams, UavState, compute_rotor_thrusts,
                                          initial_memory, rotor_positions_body)
from marsupial_sim.uav_model import load_uav_body
from marsupial_sim.world_file import Pose2D, World

_LOG = logging.getLogger(__name__)

_WHEELS = ("front_left_wheel", "rear_left_wheel", "front_right_wheel", "rear_right_wheel")


def model_path(name: str) -> Path:
    """Path of a model file shipped in ``marsupial_sim/models``."""
    return Path(str(resources.files("marsupial_sim") / "models" / name))


def _tup(v) -> tuple[float, ...]:
    return tuple(float(x) for x in v)


class Team:
    """A UGV with a tether reel and a tethered quadrotor, one of the world's teams.

    Built by :class:`~marsupial_sim.simulation.MarsupialSim`; not meant to be constructed alone.

    Args:
        client: the world's ``BulletClient``.
        config: this team's effective settings (:meth:`SimConfig.team_configs`).
        world: the loaded world (shared by all teams).
        start: the UGV's start pose in ``map``.
        name: the team's name ("" for the single default team).
        index: position in ``sim.teams``.
        rng: this team's noise stream.
        clock: returns the sim time [s] (stamps).
        gui: the client has a window (create visual shapes).
        collide_teams: the tether and UAV collide with other teams' tethers (several teams).
    """

    def __init__(self, client, config: SimConfig, world: World, start: Pose2D, name: str, index: int,
                 rng: np.random.Generator, clock: Callable[[], float], gui: bool,
                 collide_teams: bool = False):
        import pybullet

        self._pb = pybullet
        self._p = client
        self.config = config
        self.world = world
        self.start = start
        self.name = name
        self.index = index
        self._rng = rng
        self._clock = clock
        self._gui = gui
        self._collide_teams = collide_teams
        self._dt_phys = 1.0 / config.physics_hz
        self._substeps = config.substeps
        self._dt_ctrl = self._dt_phys * self._substeps
        if config.ground_station.enabled:
            self._build_station()
        else:
            self._build_ugv()
        self._build_uav()
        self._build_tether()

    # ------------------------------------------------------------------ construction
    def _build_ugv(self) -> None:
        import pybullet_data

        p, pb, cfg = self._p, self._pb, self.config
        start = self.start
        orn = quat_from_rpy(0.0, 0.0, start.yaw)
        path = str(Path(pybullet_data.getDataPath()) / "husky" / "husky.urdf")
        self._ugv = p.loadURDF(path, [start.x, start.y, 0.0], orn.tolist(),
                               flags=pb.URDF_MERGE_FIXED_LINKS)
        dyn = p.getDynamicsInfo(self._ugv, -1)
        self._ugv_inertial_pos = np.array(dyn[3])
        self._ugv_inertial_orn = np.array(dyn[4])
        names = {p.getJointInfo(self._ugv, j)[1].decode(): j for j in range(p.getNumJoints(self._ugv))}
        missing = [w for w in _WHEELS if w not in names]
        if missing:
            raise RuntimeError(f"husky.urdf has no joints {missing}")
        self._wheel_joints = [names[w] for w in _WHEELS]
        for j in self._wheel_joints:
            p.changeDynamics(self._ugv, j, lateralFriction=cfg.ugv.wheel_friction,
                             anisotropicFriction=[1.0, cfg.ugv.wheel_lateral_friction_scale, 1.0])
        p.setJointMotorControlArray(self._ugv, self._wheel_joints, pb.VELOCITY_CONTROL,
                                    targetVelocities=[0.0] * 4, forces=[cfg.ugv.max_wheel_torque_nm] * 4)
        self._reel_mount_pos = np.array(cfg.reel.mount_xyz_m, float)
        self._reel_mount_orn = quat_from_rpy(*cfg.reel.mount_rpy_rad)

    def _build_station(self) -> None:
        """The ground station: a static base on the floor at the team's start pose, the reel exit
        ``reel_exit_height_m`` above it (see :class:`~marsupial_sim.config.GroundStationConfig`)."""
        p, pb, cfg = self._p, self._pb, self.config
        start = self.start
        orn = quat_from_rpy(0.0, 0.0, start.yaw)
        vis = -1
        if self._gui:
            vis = p.createVisualShape(pb.GEOM_BOX, halfExtents=[0.1, 0.1, 0.04], visualFramePosition=[0, 0, 0.04],
                                      rgbaColor=[0.2, 0.3, 0.6, 1])
        # mass 0: static; no collision shape, so neither the tether nor the UAV can snag on it
        self._ugv = p.createMultiBody(0.0, -1, vis, [start.x, start.y, 0.0], orn.tolist())
        self._ugv_inertial_pos = np.zeros(3)
        self._ugv_inertial_orn = np.array([0.0, 0.0, 0.0, 1.0])
        self._wheel_joints = []
        self._reel_mount_pos = np.array([0.0, 0.0, cfg.reel_exit_height_m], float)
        self._reel_mount_orn = quat_from_rpy(*cfg.reel.mount_rpy_rad)
        self._ugv_cmd_warned = False

    @property
    def ground_station(self) -> bool:
        """Whether the reel stands on the floor (no UGV)."""
        return self.config.ground_station.enabled

    def _ugv_base_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """UGV base frame (base_footprint) pose in map from the COM pose PyBullet reports."""
        pos, orn = self._p.getBasePositionAndOrientation(self._ugv)
        orn = np.array(orn)
        inv_pos, inv_orn = self._p.invertTransform(self._ugv_inertial_pos.tolist(), self._ugv_inertial_orn.tolist())
        bpos, born = self._p.multiplyTransforms(pos, orn.tolist(), inv_pos, inv_orn)
        return np.array(bpos), np.array(born)

    def _reel_pose_from(self, base_pos: np.ndarray, base_orn: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pos = base_pos + quat_to_matrix(base_orn) @ self._reel_mount_pos
        return pos, quat_multiply(base_orn, self._reel_mount_orn)

    def _build_uav(self) -> None:
        """UAV figures and start pose (the body itself is the tether multibody's last link)."""
        cfg = self.config
        base_pos, base_orn = self._ugv_base_pose()
        reel_pos, reel_orn = self._reel_pose_from(base_pos, base_orn)
        start = reel_pos + quat_to_matrix(reel_orn) @ np.array(cfg.uav.start_offset_reel_m, float)
        self._uav_start = start
        self._uav_start_orn = quat_from_rpy(0.0, 0.0, cfg.uav.start_yaw_rad)
        self._uav_body = load_uav_body(model_path("quadrotor.urdf"))
        scale = cfg.uav.mass_kg / self._uav_body.mass_kg
        self._uav_inertia = tuple(v * scale for v in self._uav_body.inertia_diag)
        self._uav_params = QuadrotorParams(
            mass_kg=cfg.uav.mass_kg, inertia_diag=self._uav_inertia, arm_length_m=cfg.uav.arm_length_m,
            yaw_moment_coeff_m=cfg.uav.yaw_moment_coeff_m, max_rotor_thrust_n=cfg.uav.max_rotor_thrust_n,
            gravity_m_s2=cfg.gravity_m_s2)
        self._rotor_pos = rotor_positions_body(cfg.uav.arm_length_m)
        self._attach_body = np.array(cfg.uav.tether_attach_body_m, float)

    def _build_tether(self) -> None:
        p, cfg = self._p, self.config
        tc = cfg.tether
        base_pos, base_orn = self._ugv_base_pose()
        reel_pos, reel_orn = self._reel_pose_from(base_pos, base_orn)
        end = self._uav_start + quat_to_matrix(self._uav_start_orn) @ self._attach_body
        chord = float(np.linalg.norm(end - reel_pos))
        if tc.initial_length_m is None:
            length = min(max(1.15 * chord, tc.min_length_m), tc.max_length_m)
        else:
            length = tc.initial_length_m
        if length < chord - 1e-6:
            where = f"SimConfig.teams[{self.index}]" if self.name else "SimConfig"
            raise ValueError(f"{where}.tether.initial_length_m: {length} m is shorter than the "
                             f"reel-to-UAV distance {chord:.3f} m (see uav.start_offset_reel_m)")
        self._length = float(length)          # reel state: paid-out length [m]
        self._length_cmd = float(length)
        self._tension_cmd = 1.0
        self._reel_mode = cfg.reel.mode
        self._tension_filtered = 0.0
        self._reel_phase = 0                  # control periods since the winch last moved, mod reel_every
        inv_pos, inv_orn = p.invertTransform(self._ugv_inertial_pos.tolist(), self._ugv_inertial_orn.tolist())
        frame = p.multiplyTransforms(inv_pos, inv_orn, self._reel_mount_pos.tolist(),
                                     self._reel_mount_orn.tolist())
        self._chain = TetherChain(p, tc, self._ugv, frame, self._uav_body, cfg.uav.mass_kg, self._attach_body,
                                  spool_mass_kg=cfg.reel.spool_mass_kg, gui=self._gui,
                                  collide_teams=self._collide_teams)
        n = self._chain.segments_for(length)
        pts = sag_polyline(reel_pos, end, length, n)
        if self.world.ground:
            # a start shape that sags below the floor (a reel on the floor) is laid on it instead
            for _ in range(4):
                pts[:, 2] = np.maximum(pts[:, 2], 0.5 * tc.diameter_m)
                pts = fabrik(pts, reel_pos, end, length / n)
        self._chain.build_along(pts, reel_orn, self._uav_start_orn, length)

    def set_collision_groups(self) -> None:
        """The UGV's collision group and mask (the tether's are set with every chain build)."""
        p = self._p
        ugv_mask = 0xFFFF if self.config.tether.collide_with_ugv else 0xFFFF ^ GROUP_TETHER
        for k in [-1, *range(p.getNumJoints(self._ugv))]:
            p.setCollisionFilterGroupMask(self._ugv, k, GROUP_UGV, ugv_mask)

    def init_state(self) -> None:
        """Commands, controller memory, rotor thrusts and the encoder error model (drawn once)."""
        cfg = self.config
        self._uav_target = self._uav_start.copy()
        self._uav_target_vel = np.zeros(3)
        self._uav_target_yaw = cfg.uav.start_yaw_rad
        self._ctrl_memory = initial_memory()
        w = cfg.uav.mass_kg * cfg.gravity_m_s2 / 4.0
        self._thrust_cmd = np.full(4, w)
        self._thrust = np.full(4, w)
        self._ugv_cmd = (0.0, 0.0)
        self._wind_turb = np.zeros(3)
        # wheel encoder error model, drawn once per run
        n = cfg.noise
        self._wheel_scale = 1.0 + self._rng.normal(0.0, n.wheel_scale_error_std, size=2)
        self._wheel_slip = np.zeros(2)
        self._wheel_true_prev = self._wheel_angles_true()
        self._tension_reel_true = self._chain.tension_reel()
        self._read_state()

    # ------------------------------------------------------------------ commands
    def set_ugv_cmd(self, linear_m_s: float, angular_rad_s: float) -> None:
        """Drive the UGV: forward speed [m/s] and yaw rate [rad/s], clamped to the UGV limits.
        Non-finite input stops the UGV."""
        u = self.config.ugv
        if not self._wheel_joints:        # ground station: nothing to drive
            if (linear_m_s != 0.0 or angular_rad_s != 0.0) and not self._ugv_cmd_warned:
                _LOG.warning("ground station: UGV command (%r, %r) ignored (there is no UGV)", linear_m_s,
                             angular_rad_s)
                self._ugv_cmd_warned = True
            self._ugv_cmd = (0.0, 0.0)
            return
        if not (math.isfinite(linear_m_s) and math.isfinite(angular_rad_s)):
            _LOG.warning("non-finite UGV command (%r, %r): stopping", linear_m_s, angular_rad_s)
            linear_m_s, angular_rad_s = 0.0, 0.0
        v = float(np.clip(linear_m_s, -u.max_linear_m_s, u.max_linear_m_s))
        w = float(np.clip(angular_rad_s, -u.max_angular_rad_s, u.max_angular_rad_s))
        self._ugv_cmd = (v, w)
        half = 0.5 * u.track_width_m * u.skid_factor
        left = (v - w * half) / u.wheel_radius_m
        right = (v + w * half) / u.wheel_radius_m
        self._p.setJointMotorControlArray(self._ugv, self._wheel_joints, self._pb.VELOCITY_CONTROL,
                                          targetVelocities=[left, left, right, right],
                                          forces=[u.max_wheel_torque_nm] * 4)

    def set_reel_length_cmd(self, length_m: float) -> None:
        """Length mode: pay out / reel in to ``length_m`` [m] (clamped to the tether limits)."""
        if not math.isfinite(length_m):
            _LOG.warning("non-finite reel length command %r ignored", length_m)
            return
        t = self.config.tether
        self._length_cmd = float(np.clip(length_m, t.min_length_m, t.max_length_m))
        self._reel_mode = "length"

    def set_reel_tension_cmd(self, tension_n: float) -> None:
        """Constant-tension mode: the winch holds ``tension_n`` [N] (>= 0) at the reel."""
        if not math.isfinite(tension_n):
            _LOG.warning("non-finite reel tension command %r ignored", tension_n)
            return
        self._tension_cmd = max(0.0, float(tension_n))
        self._reel_mode = "tension"

    @property
    def reel_mode(self) -> str:
        """``"length"`` or ``"tension"``."""
        return self._reel_mode

    def set_uav_setpoint(self, position_map_xyz, velocity_map_xyz=(0.0, 0.0, 0.0),
                         yaw_rad: float | None = None) -> None:
        """Position set point [m] and velocity feed-forward [m/s] in ``map``; optional heading
        [rad]. Non-finite input is ignored (the previous set point is kept)."""
        pos = np.asarray(position_map_xyz, dtype=float).reshape(3)
        vel = np.asarray(velocity_map_xyz, dtype=float).reshape(3)
        if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(vel))):
            _LOG.warning("non-finite UAV set point ignored")
            return
        self._uav_target = pos
        self._uav_target_vel = vel
        if yaw_rad is not None and math.isfinite(yaw_rad):
            self._uav_target_yaw = float(yaw_rad)

    def pin_uav(self, pinned: bool = True) -> None:
        """Weld the UAV to the world where it is, rotors off (``True``), or release it again."""
        was = self._chain.pinned
        self._chain.pin_uav(pinned)
        if was and not pinned:
            self._ctrl_memory = initial_memory()

    # ------------------------------------------------------------------ stepping (by the sim)
    def _read_state(self) -> None:
        self._uav_pos, self._uav_orn, self._uav_vel, self._uav_angvel = self._chain.uav_state()

    def _update_reel(self, dt: float) -> None:
        """The load cell's filter every control period; the winch every ``reel_every`` periods
        (over the whole interval), the chain rebuilt to the reel's new length right away."""
        rc, tc = self.config.reel, self.config.tether
        self._tension_filtered = filter_tension(self._tension_filtered, self._tension_reel_true, dt, rc)
        every = self.config.reel_every
        self._reel_phase = (self._reel_phase + 1) % every
        if self._reel_phase != 1 % every:
            return
        self._length = reel_length_step(self._length, dt * every, self._reel_mode, self._length_cmd,
                                        self._tension_filtered, self._tension_cmd, rc, tc)
        if abs(self._length - self._chain.length) >= tc.rebuild_step_m * (1.0 - 1e-9):
            self._rebuild_chain(self._length)

    def _rebuild_chain(self, length: float) -> None:
        self._chain.rebuild(length)

    def _update_wheels(self) -> None:
        n = self.config.noise
        now = self._wheel_angles_true()
        delta = now - self._wheel_true_prev
        self._wheel_true_prev = now
        self._wheel_slip += self._rng.normal(0.0, 1.0, size=2) * n.wheel_slip_std_rad_per_rad * np.sqrt(np.abs(delta))

    def _wheel_angles_true(self) -> np.ndarray:
        if not self._wheel_joints:        # ground station
            return np.zeros(2)
        states = self._p.getJointStates(self._ugv, self._wheel_joints)
        a = [s[0] for s in states]
        return np.array([0.5 * (a[0] + a[1]), 0.5 * (a[2] + a[3])])

    def _wind_force(self) -> np.ndarray:
        g = self.config.gusts
        wind = np.zeros(3)
        if g.enabled:
            self._wind_turb = turbulence_step(self._wind_turb, self._dt_ctrl, g, self._rng)
            wind = np.array(g.mean_wind_m_s, float) + self._wind_turb
        return drag_force(wind, self._uav_vel, g, self.config.uav)

    def before_physics(self) -> None:
        """Start of a control period: reel, controller and wind (the sim then runs the sub-steps)."""
        cfg = self.config
        dt = self._dt_ctrl
        self._update_reel(dt)
        if not self._chain.pinned:
            state = UavState(self._uav_pos, self._uav_vel, self._uav_orn,
                             quat_to_matrix(self._uav_orn).T @ self._uav_angvel)
            self._thrust_cmd, self._ctrl_memory = compute_rotor_thrusts(
                state, self._uav_target, self._uav_target_vel, self._uav_target_yaw, self._ctrl_memory,
                cfg.controller, self._uav_params, dt)
        else:
            self._thrust_cmd = np.zeros(4)
        self._drag = self._wind_force()
        self._lag = 1.0 - math.exp(-self._dt_phys / cfg.uav.rotor_time_constant_s)
        self._forces = np.zeros((4, 3))
        self._tension_sum = 0.0

    def apply_substep(self) -> None:
        """Before one physics sub-step: rotor thrust lag, rotor forces, yaw torque, drag."""
        self._thrust += self._lag * (self._thrust_cmd - self._thrust)
        self._forces[:, 2] = self._thrust
        tau_z = float(-np.dot(ROTOR_SPIN, self._thrust) * self.config.uav.yaw_moment_coeff_m)
        self._chain.apply_uav_wrench(self._forces, self._rotor_pos, np.array([0.0, 0.0, tau_z]), self._drag)

    def after_substep(self) -> None:
        """After one physics sub-step: add up the load cell."""
        self._tension_sum += self._chain.tension_reel()

    def after_physics(self) -> None:
        """End of a control period: the load cell's mean, UAV state, wheel encoders."""
        self._tension_reel_true = self._tension_sum / self._substeps
        self._read_state()
        self._update_wheels()

    # ------------------------------------------------------------------ outputs
    @property
    def time(self) -> float:
        """Sim time [s]."""
        return self._clock()

    def uav_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """True UAV state after the last step, in ``map``: centre of mass [m], attitude
        (x, y, z, w), velocity [m/s], angular velocity [rad/s] (copies)."""
        return self._uav_pos.copy(), self._uav_orn.copy(), self._uav_vel.copy(), self._uav_angvel.copy()

    def tether_floor_contacts(self) -> list[tuple[int, float, float]]:
        """Contacts between this team's tether segments and the ground plane now.

        Returns ``[(segment index, normal force [N], friction force [N]), ...]`` (one entry per
        PyBullet contact point; the friction force is the magnitude of the two lateral friction
        impulses of the last physics step divided by its time step, as PyBullet reports them).
        Empty without a ground plane or when the tether is airborne.
        """
        ground = self.world_ground
        if ground is None:
            return []
        return self.tether_body_contacts(ground)

    #: ground plane body id (set by the sim), None without a ground plane
    world_ground: int | None = None

    def tether_body_contacts(self, body: int, link: int | None = None) -> list[tuple[int, float, float]]:
        """Contacts between this team's tether segments (not its UAV) and ``body`` (optionally only
        its ``link``) now: ``[(segment index, normal force [N], friction force [N]), ...]``."""
        out = []
        uav = self._chain.uav_link
        kw = {} if link is None else {"linkIndexB": link}
        for c in self._p.getContactPoints(bodyA=self._chain.body, bodyB=body, **kw):
            if c[3] == uav:
                continue
            out.append((int(c[3]), float(c[9]), float(math.hypot(c[10], c[12]))))
        return out

    @property
    def tether_body(self) -> int:
        """PyBullet body id of this team's tether multibody (segments are links 0..N-1, the UAV
        is link N = :attr:`uav_link`); it changes whenever the chain is rebuilt."""
        return self._chain.body

    @property
    def uav_link(self) -> int:
        """Link index of the UAV in :attr:`tether_body`."""
        return self._chain.uav_link

    @property
    def ugv_body(self) -> int:
        """PyBullet body id of the UGV (or the ground station's base)."""
        return self._ugv

    def tether_points(self) -> np.ndarray:
        """Chain node positions in ``map`` [m], shape (N + 1, 3): reel exit first, UAV
        attachment point last (N = current segment count)."""
        return self._chain.points()

    def _end_tangent_map(self, pts: np.ndarray) -> np.ndarray:
        """Unit tangent at the UAV end [-] (map), reel -> UAV. The last segment's direction is the
        tangent half a segment before the end; extrapolating linearly in arc length with the
        previous segment removes that first-order offset."""
        t_last = pts[-1] - pts[-2]
        t_last /= np.linalg.norm(t_last)
        if len(pts) < 3:
            return t_last
        t_prev = pts[-2] - pts[-3]
        t_prev /= np.linalg.norm(t_prev)
        t = 1.5 * t_last - 0.5 * t_prev
        return t / np.linalg.norm(t)

    def _true_angles(self) -> tuple[float, float, np.ndarray, np.ndarray]:
        reel_pos, reel_orn = self._chain.base_pose()
        pts = self.tether_points()
        t = quat_to_matrix(reel_orn).T @ self._end_tangent_map(pts)
        elev = math.asin(float(np.clip(t[2], -1.0, 1.0)))
        azim = math.atan2(float(t[1]), float(t[0]))
        return elev, azim, reel_pos, reel_orn

    def read_sensors(self) -> SensorFrame:
        """Noisy sensor readings at the current time (draws from this team's seeded noise stream)."""
        elev, azim, _, reel_orn = self._true_angles()
        length, elev_m, azim_m, tension, q_rel, gyro, wheels = noisy_readings(
            self._rng, self.config.noise, self._length, elev, azim, self._tension_reel_true, reel_orn,
            self._uav_orn, self._uav_angvel, self._wheel_true_prev * self._wheel_scale + self._wheel_slip)
        return SensorFrame(stamp=self.time, tether_length=float(length), tether_elevation=elev_m,
                           tether_azimuth=azim_m, tension=float(tension), imu_orientation=_tup(q_rel),
                           imu_angular_velocity=_tup(gyro), wheel_left_angle=float(wheels[0]),
                           wheel_right_angle=float(wheels[1]))

    def ground_truth(self) -> GroundTruth:
        """True poses and tether state (evaluation only)."""
        p = self._p
        base_pos, base_orn = self._ugv_base_pose()
        lin, ang = p.getBaseVelocity(self._ugv)
        elev, azim, reel_pos, reel_orn = self._true_angles()
        attach = self._uav_pos + quat_to_matrix(self._uav_orn) @ self._attach_body
        r_reel = quat_to_matrix(reel_orn)
        return GroundTruth(
            stamp=self.time, ugv_position=_tup(base_pos), ugv_orientation=_tup(base_orn),
            ugv_linear_velocity=_tup(lin), ugv_angular_velocity=_tup(ang),
            reel_position=_tup(reel_pos), reel_orientation=_tup(reel_orn),
            uav_position=_tup(self._uav_pos), uav_orientation=_tup(self._uav_orn),
            uav_velocity=_tup(self._uav_vel), tether_length=self._chain.length,
            tension_reel=self._tension_reel_true, tension_uav=self._chain.tension_uav(),
            tether_elevation=elev, tether_azimuth=azim,
            uav_position_reel=_tup(r_reel.T @ (attach - reel_pos)),
            uav_orientation_reel=_tup(quat_multiply(quat_conjugate(reel_orn), self._uav_orn)))

    def ugv_com_pose(self) -> tuple[list[float], list[float]]:
        """The UGV body's pose as PyBullet holds it (centre of mass [m], quaternion xyzw, map)."""
        pos, orn = self._p.getBasePositionAndOrientation(self._ugv)
        return list(pos), list(orn)

    def ground_truth_positions(self) -> tuple[np.ndarray, np.ndarray]:
        """UGV base position and UAV centre of mass [m] in ``map`` (cheaper than ground_truth)."""
        return self._ugv_base_pose()[0], self._uav_pos.copy()

    @property
    def reel_length(self) -> float:
        """The reel's paid-out length state [m] (true, un-noised)."""
        return self._length

    @property
    def uav_setpoint(self) -> np.ndarray:
        """Current UAV position set point in ``map`` [m]."""
        return self._uav_target.copy()

    @property
    def tether_rebuilds(self) -> int:
        """How many times the chain has been rebuilt (reel motion) so far."""
        return self._chain.rebuilds
