"""The marsupial world in PyBullet: one or several teams (a Husky carrying a tether reel, a chain
tether, a quadrotor) in one world.

With ``SimConfig.ground_station.enabled`` the Husky is replaced by a static ground station, the
reel's exit at floor height (the paper's Fotokite setup); the tether then lies on the floor
wherever it is not held up, in PyBullet contact with friction.

Everything uses the client passed in (a ``pybullet_utils.bullet_client.BulletClient``); nothing
touches PyBullet's global connection. One :meth:`MarsupialSim.step` is one control period: for
every team the UAV controller (:mod:`marsupial_sim.uav_controller`, a pure function of state) and
the reel update run once, then ``physics_hz / control_hz`` physics sub-steps apply the rotor
thrusts (first-order lag) at the four rotor positions.

Teams
    ``SimConfig.teams`` (a list of :class:`~marsupial_sim.config.TeamConfig`) puts several teams
    in the world; without it there is one unnamed team, built and stepped exactly as before teams
    existed (same numbers for the same seed). ``sim.teams[i]`` is a :class:`~marsupial_sim.team.Team`
    with the per-team API (commands, ``read_sensors``, ``ground_truth``, ``tether_points``,
    ``uav_state``); the single-team methods of :class:`MarsupialSim` act on ``teams[0]``. With
    several teams every tether collides with the other teams' tethers and UAVs (never with its
    own chain or UAV: PyBullet's self-collision is off within a multibody), besides the floor
    and the obstacles, so tethers can wrap round each other and round debris.

Tether and UAV: see :mod:`marsupial_sim.tether` (one multibody per team: spool welded to the UGV,
spherical-jointed segments, the UAV as the last link); the reel: :mod:`marsupial_sim.team`.
"""

from __future__ import annotations

import math

import numpy as np

from marsupial_sim.client import drop_renderer
from marsupial_sim.config import SimConfig
from marsupial_sim.readings import GroundTruth, SensorFrame
from marsupial_sim.team import Team, model_path
from marsupial_sim.tether import GROUP_STATIC, direct_call
from marsupial_sim.world_file import Pose2D, World, load_world

__all__ = ["MarsupialSim", "SensorFrame", "GroundTruth", "Team", "model_path"]



