"""Plan several marsupial teams in one world so their tethers never cross.

``plan_teams(world, team_specs, ...)`` returns one path per team, all timed together (vertex ``k`` of
every team's path is reached at the same moment; between vertices every team moves on its straight
motion with the same fraction, so the paths can be executed side by side).

Modes (:data:`TEAM_MODES`):

``"joint"`` (tether-aware, the planner's answer)
    The teams are planned together: one OMPL ``CompoundStateSpace`` over every team's UGV
    (``SE2StateSpace``) and UAV (``RealVectorStateSpace(3)``), ``2 N`` subspaces of weight 1. A joint
    state is valid when each team is valid on its own (:class:`~tether_planner.checker.TeamChecker`) and
    the rules between teams hold (:class:`~tether_planner.team_rules.MultiTeamChecker`: UGVs, UAVs,
    UAV-tether and tether-tether clearances); motions by a tether-aware ``MotionValidator`` that checks
    every team's motion and the inter-team rules at the common fractions.
``"sequential"`` (one after the other, tether-aware)
    The teams move one at a time: each team is planned in its own ``SE2 x R^3`` space while the others
    stand still (the teams before it parked at their goals, the ones after it at their starts), with the
    same joint rules (its own and every inter-team rule against the parked teams), so the earlier plans
    are obstacles where they end and the later teams where they wait. The joint path is the teams' paths
    one after the other. Team orders are tried in turn (rotations of the given order) until the budget
    is spent. Valid by construction, but the teams never move at the same time, and a team that must get
    out of the way first and come back later is beyond it (the joint mode handles that).
``"auto"``
    The joint search for the whole budget (the same as ``"joint"``). Measured on random 2- and 3-team
    queries, neither of the cheaper answers tried first before (each team planned alone and the merged
    paths checked, or one team after the other) solved a query the joint search did not solve as fast
    or faster; each only took budget from it (see the planner README, "Several teams").
``"baseline"`` (tether-unaware)
    The same joint space, but no tether rule at all (neither a team's own nor between teams): UGVs and
    UAVs only.
``"one-at-a-time"`` (independent)
    Each team planned alone (:func:`~tether_planner.planning.plan`, tether-aware, ignoring the other
    teams), all started together; each path is timed at the robots' speeds (:data:`UGV_SPEED`,
    :data:`UAV_SPEED`) and the timed paths merged into one joint vertex list.

The UGV goal of each team (when not given) is chosen in team order among the tether-valid poses of
:func:`~tether_planner.planning.ugv_goal_candidates`, the nearest one whose joint goal state with the
teams before is valid. Every mode uses the joint goals of the joint choice, so they compare planners.
The dense independent re-check of a finished joint path (own rules per team, crossings between teams)
is :func:`~tether_planner.team_recheck.recheck_teams`.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from tether_planner.checker import TeamChecker, interpolate_states, wrap_angle
from tether_planner.ompl_setup import PLANNER_NAMES, PYTHON_PLANNERS, install_checks, make_planner, quiet_ompl
from tether_planner.options import TeamModel
from tether_planner.planning import MAX_TIME_BUDGET, PlanRequest, Waypoint, make_waypoints, plan, solve_until, ugv_goal_candidates
from tether_planner.team_rules import TEAM_REASON_TEXT, InterTeamRules, MultiTeamChecker
from tether_planner.world import World

LOG = logging.getLogger(__name__)

TEAM_MODES: tuple[str, ...] = ("joint", "sequential", "auto", "baseline", "one-at-a-time")
#: Speeds used to time one-at-a-time paths [m/s, m/s, rad/s].
UGV_SPEED, UAV_SPEED, UGV_TURN_RATE = 0.5, 1.0, 1.0
#: Most teams one joint problem takes.
MAX_TEAMS = 6
#: Range of range-limited planners as a fraction of the joint space's extent over the number of teams.
RANGE_FRACTION = 0.2
#: Share of the budget each team order of ``"sequential"`` gets in its first round (doubled every round).
SEQUENTIAL_FIRST_SLICE = 0.125
#: Time for the joint path's shortcuts, per team [s].
SIMPLIFY_TIME_PER_TEAM = 0.1


@dataclass(frozen=True)
class TeamSpec:
    """One team's query (``map`` frame).

    Attributes:
        name: team name (``team1`` ...), used in messages.
        ugv_start: UGV start pose ``x, y, yaw`` [m, rad].
        uav_start: UAV start position [m].
        uav_goal: UAV goal position [m].
        ugv_goal: UGV goal pose; None lets the planner choose one (see the module docstring).
    """

    name: str
    ugv_start: tuple[float, float, float]
    uav_start: tuple[float, float, float]
    uav_goal: tuple[float, float, float]
    ugv_goal: tuple[float, float, float] | None = None


@dataclass
class TeamsPlanResult:
    """Outcome of :func:`plan_teams`.

    Attributes:
        status: ``"solved"``, ``"no_solution"``, ``"invalid_start"``, ``"invalid_goal"``,
            ``"interrupted"`` or ``"error"``.
        reason: human-readable explanation (names the team and the rule).
        paths: per team, its waypoints (every team has the same number, reached together).
        teams: team names, in order.
        ugv_goals: the UGV goal of each team.
        solve_time: planner time to the solution [s] (sum over teams for one-at-a-time).
        mode, planner: what was run.
    """

    status: str
    reason: str
    paths: list[list[Waypoint]] = field(default_factory=list)
    teams: list[str] = field(default_factory=list)
    ugv_goals: list[tuple[float, float, float]] = field(default_factory=list)
    solve_time: float = float("nan")
    mode: str = ""
    planner: str = ""

    @property
    def ok(self) -> bool:
        return self.status == "solved"

    def arrays(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(W, N, 3)`` UGV poses and UAV positions of the joint path."""
        g = np.array([[w.ugv for w in p] for p in self.paths], dtype=float).reshape(len(self.paths), -1, 3)
        u = np.array([[w.uav for w in p] for p in self.paths], dtype=float).reshape(len(self.paths), -1, 3)
        return g.transpose(1, 0, 2), u.transpose(1, 0, 2)

    def to_dict(self) -> dict:
        return {"status": self.status, "reason": self.reason, "mode": self.mode, "planner": self.planner,
                "solve_time_s": None if not math.isfinite(self.solve_time) else self.solve_time,
                "teams": [{"name": n, "ugv_goal": list(gl),
                           "waypoints": [{"ugv": list(w.ugv), "uav": list(w.uav), "tether_length": w.tether_length}
                                         for w in p]}
                          for n, gl, p in zip(self.teams, self.ugv_goals, self.paths or [[] for _ in self.teams])]}


