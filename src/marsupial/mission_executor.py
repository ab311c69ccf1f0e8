"""The mission timeline as a pure class (no ROS): what the executor node commands, and when.

:class:`MissionExecutor` takes inputs through ``on_*()`` methods (odometry, the localizer's
estimate, the planner's answers) and returns, from ``step(t)``, the commands of that instant
(:class:`ExecutorOutput`), like :class:`marsupial.navigation.controller.NavigationController`.
The node (:mod:`marsupial.executor_node`) only turns messages into calls and outputs into
messages.

What it does (see :mod:`marsupial.executor_node` for the topics):

- the UGV route: a turn-then-drive waypoint follower (:func:`follow_waypoint`) on the odometry,
  the ``map`` waypoints converted into ``odom`` with the UGV start pose (a team's ``ugv.start``, else the world's; where odometry
  starts, :func:`marsupial_core.frames.odom_in_map`), so odometry drift shows as route error;
- the UAV: the active target, reel-frame targets moving with the carrier (odometry and reel
  mount), rate-limited at ``uav.max_speed`` [m/s] so set points never jump. Open loop: the set
  point for the sim's controller, and in ``length`` mode the reel command that follows it.
  Closed loop (``uav.closed_loop`` or planned goals): the target for the navigation node, and each
  planned goal once for the planner, with :class:`GoalTracker` bookkeeping (retries, timeouts);
- the reel: a constant tension in ``tension`` mode.

Points: targets are UAV centres; ``/uav/pose`` is the tether attachment point
(:mod:`marsupial_core.frames` converts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from marsupial_core import frames
from marsupial_core import transforms as tf
from marsupial_core.transforms import wrap_angle
from marsupial_core.world import World

from marsupial.mission import Mission
from marsupial.navigation.position_mode import SetpointCorrector, SetpointCorrectorParams

#: exit code of a mission whose planning failed
EXIT_PLAN_FAILED = 3
#: topic the navigation node's direct-goal input is remapped to in closed-loop missions
HOLD_TOPIC = "/navigation/hold"
#: after a planned goal the route waits at most this long [s] for the UAV to be back on target
RETURN_WAIT_S = 30.0
#: an estimate whose position standard deviation is above this is not used [m]
MAX_ESTIMATE_SIGMA_M = 0.3
#: ... and is released when the UAV is this close [m] to its target
RETURN_TOLERANCE_M = 0.3


def setpoint_rate_limiter(max_speed: float) -> SetpointCorrector:
    """A pure rate limiter [m/s] on set points: navigation's corrector with no correction gains."""
    return SetpointCorrector(SetpointCorrectorParams(kp=0.0, ki=0.0, max_rate=max_speed))


class GoalTracker:
    """Bookkeeping of one planned goal: attempts, the planner's answer, failure (pure, no ROS).

    Args:
        retries: re-plans allowed after a failed attempt.
        answer_timeout: [s] without an answer after sending = failure.
        retry_delay: [s] between a failed attempt and the next one.
    """

    def __init__(self, retries: int, answer_timeout: float, retry_delay: float = 1.0) -> None:
        self.retries, self.answer_timeout, self.retry_delay = retries, answer_timeout, retry_delay
        self.attempts = 0
        self.sent_at: float | None = None
        self.state = "pending"      # pending | waiting | planned | failed
        self.reason = ""
        self.last_error = ""
        self._retry_at: float | None = None

    def due(self, t: float) -> bool:
        """True when the goal must be (re)sent at time ``t`` [s]."""
        if self.state == "pending":
            return self._retry_at is None or t >= self._retry_at
        return False

    def sent(self, t: float) -> None:
        """The goal went out at ``t`` [s]."""
        self.attempts += 1
        self.sent_at = t
        self.state = "waiting"

    def answer(self, t: float, ok: bool, message: str) -> None:
        """The planner answered at ``t`` [s]: OK or ERROR with ``message``."""
        if self.state != "waiting":
            return
        if ok:
            self.state, self.reason = "planned", message
            return
        self.last_error = message
        if self.attempts > self.retries:
            self.state = "failed"
            self.reason = f"planner failed {self.attempts} time(s): {message}"
        else:
            self.state, self._retry_at = "pending", t + self.retry_delay

    def check_timeout(self, t: float) -> None:
        """Fail when the planner has not answered within ``answer_timeout``."""
        if self.state == "waiting" and self.sent_at is not None and t - self.sent_at > self.answer_timeout:
            self.state = "failed"
            self.reason = f"no answer from the planner within {self.answer_timeout:g} s" + (
                f" (last error: {self.last_error})" if self.last_error else "")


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
    err = wrap_angle(math.atan2(dy, dx) - yaw)
    w = max(-max_turn, min(max_turn, gains.k_w * err))
    v = 0.0 if abs(err) > gains.turn_in_place else min(max_speed, gains.k_v * dist) * math.cos(err)
    return v, w, False