class MarsupialSim:
    """One or several marsupial teams in one PyBullet world, stepped at the control rate.

    Args:
        client: a ``BulletClient`` (DIRECT or GUI). The sim resets it and owns it until
            :meth:`close`. With a GUI client the physics runs in a private DIRECT client (the
            same numbers as headless) and the window shows it through :attr:`viewer`
            (:mod:`marsupial_sim.viewer`): camera on the team(s), debug panes hidden.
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
        self._steps = 0
        teams = cfg.team_configs()
        self._window = None
        if client.getConnectionInfo().get("connectionMethod") == pybullet.GUI:
            if cfg.gui.follow_team is not None and cfg.gui.follow_team >= len(teams):
                raise ValueError(f"SimConfig.gui.follow_team: {cfg.gui.follow_team} but there are {len(teams)} teams")
            # the window only shows the world (marsupial_sim.viewer); physics runs headless
            from pybullet_utils.bullet_client import BulletClient

            self._window = client
            self._p = p = BulletClient(connection_mode=pybullet.DIRECT)
        gui = False                      # the physics client never has a window
        self.viewer = None

        try:
            self._build(cfg, teams, gui)
        except BaseException:
            if self._window is not None:      # the private physics client is ours to close
                self._p.disconnect()
            raise

    def _build(self, cfg: SimConfig, teams, gui: bool) -> None:
        p = self._p
        self._step_simulation = direct_call(p, "stepSimulation")
        p.resetSimulation()
        if not cfg.camera_rendering:
            drop_renderer(p)
        p.setGravity(0.0, 0.0, -cfg.gravity_m_s2)
        p.setPhysicsEngineParameter(fixedTimeStep=self._dt_phys, numSubSteps=0,
                                    numSolverIterations=cfg.solver_iterations, deterministicOverlappingPairs=1,
                                    enableConeFriction=0)
        # Pyramid friction: with PyBullet's cone friction the Husky's skid-steer yaw rate swings
        # by a factor of five with wheel angle; the pyramid tracks yaw commands within ~20 %.
        self._build_world()
        several = len(teams) > 1
        self.teams: list[Team] = []
        for i, (tc, eff) in enumerate(teams):
            start = self.world.ugv_start if tc.start is None else Pose2D(*(float(v) for v in tc.start))
            # team 0 draws from the run's seed as a single-team sim always has; the others from
            # their own streams, so adding a team does not change the first one's noise
            rng = np.random.default_rng(cfg.seed if i == 0 else [cfg.seed, i])
            self.teams.append(Team(p, eff, self.world, start, tc.name, i, rng, lambda: self.time, gui,
                                   collide_teams=several))
        self._set_collision_groups()
        for team in self.teams:
            team.world_ground = getattr(self, "_ground", None)
            team.init_state()
        if self._window is not None:
            from marsupial_sim.viewer import GuiViewer

            self.viewer = GuiViewer(self._window, self)

    # ------------------------------------------------------------------ construction
    def _build_world(self) -> None:
        """Ground plane and obstacles, collision shapes only (the window draws its own)."""
        p, pb = self._p, self._pb
        if self.world.ground:
            col = p.createCollisionShape(pb.GEOM_PLANE)
            self._ground = p.createMultiBody(0, col, -1, [0, 0, 0])
            p.changeDynamics(self._ground, -1, lateralFriction=1.0)
        self._obstacles = []
        for box in self.world.obstacles:
            col = p.createCollisionShape(pb.GEOM_BOX, halfExtents=box.half_extents)
            orn = p.getQuaternionFromEuler([0, 0, box.yaw])
            self._obstacles.append(p.createMultiBody(0, col, -1, box.center, orn))

    def _set_collision_groups(self) -> None:
        p = self._p
        static_mask = 0xFFFF ^ GROUP_STATIC
        for body in [getattr(self, "_ground", None), *self._obstacles]:
            if body is not None:
                p.setCollisionFilterGroupMask(body, -1, GROUP_STATIC, static_mask)
        for team in self.teams:
            team.set_collision_groups()

    @property
    def obstacle_bodies(self) -> list[int]:
        """PyBullet body ids of the world's obstacles, in the world file's order."""
        return list(self._obstacles)

    @property
    def ground_body(self) -> int | None:
        """PyBullet body id of the ground plane (None without one)."""
        return getattr(self, "_ground", None)

    def team(self, name: str) -> Team:
        """The team called ``name``; ``KeyError`` naming the known teams otherwise."""
        for t in self.teams:
            if t.name == name:
                return t
        raise KeyError(f"no team {name!r}; teams: {[t.name for t in self.teams]}")

    # ------------------------------------------------------------------ single-team API (teams[0])
    @property
    def ground_station(self) -> bool:
        """Whether the first team's reel stands on the floor (no UGV)."""
        return self.teams[0].ground_station

    def set_ugv_cmd(self, linear_m_s: float, angular_rad_s: float) -> None:
        """Drive the first team's UGV (see :meth:`Team.set_ugv_cmd`)."""
        self.teams[0].set_ugv_cmd(linear_m_s, angular_rad_s)

    def set_reel_length_cmd(self, length_m: float) -> None:
        """Length mode for the first team's reel (see :meth:`Team.set_reel_length_cmd`)."""
        self.teams[0].set_reel_length_cmd(length_m)

    def set_reel_tension_cmd(self, tension_n: float) -> None:
        """Tension mode for the first team's reel (see :meth:`Team.set_reel_tension_cmd`)."""
        self.teams[0].set_reel_tension_cmd(tension_n)

    @property
    def reel_mode(self) -> str:
        """The first team's reel mode, ``"length"`` or ``"tension"``."""
        return self.teams[0].reel_mode

    def set_uav_setpoint(self, position_map_xyz, velocity_map_xyz=(0.0, 0.0, 0.0),
                         yaw_rad: float | None = None) -> None:
        """The first team's UAV set point (see :meth:`Team.set_uav_setpoint`)."""
        self.teams[0].set_uav_setpoint(position_map_xyz, velocity_map_xyz, yaw_rad)

    def pin_uav(self, pinned: bool = True) -> None:
        """Weld the first team's UAV to the world where it is, rotors off, or release it."""
        self.teams[0].pin_uav(pinned)

    def tether_floor_contacts(self) -> list[tuple[int, float, float]]:
        """The first team's tether-floor contacts (see :meth:`Team.tether_floor_contacts`)."""
        return self.teams[0].tether_floor_contacts()

    def tether_points(self) -> np.ndarray:
        """The first team's chain nodes in ``map`` [m], (N + 1, 3), reel exit first."""
        return self.teams[0].tether_points()

    def _end_tangent_map(self, pts: np.ndarray) -> np.ndarray:
        return self.teams[0]._end_tangent_map(pts)  # noqa: SLF001

    def read_sensors(self) -> SensorFrame:
        """The first team's noisy sensor readings now."""
        return self.teams[0].read_sensors()

    def ground_truth(self) -> GroundTruth:
        """The first team's true poses and tether state (evaluation only)."""
        return self.teams[0].ground_truth()

    @property
    def reel_length(self) -> float:
        """The first team's reel paid-out length state [m] (true, un-noised)."""
        return self.teams[0].reel_length

    @property
    def uav_setpoint(self) -> np.ndarray:
        """The first team's UAV position set point in ``map`` [m]."""
        return self.teams[0].uav_setpoint

    @property
    def _chain(self):
        return self.teams[0]._chain  # noqa: SLF001

    @property
    def _length_cmd(self) -> float:
        return self.teams[0]._length_cmd  # noqa: SLF001

    # ------------------------------------------------------------------ several teams
    def tether_contacts(self, team_a: int, team_b: int) -> list[tuple[int, int, float]]:
        """Contact points PyBullet reports now between team ``team_a``'s tether segments and team
        ``team_b``'s (indices into :attr:`teams`): ``[(segment of a, segment of b, normal force
        [N]), ...]``. UAV links are left out (see :meth:`Team.tether_body_contacts` for those)."""
        a, b = self.teams[team_a], self.teams[team_b]
        out = []
        for c in self._p.getContactPoints(bodyA=a.tether_body, bodyB=b.tether_body):
            if c[3] == a.uav_link or c[4] == b.uav_link:
                continue
            out.append((int(c[3]), int(c[4]), float(c[9])))
        return out

    def tether_obstacle_contacts(self, team: int = 0) -> list[tuple[int, int, float, float]]:
        """Contacts between a team's tether segments and the world's obstacles (not the floor) now:
        ``[(obstacle index in the world file, segment, normal force [N], friction force [N]), ...]``."""
        t = self.teams[team]
        return [(k, seg, fn, ff) for k, body in enumerate(self._obstacles)
                for seg, fn, ff in t.tether_body_contacts(body)]

    # ------------------------------------------------------------------ stepping
    @property
    def time(self) -> float:
        """Sim time [s]."""
        return self._steps * self._dt_ctrl

    @property
    def control_period(self) -> float:
        """Duration of one :meth:`step` [s]."""
        return self._dt_ctrl

    def step(self) -> None:
        """Advance one control period: every team's controller, reel and wheels update, then the
        physics sub-steps (one world, all teams together)."""
        step = self._step_simulation
        for team in self.teams:
            team.before_physics()
        for _ in range(self._substeps):
            for team in self.teams:
                team.apply_substep()
            step()
            for team in self.teams:
                team.after_substep()
        self._steps += 1
        for team in self.teams:
            team.after_physics()
        if self.viewer is not None:
            self.viewer.maybe_sync()

    def run_for(self, seconds: float) -> None:
        """Step for ``seconds`` [s] of sim time (rounded to whole control periods)."""
        for _ in range(int(round(seconds / self._dt_ctrl))):
            self.step()

    def pre_roll(self, seconds: float, reel_tension_n: float = 0.0) -> None:
        """Let the world come to rest before the run: step ``seconds`` [s] (whole control periods)
        with the commands as they are (the UAV holding its start, the reel its initial length or
        tension), then restart the clock at 0.

        With ``reel_tension_n`` [N] > 0, every reel in length mode winches at that tension while
        the world settles and then holds the length it settled at (length mode again): the slack a
        near-taut tether gets when the UAV settles a centimetre off its start is taken up before
        t = 0, as a crew tensions the tether before take-off.

        A chain built along a curve is not in equilibrium: for its first second or two it swings
        and its tension is not the static one, and an estimator reading it sees a tether that
        no static model explains. A real mission starts with the UAV already hovering. The noise
        streams advance while settling (the run stays deterministic for a seed)."""
        if not (isinstance(seconds, (int, float)) and math.isfinite(seconds) and seconds >= 0):
            raise ValueError(f"pre_roll: expected seconds >= 0, got {seconds!r}")
        if not (isinstance(reel_tension_n, (int, float)) and math.isfinite(reel_tension_n) and reel_tension_n >= 0):
            raise ValueError(f"pre_roll: expected reel_tension_n >= 0 [N], got {reel_tension_n!r}")
        winched = [team for team in self.teams if reel_tension_n > 0 and team.reel_mode == "length"]
        for team in winched:
            team.set_reel_tension_cmd(float(reel_tension_n))
        self.run_for(float(seconds))
        for team in winched:
            team.set_reel_length_cmd(team.reel_length)
        self._steps = 0

    # ------------------------------------------------------------------ GUI
    def camera_target(self) -> tuple[np.ndarray, float]:
        """Where the GUI camera looks: the centroid of the followed team's (or every team's) UGV
        and UAV [m] in ``map``, and a distance [m] that keeps them in view (``SimConfig.gui``)."""
        g = self.config.gui
        teams = self.teams if g.follow_team is None else [self.teams[g.follow_team]]
        pts = []
        for t in teams:
            pts.append(np.array(t.ground_truth_positions()[0]))
            pts.append(np.array(t.ground_truth_positions()[1]))
        pts = np.array(pts)
        centre = pts.mean(axis=0)
        if g.camera_distance_m is not None:
            return centre, float(g.camera_distance_m)
        spread = float(np.max(np.linalg.norm(pts - centre, axis=1)))
        return centre, max(3.0, 2.5 * spread + 1.5)

    def follow_camera(self) -> None:
        """Aim the GUI camera at the team(s) (no-op without a window or with ``follow_camera`` off)."""
        g = self.config.gui
        if self._window is None or not g.follow_camera:
            return
        centre, dist = self.camera_target()
        self._window.resetDebugVisualizerCamera(cameraDistance=dist, cameraYaw=g.camera_yaw_deg,
                                           cameraPitch=g.camera_pitch_deg, cameraTargetPosition=centre.tolist())

    @property
    def gui(self) -> bool:
        """Whether the sim shows itself in a window (:attr:`viewer`, :mod:`marsupial_sim.viewer`)."""
        return self._window is not None

    # ------------------------------------------------------------------ misc
    @property
    def client(self):
        """The PyBullet client the physics runs in (with a window: a private DIRECT client; the
        window's client is ``viewer.client``)."""
        return self._p

    def close(self) -> None:
        """Disconnect the client(s) (idempotent)."""
        for c in (self._p, self._window):
            if c is None:
                continue
            try:
                if c.isConnected():
                    c.disconnect()
            except Exception:  # noqa: BLE001  (a dead server is already closed)
                pass