class _JointBundle:
    """The OMPL objects of a joint problem and the Python callbacks they hold."""

    def __init__(self, checker: MultiTeamChecker) -> None:
        import ompl.base as ob
        import ompl.geometric as og

        quiet_ompl()
        self.checker = checker
        n = checker.n
        w = checker.world
        m = checker.model
        r_uav = m.uav.radius + m.uav.clearance
        lo = np.asarray(w.bounds_min, float) + r_uav
        hi = np.asarray(w.bounds_max, float) - r_uav
        if np.any(hi <= lo):
            raise ValueError(f"world {w.name!r} is too small for the UAV")
        margin = min(m.ugv.length, m.ugv.width) / 2.0
        space = ob.CompoundStateSpace()
        for _ in range(n):
            se2 = ob.SE2StateSpace()
            b2 = ob.RealVectorBounds(2)
            for i in range(2):
                b2.setLow(i, float(w.bounds_min[i] + margin))
                b2.setHigh(i, float(w.bounds_max[i] - margin))
            se2.setBounds(b2)
            r3 = ob.RealVectorStateSpace(3)
            b3 = ob.RealVectorBounds(3)
            for i in range(3):
                b3.setLow(i, float(lo[i]))
                b3.setHigh(i, float(hi[i]))
            r3.setBounds(b3)
            space.addSubspace(se2, 1.0)
            space.addSubspace(r3, 1.0)
        self.space = space
        self.ss = og.SimpleSetup(space)
        self.si = self.ss.getSpaceInformation()
        self.validity, self.motion_validator = install_checks(self.ss, self.si, self.to_arrays, checker, "joint ")
        self.objective = ob.PathLengthOptimizationObjective(self.si)
        self.objective.setCostThreshold(ob.Cost(float("inf")))
        self.ss.setOptimizationObjective(self.objective)
        self.planner = None

    def to_arrays(self, state) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        n = self.checker.n
        g = np.empty((n, 3))
        u = np.empty((n, 3))
        for i in range(n):
            se2, r3 = state[2 * i], state[2 * i + 1]
            g[i] = (se2.getX(), se2.getY(), se2.getYaw())
            u[i] = (r3[0], r3[1], r3[2])
        return g, u

    def alloc(self, g: NDArray[np.float64], u: NDArray[np.float64]):
        st = self.space.allocState()
        for i in range(self.checker.n):
            se2 = st[2 * i]
            se2.setX(float(g[i, 0]))
            se2.setY(float(g[i, 1]))
            se2.setYaw(float(g[i, 2]))
            r3 = st[2 * i + 1]
            r3[0], r3[1], r3[2] = float(u[i, 0]), float(u[i, 1]), float(u[i, 2])
        return st

    def path_arrays(self, path) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        gs, us = [], []
        for st in path.getStates():
            g, u = self.to_arrays(st)
            gs.append(g)
            us.append(u)
        n = self.checker.n
        return np.array(gs).reshape(-1, n, 3), np.array(us).reshape(-1, n, 3)

    def release(self) -> None:
        self.ss = self.si = self.space = self.motion_validator = self.validity = self.objective = self.planner = None


