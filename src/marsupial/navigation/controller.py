"""The navigation controller behind the ROS node, as a pure class (no rclpy).

It holds the latest inputs (UAV estimate in ``odom`` and in ``reel``, UGV odometry, goal, planned
paths, tether length schedule) and, on each :meth:`NavigationController.step`, returns the
commands: UAV position set point (``odom``), reel length command, UGV velocity.

Modes:
    ``position``: the set point is corrected until the localizer's estimate sits on the target
        (:class:`~marsupial.navigation.position_mode.SetpointCorrector`).
    ``tether``: the paper's Eq. 21 navigation: PID loops on chord length, elevation and azimuth
        of the reel-frame estimate (:class:`~marsupial.navigation.tether_nav.TetherNavigator`);
        the reel pays out the desired arc length.

The target is the goal, or, while a ``/uav/path`` is being followed, the path tracker's carrot;
the reel then follows the planner's tether length schedule when there is one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from marsupial_core import transforms as tf

from marsupial.navigation.path_follow import PurePursuit, PurePursuitParams, UavPathParams, UavPathTracker
from marsupial.navigation.position_mode import SetpointCorrector, SetpointCorrectorParams
from marsupial.navigation.tether_nav import (TensionTrim, TensionTrimParams, TetherNavigator, TetherNavParams,
                                             catenary_reel_length, catenary_reel_tension)

MODES = ("position", "tether")
#: where the reel length command comes from in position mode (see NavControllerParams)
LENGTH_SOURCES = ("schedule", "catenary")


@dataclass(frozen=True)
class NavControllerParams:
    """Options of :class:`NavigationController`.

    Attributes:
        mode: ``"position"`` or ``"tether"``.
        corrector: set-point correction loop (position mode; bounds in ``odom``).
        tether_nav: the three PID loops (tether mode).
        pursuit: UGV pure pursuit.
        uav_path: UAV carrot tracker.
        reel_mount_xyz: reel exit point in ``base_link`` [m].
        command_reel: publish a reel length command at all.
        length_slack: fraction of extra tether over the desired arc length when no schedule
            is given [-].
        horizontal_tension: assumed horizontal tether tension for the desired arc length [N].
        length_source: where the reel length comes from in ``position`` mode: ``"schedule"`` (the
            planner's lengths while a path that carries them is followed, else the arc below) or
            ``"catenary"`` (always the arc of the general catenary through the reel and the
            tether's end at the current target (the carrot along a path), at ``horizontal_tension``, times
            ``1 + length_slack``: a length-mode reel on the design catenary to wherever the UAV is
            sent, as the paper's navigation drives its reel to Eq. 18's arc).
        tension_trim: with ``length_source`` ``"catenary"``, the load cell's correction of that
            arc (:class:`~marsupial.navigation.tether_nav.TensionTrim`, off at ``gain`` 0): the
            reel tension is brought to the design catenary's reel tension, since a centimetre
            between the target and the UAV moves a near-taut tether's tension by a decade.
        tether_offset: the tether's attachment point relative to the UAV centre the set points
            are for, in ``odom`` [m] (the arc ends there; a few centimetres of length matter at
            light tension).
        stale_timeout: an input older than this is not used [s].
        max_estimate_sigma: an estimate whose position standard deviation ``sqrt(trace C)``
            exceeds this is not used, as if it had not come [m] (a slack or grounded tether, a UAV
            that is not hovering: the localizer says it does not know; the loop holds rather than
            follow it). ``math.inf`` uses every estimate.
    """

    mode: str = "position"
    corrector: SetpointCorrectorParams = field(default_factory=SetpointCorrectorParams)
    tether_nav: TetherNavParams = field(default_factory=TetherNavParams)
    pursuit: PurePursuitParams = field(default_factory=PurePursuitParams)
    uav_path: UavPathParams = field(default_factory=UavPathParams)
    reel_mount_xyz: tuple[float, float, float] = (0.0, 0.0, 0.45)
    command_reel: bool = True
    length_slack: float = 0.05
    horizontal_tension: float = 1.0
    length_source: str = "schedule"
    tension_trim: TensionTrimParams = field(default_factory=TensionTrimParams)
    tether_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    stale_timeout: float = 0.5
    max_estimate_sigma: float = 0.3

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"NavControllerParams.mode must be one of {MODES}, got {self.mode!r}")
        if not (self.length_slack >= 0 and self.stale_timeout > 0):
            raise ValueError("NavControllerParams: length_slack must be >= 0 and stale_timeout > 0")
        if not self.max_estimate_sigma > 0:
            raise ValueError("NavControllerParams: max_estimate_sigma must be > 0 [m]")
        if self.length_source not in LENGTH_SOURCES:
            raise ValueError(f"NavControllerParams.length_source must be one of {LENGTH_SOURCES}, "
                             f"got {self.length_source!r}")
        if self.length_source == "catenary" and not self.horizontal_tension > 0:
            raise ValueError("NavControllerParams: length_source 'catenary' needs horizontal_tension > 0 [N]")


@dataclass(frozen=True)
class NavOutput:
    """Commands of one step (None = do not publish this one).

    Attributes:
        uav_setpoint: UAV position set point in ``odom`` [m].
        uav_velocity: velocity feed-forward in ``odom`` [m/s].
        length_cmd: reel length command [m].
        ugv_cmd: ``(linear [m/s], angular [rad/s])``.
        status: ``{name: message}`` for diagnostics; ``level`` 0 OK, 1 WARN, 2 ERROR.
        level: worst diagnostic level.
    """

    uav_setpoint: np.ndarray | None
    uav_velocity: np.ndarray | None
    length_cmd: float | None
    ugv_cmd: tuple[float, float] | None
    status: dict[str, str]
    level: int


class NavigationController:
    """See the module docstring. Feed inputs with the ``on_*`` methods, then call :meth:`step`."""

    def __init__(self, params: NavControllerParams | None = None) -> None:
        self.params = params or NavControllerParams()
        p = self.params
        self.corrector = SetpointCorrector(p.corrector)
        self.tether_nav = TetherNavigator(p.tether_nav)
        self.pursuit = PurePursuit(p.pursuit)
        self.uav_tracker = UavPathTracker(p.uav_path)
        self.tension_trim = TensionTrim(p.tension_trim)
        self._mount = np.asarray(p.reel_mount_xyz, float)
        self.goal_odom: np.ndarray | None = None
        self._pose: tuple[float, np.ndarray] | None = None        # (stamp, xyz odom)
        self._pose_reel: tuple[float, np.ndarray] | None = None   # (stamp, xyz reel)
        self._odom: tuple[float, float, float, float] | None = None  # (stamp, x, y, yaw)
        self._following_uav_path = False
        self._ugv_active = False
        self._last_target: np.ndarray | None = None
        #: estimates left out for a standard deviation above ``max_estimate_sigma``
        self.untrusted_estimates = 0

    # ------------------------------------------------------------------ inputs
    def _trusted(self, covariance) -> bool:
        if covariance is None:
            return True
        c = np.asarray(covariance, float).reshape(-1)
        cov = c.reshape(6, 6)[:3, :3] if c.size == 36 else c.reshape(3, 3)
        sigma = math.sqrt(max(float(np.trace(cov)), 0.0)) if np.all(np.isfinite(cov)) else math.inf
        if sigma > self.params.max_estimate_sigma:
            self.untrusted_estimates += 1
            return False
        return True

    def on_uav_pose(self, stamp: float, position_odom, covariance=None) -> None:
        """Localizer estimate in ``odom`` [m] at ``stamp`` [s]; ``covariance`` (3x3 [m^2], or the
        message's 6x6 row-major list) optional: an estimate less certain than
        ``max_estimate_sigma`` is counted and left out."""
        if self._trusted(covariance):
            self._pose = (stamp, np.asarray(position_odom, float).reshape(3))

    def on_uav_pose_reel(self, stamp: float, position_reel, covariance=None) -> None:
        """Localizer estimate in the ``reel`` frame [m] (tether mode); ``covariance`` as for
        :meth:`on_uav_pose`."""
        if self._trusted(covariance):
            self._pose_reel = (stamp, np.asarray(position_reel, float).reshape(3))

    def on_odom(self, stamp: float, x: float, y: float, yaw: float) -> None:
        """UGV odometry ``odom -> base_link`` [m, m, rad]."""
        self._odom = (stamp, float(x), float(y), float(yaw))

    def on_reel_tension(self, stamp: float, tension_n: float) -> None:
        """The reel's load cell [N] at ``stamp`` [s] (``/tether/state``), for the tension trim."""
        self.tension_trim.on_tension(stamp, tension_n)

    def on_goal(self, position, frame: str = "odom") -> None:
        """A new UAV goal [m] in ``odom`` (or ``map``, taken as ``odom``) or ``reel``.

        Raises:
            ValueError: non-finite goal, or a ``reel`` goal before any odometry.
        """
        pos = np.asarray(position, float).reshape(3)
        if not np.all(np.isfinite(pos)):
            raise ValueError(f"goal must be finite, got {pos}")
        if frame == "reel":
            reel = self.reel_pose_odom()
            if reel is None:
                raise ValueError("a goal in frame 'reel' needs UGV odometry first")
            pos = reel[0] + reel[1] @ pos
        self.goal_odom = pos
        self._following_uav_path = False

    def on_uav_path(self, points_odom, lengths=None) -> None:
        """A planned UAV path ``(N, 3)`` in ``odom`` [m] and optional length schedule [m]."""
        pts = np.asarray(points_odom, float)
        self.uav_tracker.set_path(pts, lengths)
        self.goal_odom = pts[-1].copy()
        self._following_uav_path = True

    def on_length_schedule(self, lengths) -> None:
        """The planner's tether length schedule for the current UAV path [m]."""
        if self.uav_tracker.has_path:
            self.uav_tracker.set_schedule(lengths)

    def on_ugv_path(self, points_odom_xy) -> None:
        """A planned UGV path ``(N, 2)`` in ``odom`` [m] (empty: stop)."""
        pts = np.asarray(points_odom_xy, float)
        if pts.size == 0:
            self._ugv_active = False
            return
        self.pursuit.set_path(pts[:, :2])
        self._ugv_active = True

    def on_reel_mount(self, xyz) -> None:
        """The reel exit point in ``base_link`` [m] (the carrier's ``/ugv/reel_mount``); replaces
        :attr:`NavControllerParams.reel_mount_xyz`."""
        mount = np.asarray(xyz, dtype=float).reshape(-1)
        if mount.shape != (3,) or not np.all(np.isfinite(mount)):
            raise ValueError(f"reel mount must be 3 finite numbers [m], got {xyz!r}")
        self._mount = mount

    # ------------------------------------------------------------------ frames
    def reel_pose_odom(self) -> tuple[np.ndarray, np.ndarray] | None:
        """Reel position [m] and rotation in ``odom`` from the latest odometry (level carrier)."""
        if self._odom is None:
            return None
        _, x, y, yaw = self._odom
        R = tf.quat_to_matrix(tf.quat_from_yaw(yaw))
        return np.array([x, y, 0.0]) + R @ self._mount, R

    def _fresh(self, item, stamp: float):
        if item is None or stamp - item[0] > self.params.stale_timeout:
            return None
        return item[1]

    # ------------------------------------------------------------------ step
    def step(self, stamp: float) -> NavOutput:
        """Commands at time ``stamp`` [s]."""
        p = self.params
        status: dict[str, str] = {}
        if self.untrusted_estimates:
            status["untrusted_estimates"] = str(self.untrusted_estimates)
        level = 0
        ugv_cmd = None
        if self._ugv_active and self._odom is not None:
            _, x, y, yaw = self._odom
            if stamp - self._odom[0] > p.stale_timeout:
                ugv_cmd = (0.0, 0.0)
                status["ugv"] = "odometry stale: stopped"
                level = max(level, 1)
            else:
                cmd = self.pursuit.update(x, y, yaw)
                ugv_cmd = (cmd.linear, cmd.angular)
                status["ugv"] = cmd.status
                if cmd.done:
                    self._ugv_active = False
        if self.goal_odom is None:
            status["uav"] = "no goal"
            return NavOutput(None, None, None, ugv_cmd, status, level)

        est = self._fresh(self._pose, stamp)
        velocity = np.zeros(3)
        length_cmd: float | None = None
        target = self.goal_odom
        if self._following_uav_path:
            track = self.uav_tracker.update(stamp, est if est is not None else np.full(3, np.nan))
            target = track.setpoint if np.all(np.isfinite(track.setpoint)) else self.goal_odom
            velocity = track.velocity
            if math.isfinite(track.length_cmd) and p.length_source == "schedule":
                length_cmd = track.length_cmd
            status["uav_path"] = track.status
        if self._last_target is None or not np.allclose(target, self._last_target, atol=0.05):
            # a new target: the correction learnt for the old one is kept (it is mostly the
            # localizer's bias near there); only a jump of the goal resets it
            if self._last_target is not None and np.linalg.norm(target - self._last_target) > 0.5:
                self.corrector.reset()
        self._last_target = target.copy()
        reel = self.reel_pose_odom()

        if p.mode == "position":
            if p.corrector.max_rate is not None and not self.corrector.has_setpoint and est is not None:
                self.corrector.start_from(est)   # rate limited: move off from where the UAV is
            cmd = self.corrector.update(stamp, target, est if est is not None else np.full(3, np.nan))
            setpoint = cmd.setpoint
            status["uav"] = cmd.status if est is not None else "no fresh /uav/pose: set point held"
            if est is None or cmd.status != "ok":
                level = max(level, 1)
            if length_cmd is None and reel is not None:
                # the UAV is brought to the target (the corrector moves the set point until the
                # estimate is there), so the tether ends at the target's attachment point
                end = target + np.asarray(p.tether_offset, float)
                target_reel = reel[1].T @ (end - reel[0])
                length_cmd = catenary_reel_length(target_reel, p.horizontal_tension, p.length_slack)
                if p.length_source == "catenary" and p.tension_trim.gain > 0:
                    trim = self.tension_trim.update(
                        stamp, catenary_reel_tension(target_reel, p.horizontal_tension))
                    length_cmd += trim
                    status["tension_trim_m"] = f"{trim:+.3f}"
        else:
            if reel is None:
                status["uav"] = "tether mode needs /ugv/odom: no command"
                return NavOutput(None, None, None, ugv_cmd, status, 2)
            target_reel = reel[1].T @ (target - reel[0])
            est_reel = self._fresh(self._pose_reel, stamp)
            nav = self.tether_nav.update(stamp, target_reel,
                                         est_reel if est_reel is not None else np.full(3, np.nan),
                                         horizontal_tension=p.horizontal_tension)
            setpoint = reel[0] + reel[1] @ nav.setpoint_reel
            velocity = velocity + reel[1] @ nav.velocity_reel
            if length_cmd is None:
                length_cmd = nav.reel_length_cmd
            status["uav"] = nav.status if est_reel is not None else "no fresh /uav/pose_reel: corrections held"
            if est_reel is None or nav.status != "ok":
                level = max(level, 1)
            setpoint = self.corrector.clamp(setpoint)
        if est is not None:
            status["estimate_to_target_m"] = f"{float(np.linalg.norm(est - target)):.3f}"
        return NavOutput(setpoint, velocity, length_cmd if p.command_reel else None, ugv_cmd, status, level)
