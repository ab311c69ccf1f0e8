"""The marsupial world in PyBullet: a Husky carrying a tether reel, a chain tether, a quadrotor.

With ``SimConfig.ground_station.enabled`` the Husky is replaced by a static ground station, the
reel's exit at floor height (the paper's Fotokite setup); the tether then lies on the floor
wherever it is not held up, in PyBullet contact with friction.

Everything uses the client passed in (a ``pybullet_utils.bullet_client.BulletClient``); nothing
touches PyBullet's global connection. One :meth:`MarsupialSim.step` is one control period:
the UAV controller (:mod:`marsupial_sim.uav_controller`, a pure function of state) and the reel
update run once, then ``physics_hz / control_hz`` physics sub-steps apply the rotor thrusts
(first-order lag) at the four rotor positions.

Tether and UAV: see :mod:`marsupial_sim.tether` (one multibody: spool welded to the UGV,
spherical-jointed segments, the UAV as the last link).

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
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from marsupial_sim.config import SimConfig
from marsupial_sim.gust_model import drag_force, turbulence_step
from marsupial_sim.reel_model import filter_tension, reel_length_step
from marsupial_sim.sensor_model import noisy_readings
from marsupial_sim.geometry import (quat_conjugate, quat_from_rpy, quat_multiply, quat_to_matrix,
                                    sag_polyline)
from marsupial_sim.tether import GROUP_STATIC, GROUP_TETHER, GROUP_UGV, TetherChain, fabrik
from marsupial_sim.uav_model import load_uav_body
from marsupial_sim.uav_controller import (QuadrotorParams, UavState, compute_rotor_thrusts,
                                          initial_memory, rotor_positions_body, ROTOR_SPIN)
from marsupial_sim.world_file import World, load_world

_LOG = logging.getLogger(__name__)

_WHEELS = ("front_left_wheel", "rear_left_wheel", "front_right_wheel", "rear_right_wheel")


@dataclass(frozen=True)
class SensorFrame:
    """What estimators may see (noisy, quantised, biased; all figures from ``SensorNoise``).

    Attributes:
        stamp: sim time [s].
        tether_length: paid-out length from the reel encoder [m].
        tether_elevation: tether tangent at the UAV end above the reel frame's x-y plane [rad].
        tether_azimuth: same tangent's azimuth from reel +x toward +y [rad].
        tension: tether tension at the reel [N]: the control-period mean of the force the chain
            pulls on the spool, plus noise.
        imu_orientation: UAV body attitude *relative to the reel frame*, quaternion (x, y, z, w):
            ``q_reel^-1 * q_uav``; so ``n = R(q) [0, 0, 1]`` is the thrust axis in the reel frame
            and the lean angle is ``asin(n_z)``.
        imu_angular_velocity: body rates in the UAV body frame [rad/s] (3,).
        wheel_left_angle: left wheel encoder angle [rad] (mean of the two left wheels).
        wheel_right_angle: right wheel encoder angle [rad].
    """

    stamp: float
    tether_length: float
    tether_elevation: float
    tether_azimuth: float
    tension: float
    imu_orientation: tuple[float, float, float, float]
    imu_angular_velocity: tuple[float, float, float]
    wheel_left_angle: float
    wheel_right_angle: float


@dataclass(frozen=True)
class GroundTruth:
    """True state, for evaluation only (never feed it to an estimator).

    Positions [m] and quaternions (x, y, z, w) in ``map``.

    Attributes:
        stamp: sim time [s].
        ugv_position, ugv_orientation: UGV base frame (Husky base_footprint, on the ground).
        ugv_linear_velocity: [m/s] (3,) in map; ugv_angular_velocity: [rad/s] (3,) in map.
        reel_position, reel_orientation: reel frame (tether exit).
        uav_position, uav_orientation: UAV body (centre of mass).
        uav_velocity: [m/s] (3,) in map.
        tether_length: sum of the actual segment lengths [m].
        tension_reel: force the chain pulls on the reel [N], mean over the last control period
            (a taut, inextensible chain's instantaneous tension rings at the physics rate);
            tension_uav: force between tether and UAV now [N].
        tether_elevation, tether_azimuth: true end tangent angles in the reel frame [rad].
        uav_position_reel: UAV attachment point in the reel frame [m] (3,).
        uav_orientation_reel: UAV attitude relative to the reel frame (x, y, z, w).
    """

    stamp: float
    ugv_position: tuple[float, float, float]
    ugv_orientation: tuple[float, float, float, float]
    ugv_linear_velocity: tuple[float, float, float]
    ugv_angular_velocity: tuple[float, float, float]
    reel_position: tuple[float, float, float]
    reel_orientation: tuple[float, float, float, float]
    uav_position: tuple[float, float, float]
    uav_orientation: tuple[float, float, float, float]
    uav_velocity: tuple[float, float, float]
    tether_length: float
    tension_reel: float
    tension_uav: float
    tether_elevation: float
    tether_azimuth: float
    uav_position_reel: tuple[float, float, float]
    uav_orientation_reel: tuple[float, float, float, float]


def model_path(name: str) -> Path:
    """Path of a model file shipped in ``marsupial_sim/models``."""
    return Path(str(resources.files("marsupial_sim") / "models" / name))


def _tup(v) -> tuple[float, ...]:
    return tuple(float(x) for x in v)


class MarsupialSim:
    """A UGV with a tether reel and a tethered quadrotor, stepped at the control rate.

    Args:
        client: a ``BulletClient`` (DIRECT or GUI). The sim resets it and owns it until
            :meth:`close`.
        config: settings; defaults documented in :mod:`marsupial_sim.config`.

    Raises:
        ValueError: bad config (message names the field); ``WorldFileError`` for a bad world.
    """

    def __init__(self, client, config: SimConfig | None = None):
        import pybullet  # noqa: F401  (constants only; calls go through the client)

        self._pb = pybullet
        self.config = cfg = config if config is not None else SimConfig()
        cfg.validate()
        self._p = p = client
        self.world: World = load_world(cfg.world)
        self._dt_phys = 1.0 / cfg.physics_hz
        self._substeps = cfg.substeps
        self._dt_ctrl = self._dt_phys * self._substeps
        self._rng = np.random.default_rng(cfg.seed)
        self._steps = 0
        gui = p.getConnectionInfo().get("connectionMethod") == pybullet.GUI
        self._gui = gui

        p.resetSimulation()
        p.setGravity(0.0, 0.0, -cfg.gravity_m_s2)
        p.setPhysicsEngineParameter(fixedTimeStep=self._dt_phys, numSubSteps=0,
                                    numSolverIterations=cfg.solver_iterations, deterministicOverlappingPairs=1,
                                    enableConeFriction=0)
        # Pyramid friction: with PyBullet's cone friction the Husky's skid-steer yaw rate swings
        # by a factor of five with wheel angle; the pyramid tracks yaw commands within ~20 %.
        if gui:
            p.configureDebugVisualizer(pybullet.COV_ENABLE_RENDERING, 0)
        self._build_world()
        if cfg.ground_station.enabled:
            self._build_station()
        else:
            self._build_ugv()
        self._build_uav()
        self._build_tether()
        self._set_collision_groups()
        if gui:
            p.configureDebugVisualizer(pybullet.COV_ENABLE_RENDERING, 1)

        # commands and controller state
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

    # ------------------------------------------------------------------ construction
    def _build_world(self) -> None:
        p, pb = self._p, self._pb
        if self.world.ground:
            col = p.createCollisionShape(pb.GEOM_PLANE)
            vis = p.createVisualShape(pb.GEOM_PLANE, rgbaColor=[0.8, 0.8, 0.8, 1]) if self._gui else -1
            self._ground = p.createMultiBody(0, col, vis, [0, 0, 0])
            p.changeDynamics(self._ground, -1, lateralFriction=1.0)
        self._obstacles = []
        colors = {"wall": [0.75, 0.72, 0.65, 1], "box": [0.55, 0.4, 0.25, 1],
                  "debris": [0.45, 0.45, 0.42, 1], "doorframe": [0.6, 0.5, 0.35, 1]}
        for box in self.world.obstacles:
            col = p.createCollisionShape(pb.GEOM_BOX, halfExtents=box.half_extents)
            vis = p.createVisualShape(pb.GEOM_BOX, halfExtents=box.half_extents,
                                      rgbaColor=colors.get(box.kind, [0.5, 0.5, 0.5, 1])) if self._gui else -1
            orn = p.getQuaternionFromEuler([0, 0, box.yaw])
            self._obstacles.append(p.createMultiBody(0, col, vis, box.center, orn))

    def _build_ugv(self) -> None:
        import pybullet_data

        p, pb, cfg = self._p, self._pb, self.config
        start = self.world.ugv_start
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
        """The ground station: a static base on the floor at the world's ``ugv_start`` pose, the
        reel exit ``reel_exit_height_m`` above it (see :class:`~marsupial_sim.config.GroundStationConfig`)."""
        p, pb, cfg = self._p, self._pb, self.config
        start = self.world.ugv_start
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
            raise ValueError(f"SimConfig.tether.initial_length_m: {length} m is shorter than the "
                             f"reel-to-UAV distance {chord:.3f} m (see uav.start_offset_reel_m)")
        self._length = float(length)          # reel state: paid-out length [m]
        self._length_cmd = float(length)
        self._tension_cmd = 1.0
        self._reel_mode = cfg.reel.mode
        self._tension_filtered = 0.0
        inv_pos, inv_orn = p.invertTransform(self._ugv_inertial_pos.tolist(), self._ugv_inertial_orn.tolist())
        frame = p.multiplyTransforms(inv_pos, inv_orn, self._reel_mount_pos.tolist(),
                                     self._reel_mount_orn.tolist())
        self._chain = TetherChain(p, tc, self._ugv, frame, self._uav_body, cfg.uav.mass_kg, self._attach_body,
                                  spool_mass_kg=cfg.reel.spool_mass_kg, gui=self._gui)
        n = self._chain.segments_for(length)
        pts = sag_polyline(reel_pos, end, length, n)
        if self.world.ground:
            # a start shape that sags below the floor (a reel on the floor) is laid on it instead
            for _ in range(4):
                pts[:, 2] = np.maximum(pts[:, 2], 0.5 * tc.diameter_m)
                pts = fabrik(pts, reel_pos, end, length / n)
        self._chain.build_along(pts, reel_orn, self._uav_start_orn, length)

    def _set_collision_groups(self) -> None:
        p = self._p
        static_mask = 0xFFFF ^ GROUP_STATIC
        for body in [getattr(self, "_ground", None), *self._obstacles]:
            if body is not None:
                p.setCollisionFilterGroupMask(body, -1, GROUP_STATIC, static_mask)
        ugv_mask = 0xFFFF if self.config.tether.collide_with_ugv else 0xFFFF ^ GROUP_TETHER
        for k in [-1, *range(p.getNumJoints(self._ugv))]:
            p.setCollisionFilterGroupMask(self._ugv, k, GROUP_UGV, ugv_mask)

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

    # ------------------------------------------------------------------ stepping
    @property
    def time(self) -> float:
        """Sim time [s]."""
        return self._steps * self._dt_ctrl

    @property
    def control_period(self) -> float:
        """Duration of one :meth:`step` [s]."""
        return self._dt_ctrl

    def _read_state(self) -> None:
        p = self._p
        self._uav_pos, self._uav_orn, self._uav_vel, self._uav_angvel = self._chain.uav_state()

    def _update_reel(self, dt: float) -> None:
        rc, tc = self.config.reel, self.config.tether
        self._tension_filtered = filter_tension(self._tension_filtered, self._tension_reel_true, dt, rc)
        self._length = reel_length_step(self._length, dt, self._reel_mode, self._length_cmd,
                                        self._tension_filtered, self._tension_cmd, rc, tc)
        if abs(self._length - self._chain.length) >= tc.rebuild_step_m * (1.0 - 1e-9):
            self._chain.rebuild(self._length)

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

    def step(self) -> None:
        """Advance one control period: controller, reel and wheels update, then physics sub-steps."""
        p, pb, cfg = self._p, self._pb, self.config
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
        drag = self._wind_force()
        a = 1.0 - math.exp(-self._dt_phys / cfg.uav.rotor_time_constant_s)
        kyaw = cfg.uav.yaw_moment_coeff_m
        forces = np.zeros((4, 3))
        tension = 0.0
        for _ in range(self._substeps):
            self._thrust += a * (self._thrust_cmd - self._thrust)
            forces[:, 2] = self._thrust
            tau_z = float(-np.dot(ROTOR_SPIN, self._thrust) * kyaw)
            self._chain.apply_uav_wrench(forces, self._rotor_pos, np.array([0.0, 0.0, tau_z]), drag)
            p.stepSimulation()
            tension += self._chain.tension_reel()
        self._tension_reel_true = tension / self._substeps
        self._steps += 1
        self._read_state()
        self._update_wheels()

    def run_for(self, seconds: float) -> None:
        """Step for ``seconds`` [s] of sim time (rounded to whole control periods)."""
        for _ in range(int(round(seconds / self._dt_ctrl))):
            self.step()

    # ------------------------------------------------------------------ outputs
    def tether_floor_contacts(self) -> list[tuple[int, float, float]]:
        """Contacts between the tether's segments and the ground plane now.

        Returns ``[(segment index, normal force [N], friction force [N]), ...]`` (one entry per
        PyBullet contact point; the friction force is the magnitude of the two lateral friction
        impulses of the last physics step divided by its time step, as PyBullet reports them).
        Empty without a ground plane or when the tether is airborne.
        """
        ground = getattr(self, "_ground", None)
        if ground is None:
            return []
        out = []
        uav = self._chain.uav_link
        for c in self._p.getContactPoints(bodyA=self._chain.body, bodyB=ground):
            if c[3] == uav:
                continue
            out.append((int(c[3]), float(c[9]), float(math.hypot(c[10], c[12]))))
        return out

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

    def _reel_pose(self) -> tuple[np.ndarray, np.ndarray]:
        return self._chain.base_pose()

    def _true_angles(self) -> tuple[float, float, np.ndarray, np.ndarray]:
        reel_pos, reel_orn = self._reel_pose()
        pts = self.tether_points()
        t = quat_to_matrix(reel_orn).T @ self._end_tangent_map(pts)
        elev = math.asin(float(np.clip(t[2], -1.0, 1.0)))
        azim = math.atan2(float(t[1]), float(t[0]))
        return elev, azim, reel_pos, reel_orn

    def read_sensors(self) -> SensorFrame:
        """Noisy sensor readings at the current time (draws from the seeded noise stream)."""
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

    @property
    def reel_length(self) -> float:
        """The reel's paid-out length state [m] (true, un-noised)."""
        return self._length

    @property
    def uav_setpoint(self) -> np.ndarray:
        """Current UAV position set point in ``map`` [m]."""
        return self._uav_target.copy()

    @property
    def client(self):
        """The PyBullet client the sim runs in."""
        return self._p

    def close(self) -> None:
        """Disconnect the client (idempotent)."""
        try:
            if self._p.isConnected():
                self._p.disconnect()
        except Exception:  # noqa: BLE001  (a dead server is already closed)
            pass