def _vec3(v, name: str) -> NDArray[np.float64]:
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.shape != (3,) or not np.isfinite(a).all():
        raise ValueError(f"{name}: expected 3 finite numbers, got {v!r}")
    return a


def choose_team_goals(checker: MultiTeamChecker, specs: list[TeamSpec], seed: int = 0
                      ) -> tuple[NDArray[np.float64] | None, str]:
    """UGV goals ``(N, 3)`` for ``specs`` (given ones kept, the others chosen in team order), or
    ``(None, reason)``.

    Team ``k`` takes the nearest tether-valid candidate (:func:`~tether_planner.planning.ugv_goal_candidates`)
    whose goal state is valid with the goals of the teams before it and, preferably, with the starts of the
    teams after it (then the teams can also move one after the other in their order: nobody's goal sits
    where another still waits); without such a candidate, the nearest valid with the earlier goals."""
    full = TeamChecker(checker.world, checker.model, tether_aware=True, check_ugv=True)
    n = len(specs)
    goals = np.zeros((n, 3))
    uav_goals = np.array([s.uav_goal for s in specs], dtype=float)
    g_starts = np.array([s.ugv_start for s in specs], dtype=float)
    u_starts = np.array([s.uav_start for s in specs], dtype=float)
    pair = MultiTeamChecker(checker.world, 2, checker.model, checker.tether_aware, checker.rules)
    for k, s in enumerate(specs):
        if s.ugv_goal is not None:
            cands = np.asarray(s.ugv_goal, dtype=float)[None, :]
        else:
            cands, _ = ugv_goal_candidates(full, s.ugv_start, s.uav_goal, seed=seed + k)
            if cands.shape[0] == 0:
                return None, (f"{s.name}: goal out of tether reach or in collision: no UGV pose keeps its tether "
                              f"valid (max length {checker.model.tether.max_length:.2f} m)")
        cands = cands[:200]
        m = cands.shape[0]
        ok_goals = np.ones(m, dtype=bool)
        ok_starts = np.ones(m, dtype=bool)
        for other in range(n):
            if other == k:
                continue
            og_, ou_ = (goals[other], uav_goals[other]) if other < k else (g_starts[other], u_starts[other])
            g = np.stack([cands, np.broadcast_to(og_, cands.shape)], 1)
            u = np.stack([np.broadcast_to(uav_goals[k], cands.shape), np.broadcast_to(ou_, cands.shape)], 1)
            fine = pair.inter_reasons(g, u) == 0
            if other < k:
                ok_goals &= fine
            else:
                ok_starts &= fine
        pick = np.flatnonzero(ok_goals & ok_starts)
        if pick.size == 0:
            pick = np.flatnonzero(ok_goals)
        if pick.size == 0:
            return None, f"{s.name}: every tether-valid UGV goal conflicts with the goals of the teams before it"
        goals[k] = cands[pick[0]]
    return goals, ""