@dataclass
class ExecutorOutput:
    """Commands of one :meth:`MissionExecutor.step` (None = nothing to send).

    Attributes:
        cmd_vel: ``(v [m/s], w [rad/s])`` for ``/ugv/cmd_vel``.
        uav_cmd: open-loop UAV set point (centre) in ``odom`` [m], for ``/uav/cmd``.
        hold: closed-loop UAV target (centre) in ``odom`` [m], for the navigation node.
        goal: ``(position [m], frame)`` of a planned goal to send now (``map`` or ``odom``).
        length_cmd: reel length [m]; tension_cmd: reel tension set point [N].
        failed: the mission failed in this step (:attr:`MissionExecutor.failure` says why).
        info, warnings: log lines of this step.
    """

    cmd_vel: tuple[float, float] | None = None
    uav_cmd: np.ndarray | None = None
    hold: np.ndarray | None = None
    goal: tuple[np.ndarray, str] | None = None
    length_cmd: float | None = None
    tension_cmd: float | None = None
    failed: bool = False
    info: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)


class MissionExecutor:
    """A mission's timeline, stepped in sim time (pure; see the module docstring).

    Args:
        mission: the validated mission.
        world: its world (for the UGV start pose, i.e. where ``odom`` is in ``map``, unless the
            mission's ``ugv.start`` says it).
    """

    def __init__(self, mission: Mission, world: World) -> None:
        self.mission = mission
        # odom starts at the UGV's start pose: the team's ugv.start, else the world's
        self.odom_in_map = frames.odom_in_map(mission.ugv_start(world))
        self.mount = frames.reel_mount(mission.reel_mount.xyz, mission.reel_mount.rpy)
        map_to_odom = tf.invert(*self.odom_in_map)
        self.route_odom: list[tuple[float, float]] = []
        for x, y in mission.ugv.route:
            p = tf.transform_point(*map_to_odom, [x, y, 0.0])
            self.route_odom.append((float(p[0]), float(p[1])))
        self.next_wp = 0
        self.odom: tuple[np.ndarray, np.ndarray] | None = None
        self.estimate: np.ndarray | None = None   # the UAV centre in odom from /uav/pose [m]
        self.pose_seen = False                     # a /uav/pose arrived (trusted or not)
        self.started = False
        self.done = False
        self.failure: str | None = None
        self.limiter = setpoint_rate_limiter(mission.uav_max_speed)
        self.schedule = mission.schedule()
        pl = mission.planner
        self.goal_trackers = [GoalTracker(pl.retries, pl.answer_timeout) for _ in mission.goals]
        self.active_goal: int | None = None
        #: goals whose sending waits for the first /uav/pose and /ugv/odom (said once each)
        self.goals_held: set[int] = set()
        self.hold_from_estimate = False
        # after a planned goal the UGV waits (at most RETURN_WAIT_S) until the UAV is back on target
        self.wait_for_uav = False
        self.wait_until = 0.0

    # ------------------------------------------------------------------ inputs
    def on_odom(self, position, quaternion) -> None:
        """Carrier odometry: ``base_link`` in ``odom`` (position [m], quaternion xyzw)."""
        self.odom = (np.asarray(position, dtype=float), np.asarray(quaternion, dtype=float))

    def on_reel_mount(self, translation, quaternion) -> None:
        """The carrier's ``/ugv/reel_mount`` (``base_link -> reel``, [m], xyzw): replaces the
        mission file's mount, so the executor places the reel where the carrier says it is."""
        self.mount = (np.asarray(translation, dtype=float), np.asarray(quaternion, dtype=float))

    def on_uav_pose(self, attachment_odom, covariance=None) -> None:
        """The localizer's ``/uav/pose`` (the tether attachment point in ``odom`` [m]); with its
        ``covariance`` (the message's 6x6 list or 3x3 [m^2]) an estimate whose position standard
        deviation exceeds :data:`MAX_ESTIMATE_SIGMA_M` is left out (the localizer says it does not
        know where the UAV is; set points are not started from it)."""
        self.pose_seen = True
        if covariance is not None:
            c = np.asarray(covariance, dtype=float).reshape(-1)
            cov = c.reshape(6, 6)[:3, :3] if c.size == 36 else c.reshape(3, 3)
            if not (np.all(np.isfinite(cov)) and float(np.trace(cov)) <= MAX_ESTIMATE_SIGMA_M ** 2):
                return
        self.estimate = frames.centre_from_attachment(attachment_odom)

    def on_planner_status(self, t: float, ok: bool, message: str) -> str | None:
        """The planner's diagnostic (status ``planner``) at ``t`` [s]; returns a log line, or None
        when no planned goal is active."""
        if self.active_goal is None:
            return None
        self.goal_trackers[self.active_goal].answer(t, ok, message)
        return f"goal {self.active_goal} planned: {message}" if ok else f"goal {self.active_goal}: planner: {message}"

    # ------------------------------------------------------------------ helpers
    def carrier_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """``base_link`` in ``odom``: odometry, or the start (identity) before the first message."""
        return self.odom if self.odom is not None else (np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))

    def active_item(self, t: float) -> tuple[str, int]:
        """``("target" | "goal", index)`` active at ``t`` [s]."""
        kind, idx = "target", 0
        for t0, k, i in self.schedule:
            if t0 <= t:
                kind, idx = k, i
        return kind, idx

    def to_odom(self, position, frame: str, reel_in_odom) -> np.ndarray:
        """A mission position in ``frame`` (map | odom | reel) -> ``odom`` [m]."""
        if frame == frames.REEL:
            return tf.transform_point(*reel_in_odom, position)
        if frame == frames.ODOM:
            return np.asarray(position, dtype=float)
        return tf.transform_point(*tf.invert(*self.odom_in_map), position)

    def exit_code(self) -> int | None:
        """0 once the mission is done, :data:`EXIT_PLAN_FAILED` once it failed, else None."""
        if self.failure is not None:
            return EXIT_PLAN_FAILED
        return 0 if self.done else None

    def status(self, t: float) -> tuple[int, str, dict[str, object]]:
        """Diagnostic ``(level 0..2, message, values)`` at ``t`` [s]."""
        if self.failure is not None:
            level, message = 2, f"failed: {self.failure}"
        elif self.done:
            level, message = 0, "done"
        elif self.odom is None:
            level, message = 1, "no /ugv/odom yet"
        else:
            level, message = 0, "running"
        kind, idx = self.active_item(t)
        values: dict[str, object] = {
            "mission": self.mission.name, "sim_time": f"{t:.2f}", "duration": self.mission.duration,
            "waypoint": f"{min(self.next_wp, len(self.route_odom))}/{len(self.route_odom)}",
            "uav_target" if kind == "target" else "uav_goal": idx}
        for i, tr in enumerate(self.goal_trackers):
            values[f"goal.{i}"] = f"{tr.state} after {tr.attempts} attempt(s)" + (f": {tr.reason}" if tr.reason else "")
        return level, message, values

    # ------------------------------------------------------------------ step
    def step(self, t: float) -> ExecutorOutput:
        """The commands at sim time ``t`` [s] (nothing before the first clock tick, ``t <= 0``)."""
        out = ExecutorOutput()
        if t <= 0.0:
            return out  # no /clock yet (the sim is paused or not up)
        self.started = True
        if self.failure is not None:
            return out
        m = self.mission
        if t >= m.duration:
            out.cmd_vel = (0.0, 0.0)
            if not self.done:
                out.info.append(f"mission complete at t = {t:.2f} s")
            self.done = True
            return out
        base = self.carrier_pose()
        kind, idx = self.active_item(t)
        # UGV route (parked while a planned goal is active: the plan assumed it parked)
        if self.route_odom or not m.planned:
            v = w = 0.0
            waiting = kind == "goal" or (self.wait_for_uav and t < self.wait_until)
            if self.next_wp < len(self.route_odom) and not waiting:
                v, w, reached = follow_waypoint(base[0][0], base[0][1], tf.yaw_of(base[1]),
                                                self.route_odom[self.next_wp], m.ugv.max_speed, m.ugv.max_turn_rate)
                if reached:
                    out.info.append(f"waypoint {self.next_wp} reached at t = {t:.2f} s")
                    self.next_wp += 1
            out.cmd_vel = (float(v), float(w))
        reel_in_odom = frames.reel_in_odom(base, self.mount)
        tether = m.tether
        if tether.mode == "tension":
            out.tension_cmd = float(tether.tension)
        if m.uses_navigation:
            self.active_goal = idx if kind == "goal" else None
            if kind == "target":
                target = m.targets[idx]
                p_odom = self.to_odom(target.position, target.frame, reel_in_odom)
                if self.hold_from_estimate and self.estimate is not None:
                    # back from a planned goal: move off from where the UAV is, not from the old target
                    self.limiter.reset(keep_setpoint=False)
                    self.limiter.start_from(self.estimate)
                    self.hold_from_estimate = False
                    self.wait_for_uav, self.wait_until = True, t + RETURN_WAIT_S
                cmd = self.limiter.update(t, p_odom, p_odom)
                if self.wait_for_uav and not cmd.moving and (
                        self.estimate is None or float(np.linalg.norm(self.estimate - p_odom)) < RETURN_TOLERANCE_M):
                    self.wait_for_uav = False
                out.hold = cmd.setpoint
            else:
                self.hold_from_estimate = True
                self._drive_goal(t, idx, reel_in_odom, out)
            return out
        # open loop: the sim's controller flies the (rate-limited) set point
        target = m.targets[idx]
        p_odom = self.to_odom(target.position, target.frame, reel_in_odom)
        sp = self.limiter.update(t, p_odom, p_odom).setpoint
        out.uav_cmd = sp
        if tether.mode == "length":
            # the tether ends at the UAV's attachment point, not at its centre (the set point)
            p_reel = frames.attachment_from_centre(tf.transform_point(*tf.invert(*reel_in_odom), sp))
            out.length_cmd = float(np.linalg.norm(p_reel)) * (1.0 + tether.slack) + tether.extra
        return out

    def _drive_goal(self, t: float, idx: int, reel_in_odom, out: ExecutorOutput) -> None:
        tracker = self.goal_trackers[idx]
        goal = self.mission.goals[idx]
        if tracker.due(t) and not (self.pose_seen and self.odom is not None):
            # the planner plans from the UAV's and the UGV's poses, which reach it on the same topics
            # as here: sent before they arrive (start-up, a slow machine), the goal would only fail
            # an attempt with "no /uav/pose received yet"
            if idx not in self.goals_held:
                self.goals_held.add(idx)
                missing = " or ".join(n for n, seen in (("/uav/pose", self.pose_seen),
                                                        ("/ugv/odom", self.odom is not None)) if not seen)
                out.info.append(f"goal {idx} held at t = {t:.2f} s until {missing} arrives")
        elif tracker.due(t):
            if goal.frame == frames.MAP:
                out.goal = (np.asarray(goal.position, dtype=float), frames.MAP)
            else:
                out.goal = (self.to_odom(goal.position, goal.frame, reel_in_odom), frames.ODOM)
            tracker.sent(t)
            out.info.append(f"goal {idx} sent to the planner (attempt {tracker.attempts}) at t = {t:.2f} s")
        tracker.check_timeout(t)
        if tracker.state == "failed":
            self.failure = f"goal {idx} {list(goal.position)} ({goal.frame}): {tracker.reason}"
            out.failed = True
            out.cmd_vel = (0.0, 0.0)