def plan_teams(world: World, team_specs: list[TeamSpec], model: TeamModel | None = None, planner: str = "RRTConnect",
               time_budget: float = 2.0, mode: str = "joint", rules: InterTeamRules | None = None, seed: int = 0,
               simplify: bool = True, stop: Callable[[], bool] | None = None) -> TeamsPlanResult:
    """Plan every team of ``team_specs`` in ``world`` (see the module docstring).

    Args:
        world: the scene.
        team_specs: the teams' queries (1 to :data:`MAX_TEAMS`).
        model: robots and tether, the same for every team.
        planner: OMPL planner (:data:`~tether_planner.ompl_setup.PLANNER_NAMES`, not GroundGuided).
        time_budget: planning time limit [s] (per team for ``"one-at-a-time"``).
        mode: one of :data:`TEAM_MODES`.
        rules: clearances between teams.
        seed: seed of the UGV goal choice.
        simplify: shortcut the joint path with the same motion validator.
        stop: polled while solving; True ends the solve early.

    Returns:
        A :class:`TeamsPlanResult`; never raises for bad input (``status="error"``, field named).
    """
    names = [s.name for s in team_specs] if isinstance(team_specs, (list, tuple)) else []
    base = TeamsPlanResult(status="error", reason="", teams=names, mode=mode, planner=planner)
    try:
        if not isinstance(team_specs, (list, tuple)) or not 1 <= len(team_specs) <= MAX_TEAMS:
            raise ValueError(f"team_specs: expected 1 to {MAX_TEAMS} teams")
        if len(set(names)) != len(names):
            raise ValueError(f"team names must be unique, got {names}")
        for s in team_specs:
            _vec3(s.ugv_start, f"{s.name}.ugv_start")
            _vec3(s.uav_start, f"{s.name}.uav_start")
            _vec3(s.uav_goal, f"{s.name}.uav_goal")
            if s.ugv_goal is not None:
                _vec3(s.ugv_goal, f"{s.name}.ugv_goal")
        if planner not in PLANNER_NAMES or planner in PYTHON_PLANNERS:
            raise ValueError(f"planner: expected an OMPL planner ({', '.join(p for p in PLANNER_NAMES if p not in PYTHON_PLANNERS)}), "
                             f"got {planner!r}")
        if mode not in TEAM_MODES:
            raise ValueError(f"mode: expected one of {TEAM_MODES}, got {mode!r}")
        if not (isinstance(time_budget, (int, float)) and math.isfinite(time_budget) and 0 < time_budget <= MAX_TIME_BUDGET):
            raise ValueError(f"time_budget: expected 0 < seconds <= {MAX_TIME_BUDGET:g}, got {time_budget!r}")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed: expected an integer >= 0, got {seed!r}")
        rules = rules or InterTeamRules()
    except ValueError as exc:
        base.reason = str(exc)
        return base
    model = model or TeamModel()
    n = len(team_specs)
    truth = MultiTeamChecker(world, n, model, tether_aware=True, rules=rules)
    g0 = np.array([s.ugv_start for s in team_specs], dtype=float)
    u0 = np.array([s.uav_start for s in team_specs], dtype=float)
    code = int(truth.reasons(g0[None], u0[None])[0])
    if code:
        base.status = "invalid_start"
        base.reason = "start invalid: " + truth.explain(g0, u0)
        return base
    goals, why = choose_team_goals(truth, list(team_specs), seed=int(seed))
    if goals is None:
        base.status = "invalid_goal"
        base.reason = why
        return base
    u1 = np.array([s.uav_goal for s in team_specs], dtype=float)
    base.ugv_goals = [tuple(float(x) for x in gl) for gl in goals]
    if int(truth.reasons(goals[None], u1[None])[0]):
        base.status = "invalid_goal"
        base.reason = "goal invalid: " + truth.explain(goals, u1)
        return base
    if mode == "one-at-a-time":
        return _one_at_a_time(world, team_specs, goals, model, planner, time_budget, seed, stop, base, truth)
    if mode == "sequential":
        return _sequential(truth, g0, u0, goals, u1, planner, time_budget, simplify, stop, base)
    checker = truth if mode in ("joint", "auto") else MultiTeamChecker(world, n, model, tether_aware=False, rules=rules)
    bundle = _JointBundle(checker)
    try:
        ss = bundle.ss
        ss.setStartAndGoalStates(bundle.alloc(g0, u0), bundle.alloc(goals, u1))
        bundle.planner = make_planner(planner, bundle.si)
        _scale_range(bundle.planner, bundle.space, n)
        ss.setPlanner(bundle.planner)
        t0 = time.perf_counter()
        try:
            solve_until(ss, time_budget, stop, planner)
        except RuntimeError as exc:
            base.reason = f"OMPL error in {planner}: {exc}"
            return base
        wall = time.perf_counter() - t0
        if not ss.haveExactSolutionPath():
            if stop is not None and stop():
                base.status, base.reason = "interrupted", f"interrupted after {wall:.1f} s"
            else:
                base.status = "no_solution"
                base.reason = f"no joint solution within the {time_budget:g} s budget ({planner}, {mode})"
            return base
        base.solve_time = float(ss.getLastPlanComputationTime() or wall)
        g, u = bundle.path_arrays(ss.getSolutionPath())
        if simplify:
            g, u = shortcut_path(checker, g, u, time.monotonic() + SIMPLIFY_TIME_PER_TEAM * n)
    finally:
        bundle.release()
    base.paths = [make_waypoints(truth.team, g[:, i], u[:, i]) for i in range(n)]
    base.status = "solved"
    base.reason = f"solved by {planner} ({mode if mode != 'auto' else 'auto: joint'}) in {base.solve_time:.3f} s"
    return base


def shortcut_path(checker: MultiTeamChecker, g: NDArray[np.float64], u: NDArray[np.float64], deadline: float
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Greedy shortcuts of a valid joint path ``(W, N, 3)``: from each kept vertex, the farthest later
    vertex reachable by a valid joint motion (:meth:`MultiTeamChecker.motion_valid`, so the tethers stay
    valid); once ``deadline`` (``time.monotonic``) passes, the remaining vertices are kept as they are.

    OMPL's ``PathSimplifier`` runs one full pass whatever its time limit, which costs seconds with a
    joint motion check of several ms; this bounds the time and keeps every motion checked."""
    keep = shortcut_indices(len(g), lambda i, j: checker.motion_valid(g[i], u[i], g[j], u[j]), deadline)
    return g[keep], u[keep]


def shortcut_indices(w: int, motion_ok: Callable[[int, int], bool], deadline: float) -> list[int]:
    """Vertices kept by the greedy shortcuts of a ``w``-vertex path (see :func:`shortcut_path`)."""
    keep = [0]
    i = 0
    while i < w - 1:
        nxt = i + 1
        if time.monotonic() < deadline:
            for j in range(w - 1, i + 1, -1):
                if time.monotonic() >= deadline:
                    break
                if motion_ok(i, j):
                    nxt = j
                    break
        keep.append(nxt)
        i = nxt
    return keep


def _scale_range(planner, space, n: int) -> None:
    """Planners with a range (RRTConnect, RRT*, ...) default to 20 % of the space's extent, which grows
    with the number of teams (OMPL sums the subspaces' extents): keep one team's default step instead, so
    motions stay as short (and as cheap to check) as in single-team planning."""
    if n > 1 and hasattr(planner, "setRange"):
        planner.setRange(RANGE_FRACTION * space.getMaximumExtent() / n)


def segment_durations(ugv: NDArray[np.float64], uav: NDArray[np.float64]) -> NDArray[np.float64]:
    """Duration [s] of each segment of one team's path at :data:`UGV_SPEED`, :data:`UAV_SPEED` and
    :data:`UGV_TURN_RATE` (the slowest robot sets it)."""
    if len(ugv) < 2:
        return np.zeros(0)
    d_ugv = np.hypot(*np.diff(ugv[:, :2], axis=0).T) / UGV_SPEED
    d_yaw = np.abs(wrap_angle(np.diff(ugv[:, 2]))) / UGV_TURN_RATE
    d_uav = np.linalg.norm(np.diff(uav, axis=0), axis=1) / UAV_SPEED
    return np.maximum(np.maximum(d_ugv, d_yaw), d_uav)


def merge_timed_paths(paths: list[tuple[NDArray[np.float64], NDArray[np.float64]]]
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Teams' paths started together, each timed by :func:`segment_durations` (a team waits at its goal
    once there), as one joint vertex list ``(W, N, 3)``, ``(W, N, 3)`` at the union of their vertex times;
    between joint vertices every team still moves on a straight piece of its own motion."""
    times = []
    for g, u in paths:
        times.append(np.concatenate([[0.0], np.cumsum(segment_durations(g, u))]))
    grid = np.unique(np.concatenate(times))
    G = np.empty((grid.size, len(paths), 3))
    U = np.empty_like(G)
    for i, ((g, u), tt) in enumerate(zip(paths, times)):
        for k, t in enumerate(grid):
            j = int(np.searchsorted(tt, t, side="right")) - 1
            if j >= len(g) - 1:
                G[k, i], U[k, i] = g[-1], u[-1]
                continue
            span = tt[j + 1] - tt[j]
            f = 0.0 if span <= 0 else (t - tt[j]) / span
            gi, ui = interpolate_states(g[j], u[j], g[j + 1], u[j + 1], np.array([f]))
            G[k, i], U[k, i] = gi[0], ui[0]
    return G, U


def _plan_alone(world, spec: TeamSpec, ugv_goal, model, planner: str, budget: float, seed: int, stop):
    """One team planned alone (:func:`~tether_planner.planning.plan`, tether-aware, the other
    teams ignored) to its joint UGV goal: the :class:`~tether_planner.planning.PlanResult`."""
    req = PlanRequest(uav_start=tuple(spec.uav_start), uav_goal=tuple(spec.uav_goal), ugv_start=tuple(spec.ugv_start),
                      ugv_goal=tuple(float(x) for x in ugv_goal), kind="marsupial", planner=planner,
                      time_budget=float(budget), seed=int(seed))
    return plan(world, req, model, stop=stop)


def _path_arrays(result) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(W, 3)`` UGV poses and ``(W, 3)`` UAV positions of a one-team plan's waypoints."""
    return np.array([w.ugv for w in result.waypoints]), np.array([w.uav for w in result.waypoints])


def _solved(base: TeamsPlanResult, truth: MultiTeamChecker, G: NDArray[np.float64], U: NDArray[np.float64],
            solve_time: float, reason: str) -> TeamsPlanResult:
    """``base`` filled in with the joint path ``(W, N, 3)``, ``(W, N, 3)`` as one waypoint list per team."""
    base.paths = [make_waypoints(truth.team, G[:, i], U[:, i]) for i in range(G.shape[1])]
    base.solve_time = solve_time
    base.status = "solved"
    base.reason = reason
    return base


def _one_at_a_time(world, specs, goals, model, planner, budget, seed, stop, base: TeamsPlanResult,
                   truth: MultiTeamChecker) -> TeamsPlanResult:
    paths = []
    total = 0.0
    for k, s in enumerate(specs):
        r = _plan_alone(world, s, goals[k], model, planner, budget, seed, stop)
        if not r.ok:
            base.status = "interrupted" if r.status == "interrupted" else "no_solution"
            base.reason = f"{s.name}: {r.reason}"
            return base
        total += r.solve_time
        paths.append(_path_arrays(r))
    G, U = merge_timed_paths(paths)
    return _solved(base, truth, G, U, total,
                   f"each team solved alone by {planner} in {total:.3f} s (not checked against each other)")


class _OneTeamView:
    """One team of a joint problem with the other teams parked: the duck-typed checker
    :func:`~tether_planner.ompl_setup.build_setup` takes (``world``, ``model``, ``state_valid``,
    ``motion_valid`` on one team's arrays), deciding by the joint rules."""

    def __init__(self, checker: MultiTeamChecker, team: int, g: NDArray[np.float64], u: NDArray[np.float64]) -> None:
        self.joint, self.k = checker, team
        self.world, self.model = checker.world, checker.model
        self.g, self.u = g.copy(), u.copy()   # (N, 3) the parked teams (row ``team`` is overwritten)

    def _joint(self, g1: NDArray[np.float64], u1: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        g, u = self.g.copy(), self.u.copy()
        g[self.k], u[self.k] = g1, u1
        return g, u

    def state_valid(self, g1, u1) -> bool:
        return self.joint.state_valid(*self._joint(np.asarray(g1, float), np.asarray(u1, float)))

    def motion_valid(self, ga, ua, gb, ub) -> bool:
        a = self._joint(np.asarray(ga, float), np.asarray(ua, float))
        b = self._joint(np.asarray(gb, float), np.asarray(ub, float))
        return self.joint.motion_valid(a[0], a[1], b[0], b[1])


def _plan_one_team(view: _OneTeamView, g0, u0, g1, u1, planner: str, deadline: float, simplify: bool, stop
                   ) -> tuple[NDArray[np.float64], NDArray[np.float64], float] | None:
    """One team's path with the others parked (``(W, 3)``, ``(W, 3)``, solve time) or None."""
    from tether_planner.ompl_setup import build_setup, make_objective, path_states

    bundle = build_setup(view, "marsupial")
    try:
        ss = bundle.ss
        ss.setStartAndGoalStates(bundle.alloc(g0, u0), bundle.alloc(g1, u1))
        bundle.objective = make_objective("length", bundle)
        ss.setOptimizationObjective(bundle.objective)
        bundle.planner = make_planner(planner, bundle.si)
        ss.setPlanner(bundle.planner)
        left = deadline - time.monotonic()
        if left <= 0:
            return None
        t0 = time.perf_counter()
        solve_until(ss, left, stop, planner)
        if not ss.haveExactSolutionPath():
            return None
        t = float(ss.getLastPlanComputationTime() or time.perf_counter() - t0)
        g, u = path_states(bundle, ss.getSolutionPath())
    finally:
        bundle.release()
    if simplify:
        keep = shortcut_indices(len(g), lambda i, j: view.motion_valid(g[i], u[i], g[j], u[j]),
                                time.monotonic() + SIMPLIFY_TIME_PER_TEAM)
        g, u = g[keep], u[keep]
    return g, u, t


def _order_blocked(truth: MultiTeamChecker, order: list[int], g0, u0, goals, u1) -> int | None:
    """The first team of ``order`` whose start or goal conflicts with the parked teams (None: none does)."""
    g, u = g0.copy(), u0.copy()
    for k in order:
        view = _OneTeamView(truth, k, g, u)
        if not (view.state_valid(g0[k], u0[k]) and view.state_valid(goals[k], u1[k])):
            return k
        g[k], u[k] = goals[k], u1[k]
    return None


def _sequential(truth: MultiTeamChecker, g0, u0, goals, u1, planner: str, budget: float, simplify: bool, stop,
                base: TeamsPlanResult) -> TeamsPlanResult:
    """One team after the other (see the module docstring). The team orders (rotations) whose starts and
    goals fit the parked teams are tried in rounds, each order planned afresh, each team of it within a
    slice of the budget that doubles every round (:data:`SEQUENTIAL_FIRST_SLICE` of it in the first), so
    an order whose first team cannot get through the parked ones does not use up the budget of the
    others."""
    n = truth.n
    deadline = time.monotonic() + float(budget)
    t_start = time.perf_counter()
    why = "no team order found within the budget"
    orders = []
    for shift in range(n):
        order = [(k + shift) % n for k in range(n)]
        blocked = _order_blocked(truth, order, g0, u0, goals, u1)
        if blocked is not None:
            why = f"{base.teams[blocked]} cannot start or end with the others parked (order {[base.teams[i] for i in order]})"
            continue
        orders.append(order)
    slice_ = SEQUENTIAL_FIRST_SLICE * float(budget) if len(orders) > 1 else float(budget)
    while orders and time.monotonic() < deadline and not (stop is not None and stop()):
        for order in orders:
            g, u = g0.copy(), u0.copy()
            joint_g, joint_u = [g.copy()], [u.copy()]
            for k in order:
                view = _OneTeamView(truth, k, g, u)
                team_deadline = min(deadline, time.monotonic() + slice_)
                got = _plan_one_team(view, g0[k], u0[k], goals[k], u1[k], planner, team_deadline, simplify, stop)
                if got is None:
                    why = f"{base.teams[k]} found no path with the others parked (order {[base.teams[i] for i in order]})"
                    break
                for gk, uk in zip(got[0][1:], got[1][1:]):
                    g[k], u[k] = gk, uk
                    joint_g.append(g.copy())
                    joint_u.append(u.copy())
            else:
                t = time.perf_counter() - t_start
                return _solved(base, truth, np.array(joint_g), np.array(joint_u), t,
                               f"solved one team after the other ({', '.join(base.teams[i] for i in order)}) by "
                               f"{planner} in {t:.3f} s")
            if time.monotonic() >= deadline or (stop is not None and stop()):
                break
        slice_ *= 2.0
    base.status = "interrupted" if stop is not None and stop() else "no_solution"
    base.reason = why
    return base


def reason_text(code: int) -> str:
    """Text of an inter-team code (:data:`~tether_planner.team_rules.TEAM_REASON_TEXT`)."""
    return TEAM_REASON_TEXT.get(int(code), f"code {code}")
