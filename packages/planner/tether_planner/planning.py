"""Plan a tethered UAV (and its carrier) from a start to a goal: the planner's main entry point.

``plan(world, request)`` checks the start and the goal, picks the UGV goal pose when only the UAV
goal is given (marsupial problems), runs an OMPL planner for a time budget, simplifies the path with
the same tether-aware motion validator, and returns waypoints with tether lengths. Failures come
back as a :class:`PlanResult` with ``status`` and a human-readable ``reason``, never as exceptions.

With ``TetherOptions.length_rule = "planned"`` the tether length is a planning variable
(:mod:`tether_planner.length_variable`): the start's and the goal's lengths are
``PlanRequest.tether_start`` / ``tether_goal`` when given, otherwise chosen (the ``slack`` rule's length
when valid, else the valid candidate nearest to it); without ``tether_goal`` the goal is a region over
the length (OMPL ``GoalStates``: up to :data:`GOAL_LENGTHS` valid lengths of the goal state). The
waypoints carry the planned lengths, whose changes respect the reel's pay-out rate.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tether_planner.world import World

from tether_planner.checker import REASON_TEXT, Reason, TeamChecker, TeamModel, interpolate_states
from tether_planner.ground_bound import shortest_ground_path
from tether_planner.guided import ground_guided_path
from tether_planner.length_variable import choose_lengths, length_candidates, payout_rates, valid_lengths
from tether_planner.ompl_setup import (OBJECTIVES, PLANNER_NAMES, PROBLEM_KINDS, PYTHON_PLANNERS, TeamCostWeights,
                                       build_setup, make_objective, make_planner, path_lengths, path_states)

LOG = logging.getLogger(__name__)

MODES: tuple[str, ...] = ("tether-aware", "baseline")
#: Largest accepted planning time budget [s] (about 31 years: "until stopped"). OMPL's timed termination
#: turns the budget into a nanosecond clock deadline that overflows near 1e10 s (the solve returned at once
#: with no solution); 1e9 s stays well inside it.
MAX_TIME_BUDGET: float = 1e9
#: Most goal lengths of a ``planned`` goal region (``PlanRequest.tether_goal`` not given).
GOAL_LENGTHS: int = 4


@dataclass(frozen=True)
class PlanRequest:
    """One planning query.

    Attributes:
        uav_start: UAV start position in ``map`` [m].
        uav_goal: UAV goal position in ``map`` [m].
        ugv_start: UGV start pose ``x, y, yaw`` [m, rad] (parked there for ``kind="uav"``).
        ugv_goal: UGV goal pose; None lets :func:`choose_ugv_goal` pick one (marsupial only).
        kind: ``"uav"`` (reel fixed) or ``"marsupial"`` (UGV and UAV planned together).
        planner: OMPL planner name (see :data:`~tether_planner.ompl_setup.PLANNER_NAMES`).
        time_budget: planning time limit [s].
        mode: ``"tether-aware"`` or ``"baseline"`` (tether ignored while planning, checked after).
        simplify: shortcut the path (tether-aware motion checks keep it valid).
        simplify_time: time limit for simplification [s].
        optimize: False stops optimizing planners at their first solution (time to first solution);
            True lets them use the whole budget.
        seed: RNG seed for the UGV goal choice.
        objective: ``"length"`` (OMPL path length in the state-space metric) or ``"team"``
            (:class:`~tether_planner.ompl_setup.TeamCostWeights`: UGV and UAV path length, tether pay-out).
        weights: weights of the ``"team"`` objective (None: the defaults).
        reference: also compute the UGV's shortest ground path
            (:func:`~tether_planner.ground_bound.shortest_ground_path`) to report the UGV path against.
        tether_start: paid-out tether length at the start [m] (``length_rule="planned"`` only; None:
            chosen, see the module docstring).
        tether_goal: paid-out tether length at the goal [m] (``"planned"`` only; None: a goal region
            over the valid lengths).
    """

    uav_start: tuple[float, float, float]
    uav_goal: tuple[float, float, float]
    ugv_start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    ugv_goal: tuple[float, float, float] | None = None
    kind: str = "marsupial"
    planner: str = "RRTConnect"
    time_budget: float = 1.0
    mode: str = "tether-aware"
    simplify: bool = True
    simplify_time: float = 0.2
    optimize: bool = False
    seed: int = 0
    objective: str = "length"
    weights: TeamCostWeights | None = None
    reference: bool = False
    tether_start: float | None = None
    tether_goal: float | None = None


@dataclass(frozen=True)
class Waypoint:
    """One path vertex: UGV pose [m, rad], UAV position [m], planned paid-out tether length [m] (the
    length rule's, or with ``length_rule="planned"`` the planner's own length variable)."""

    ugv: tuple[float, float, float]
    uav: tuple[float, float, float]
    tether_length: float


@dataclass
class PlanResult:
    """Outcome of :func:`plan`.

    Attributes:
        status: ``"solved"``, ``"no_solution"`` (none within the budget), ``"invalid_start"``,
            ``"invalid_goal"``, ``"goal_out_of_reach"``, ``"tether_invalid"`` (baseline path whose
            tether fails the check), ``"interrupted"`` (``stop`` before a solution) or ``"error"``
            (bad request).
        reason: human-readable explanation (names the rule and the box that failed).
        waypoints: path vertices with tether lengths (empty unless a path was found).
        planner, mode, kind: what was run.
        solve_time: time to the planner's solution [s] (NaN without one).
        path_length: UAV path length [m] (NaN without a path).
        max_tether_length: largest tether length along the path [m].
        ugv_goal: the UGV goal pose used.
        ugv_path_length: UGV plan path length [m] (NaN without a path; 0 when parked).
        ugv_reference_length: length of the UGV's shortest ground path between its start and goal
            positions [m] (:mod:`~tether_planner.ground_bound`; NaN unless requested or not found).
        cost: the path's cost in the request's objective (NaN without a path).
        length_rule: the tether length rule planned with (``TetherOptions.length_rule``).
        max_payout_rate: largest pay-out or reel-in rate the path needs between waypoints [m/s], at the
            robots' nominal speeds (``"planned"`` only; NaN otherwise).
    """

    status: str
    reason: str
    waypoints: list[Waypoint] = field(default_factory=list)
    planner: str = ""
    mode: str = ""
    kind: str = ""
    solve_time: float = float("nan")
    path_length: float = float("nan")
    max_tether_length: float = float("nan")
    ugv_goal: tuple[float, float, float] | None = None
    ugv_path_length: float = float("nan")
    ugv_reference_length: float = float("nan")
    cost: float = float("nan")
    length_rule: str = ""
    max_payout_rate: float = float("nan")

    @property
    def ok(self) -> bool:
        """True when a tether-valid path was found."""
        return self.status == "solved"

    def to_dict(self) -> dict:
        """JSON-friendly dictionary."""
        return {
            "status": self.status, "reason": self.reason, "planner": self.planner, "mode": self.mode,
            "kind": self.kind, "solve_time_s": _nan_none(self.solve_time),
            "path_length_m": _nan_none(self.path_length),
            "max_tether_length_m": _nan_none(self.max_tether_length),
            "ugv_goal": list(self.ugv_goal) if self.ugv_goal is not None else None,
            "ugv_path_length_m": _nan_none(self.ugv_path_length),
            "ugv_reference_length_m": _nan_none(self.ugv_reference_length),
            "ugv_length_ratio": _nan_none(self.ugv_path_length / self.ugv_reference_length)
            if self.ugv_reference_length > 0 else None,
            "cost": _nan_none(self.cost),
            "length_rule": self.length_rule,
            "max_payout_rate_m_s": _nan_none(self.max_payout_rate),
            "waypoints": [{"ugv": list(w.ugv), "uav": list(w.uav), "tether_length": w.tether_length}
                          for w in self.waypoints],
        }


def _nan_none(x: float) -> float | None:
    return None if not math.isfinite(x) else float(x)


def _vec(v: ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.shape != (n,):
        raise ValueError(f"{name}: expected {n} numbers, got {list(a)}")
    if not np.isfinite(a).all():
        raise ValueError(f"{name}: expected finite numbers, got {list(a)}")
    return a


def ugv_goal_candidates(checker: TeamChecker, ugv_start: ArrayLike, uav_goal: ArrayLike,
                        samples: int = 400, seed: int = 0) -> tuple[NDArray[np.float64], int]:
    """Every valid UGV goal pose from which the UAV goal is valid (tether included), nearest first.

    Candidates: the UGV start pose first (no driving), then poses sampled on a disc around the UAV
    goal's ground projection (radius up to the tether reach), headed from the start toward the
    candidate. When none of those is valid and the disc reaches outside the world (a long tether in a
    small world: most samples land outside the bounds), ``samples`` more are drawn uniformly in the
    part of the disc inside the world's plan bounds, so a reachable goal is not reported out of reach.

    With ``length_rule="planned"`` a pose is valid when some candidate length makes the goal valid
    (:func:`~tether_planner.length_variable.choose_lengths`) and the disc's radius is the full reach
    ``max_length``.

    Returns:
        ``((M, 3) valid poses sorted by plan distance to the UGV start, reason code of the start pose)``.
    """
    g0 = np.asarray(ugv_start, dtype=float)
    goal = np.asarray(uav_goal, dtype=float)
    rng = np.random.default_rng(seed)
    reach = checker.model.tether.max_length
    height = max(goal[2] - checker.model.ugv.reel_offset[2], 0.0)
    planned = checker.model.tether.planned
    # candidates within the reach of the uncapped slack rule, as before the rule was capped at the
    # maximum length: the benchmark's queries (which use this choice) stay the same
    if not planned:
        reach = reach / (1.0 + checker.model.tether.slack)
    r_max = math.sqrt(reach ** 2 - height ** 2) if reach > height else 0.0
    r = r_max * np.sqrt(rng.uniform(0.0, 1.0, samples))
    phi = rng.uniform(-math.pi, math.pi, samples)
    cand = np.empty((samples + 1, 3))
    cand[0] = g0
    cand[1:, 0] = goal[0] + r * np.cos(phi)
    cand[1:, 1] = goal[1] + r * np.sin(phi)
    codes = _goal_codes(checker, _headed(cand, g0), np.broadcast_to(goal, cand.shape), planned)
    ok = np.flatnonzero(codes == 0)
    if ok.size == 0 and samples > 0 and r_max > 0:
        lo, hi = checker.bounds_min[:2], checker.bounds_max[:2]
        box_lo = np.maximum(lo, goal[:2] - r_max)
        box_hi = np.minimum(hi, goal[:2] + r_max)
        if np.all(box_hi > box_lo) and (np.any(box_lo > goal[:2] - r_max) or np.any(box_hi < goal[:2] + r_max)):
            xy = rng.uniform(box_lo, box_hi, (4 * samples, 2))
            xy = xy[np.hypot(xy[:, 0] - goal[0], xy[:, 1] - goal[1]) <= r_max][:samples]
            extra = np.zeros((xy.shape[0], 3))
            extra[:, :2] = xy
            extra = _headed(extra, g0)
            ecodes = _goal_codes(checker, extra, np.broadcast_to(goal, extra.shape), planned)
            cand = np.vstack([cand[:1], extra])
            codes = np.concatenate([codes[:1], ecodes])
            ok = np.flatnonzero(codes == 0)
    cand = _headed(cand, g0)
    dist = np.hypot(cand[ok, 0] - g0[0], cand[ok, 1] - g0[1])
    order = ok[np.argsort(dist, kind="stable")]
    return cand[order].copy(), int(codes[0])


def _goal_codes(checker: TeamChecker, ugv: NDArray[np.float64], uav: NDArray[np.float64], planned: bool
                ) -> NDArray[np.int_]:
    """Reason codes of goal states (``(K, 3)`` each): the rule's (``checker.reasons``), and with the
    planned length the best over the candidate lengths for the states whose tether fails with the rule's."""
    codes = checker.reasons(ugv, uav)
    if planned:
        redo = np.flatnonzero(codes >= int(Reason.TETHER_TOO_LONG))
        if redo.size:
            codes[redo] = choose_lengths(checker, ugv[redo], uav[redo])[1]
    return codes


def _headed(cand: NDArray[np.float64], g0: NDArray[np.float64]) -> NDArray[np.float64]:
    """Candidates (row 0 the start pose, kept) headed from the start toward each of them [rad]."""
    out = np.array(cand, dtype=float)
    out[0] = g0
    out[1:, 2] = np.arctan2(out[1:, 1] - g0[1], out[1:, 0] - g0[0])
    return out


def choose_ugv_goal(checker: TeamChecker, ugv_start: ArrayLike, uav_goal: ArrayLike,
                    samples: int = 400, seed: int = 0) -> tuple[NDArray[np.float64] | None, int]:
    """Pick a UGV goal pose from which the UAV goal is valid (tether included): the valid candidate of
    :func:`ugv_goal_candidates` nearest to the UGV start.

    Returns:
        ``(pose or None, reason code of the start-pose candidate)``; None when no candidate is valid.
    """
    poses, code = ugv_goal_candidates(checker, ugv_start, uav_goal, samples=samples, seed=seed)
    if poses.shape[0] == 0:
        return None, code
    return poses[0].copy(), code


def plan(world: World, request: PlanRequest, model: TeamModel | None = None,
         stop: Callable[[], bool] | None = None) -> PlanResult:
    """Plan ``request`` in ``world``; see the module docstring.

    Args:
        world: the scene.
        request: the query (units in :class:`PlanRequest`).
        model: robots and tether (defaults of :class:`~tether_planner.model.TeamModel`).
        stop: polled while OMPL solves; returning True ends the solve early (Ctrl-C in the CLI), the
            result is then ``"interrupted"`` (or the best path so far with ``optimize``).

    Returns:
        A :class:`PlanResult`; ``status`` says whether and why it failed.
    """
    base = PlanResult(status="error", reason="", planner=request.planner, mode=request.mode, kind=request.kind)
    try:
        uav_start = _vec(request.uav_start, 3, "uav_start")
        uav_goal = _vec(request.uav_goal, 3, "uav_goal")
        ugv_start = _vec(request.ugv_start, 3, "ugv_start")
        ugv_goal_req = None if request.ugv_goal is None else _vec(request.ugv_goal, 3, "ugv_goal")
        if request.planner not in PLANNER_NAMES:
            raise ValueError(f"planner: unknown {request.planner!r}; known: {', '.join(PLANNER_NAMES)}")
        if request.kind not in PROBLEM_KINDS:
            raise ValueError(f"kind: expected one of {PROBLEM_KINDS}, got {request.kind!r}")
        if request.mode not in MODES:
            raise ValueError(f"mode: expected one of {MODES}, got {request.mode!r}")
        if request.objective not in OBJECTIVES:
            raise ValueError(f"objective: expected one of {OBJECTIVES}, got {request.objective!r}")
        if not (isinstance(request.time_budget, (int, float)) and math.isfinite(request.time_budget)
                and 0 < request.time_budget <= MAX_TIME_BUDGET):
            raise ValueError(f"time_budget: expected 0 < seconds <= {MAX_TIME_BUDGET:g}, got {request.time_budget!r}")
        if isinstance(request.seed, bool) or not isinstance(request.seed, (int, np.integer)) or request.seed < 0:
            raise ValueError(f"seed: expected an integer >= 0, got {request.seed!r}")
        t = (model or TeamModel()).tether
        for name in ("tether_start", "tether_goal"):
            v = getattr(request, name)
            if v is None:
                continue
            if not t.planned:
                raise ValueError(f"{name}: a planned tether length needs length_rule='planned' "
                                 f"(got {t.length_rule!r})")
            if isinstance(v, bool) or not (isinstance(v, (int, float, np.floating)) and math.isfinite(v)
                                           and t.min_length <= v <= t.max_length):
                raise ValueError(f"{name}: expected {t.min_length:g} <= metres <= {t.max_length:g}, got {v!r}")
    except ValueError as exc:
        base.reason = str(exc)
        return base
    model = model or TeamModel()
    base.length_rule = model.tether.length_rule
    planned = model.tether.planned
    aware = TeamChecker(world, model, tether_aware=True, check_ugv=request.kind == "marsupial")
    full = TeamChecker(world, model, tether_aware=True, check_ugv=True)
    # --- start ---
    length_start = None
    if not planned:
        code = Reason(int(full.reasons(ugv_start, uav_start)[0]))
    elif request.tether_start is not None:
        length_start = float(request.tether_start)
        code = Reason(int(full.reasons(ugv_start, uav_start, lengths=length_start)[0]))
    else:
        chosen, codes = choose_lengths(full, ugv_start[None, :], uav_start[None, :])
        length_start, code = float(chosen[0]), Reason(int(codes[0]))
    if code != Reason.OK and (request.mode == "tether-aware" or code < Reason.TETHER_TOO_LONG):
        base.status = "invalid_start"
        base.reason = "start in collision: " + (
            _no_length_text(full, ugv_start, uav_start) if planned and request.tether_start is None
            else full.explain(ugv_start, uav_start, lengths=length_start))
        return base
    # --- goal ---
    if request.kind == "uav":
        ugv_goal = ugv_start
    elif ugv_goal_req is not None:
        ugv_goal = ugv_goal_req
    else:
        # The goal pose is part of the query, not of the planner: both modes use the tether-aware choice.
        picked, code0 = choose_ugv_goal(full, ugv_start, uav_goal, seed=request.seed)
        if picked is None:
            # say why: the UAV goal itself, or the tether from every candidate pose
            uav_only = TeamChecker(world, model, tether_aware=False, check_ugv=False)
            ucode = Reason(int(uav_only.reasons(ugv_start, uav_goal)[0]))
            if ucode != Reason.OK:
                base.status = "invalid_goal"
                base.reason = "goal in collision: " + REASON_TEXT[ucode]
            else:
                base.status = "goal_out_of_reach"
                base.reason = ("goal out of tether reach: no UGV pose sampled within reach and inside the world "
                               f"keeps the tether valid (max length {model.tether.max_length:.2f} m; the start "
                               f"pose: {REASON_TEXT[Reason(code0)]})")
            return base
        ugv_goal = picked
    base.ugv_goal = tuple(float(x) for x in ugv_goal)
    goal_lengths: list[float] = []
    if not planned:
        gcode = Reason(int(aware.reasons(ugv_goal, uav_goal)[0]))
    elif request.tether_goal is not None:
        goal_lengths = [float(request.tether_goal)]
        gcode = Reason(int(aware.reasons(ugv_goal, uav_goal, lengths=goal_lengths[0])[0]))
    else:
        goal_lengths = valid_lengths(aware, ugv_goal, uav_goal, most=GOAL_LENGTHS)
        chosen, codes = choose_lengths(aware, ugv_goal[None, :], uav_goal[None, :])
        gcode = Reason(int(codes[0]))
        if not goal_lengths:
            goal_lengths = [float(chosen[0])]
    if gcode != Reason.OK and (request.mode == "tether-aware" or gcode < Reason.TETHER_TOO_LONG):
        base.status = "goal_out_of_reach" if gcode == Reason.TETHER_TOO_LONG else "invalid_goal"
        prefix = "goal out of tether reach: " if gcode == Reason.TETHER_TOO_LONG else "goal invalid: "
        base.reason = prefix + (
            _no_length_text(aware, ugv_goal, uav_goal) if planned and request.tether_goal is None
            else aware.explain(ugv_goal, uav_goal, lengths=goal_lengths[0] if planned else None))
        return base
    # --- plan ---
    checker = aware if request.mode == "tether-aware" else \
        TeamChecker(world, model, tether_aware=False, check_ugv=request.kind == "marsupial")
    bundle = build_setup(checker, request.kind, parked_ugv=ugv_start)
    ss, si = bundle.ss, bundle.si
    bundle.ugv_start, bundle.uav_start, bundle.ugv_goal, bundle.uav_goal = ugv_start, uav_start, ugv_goal, uav_goal
    if planned:
        bundle.length_start, bundle.length_goal = length_start, goal_lengths[0]
        set_goal_lengths(bundle, bundle.alloc(ugv_start, uav_start), goal_lengths)
    else:
        ss.setStartAndGoalStates(bundle.alloc(ugv_start, uav_start), bundle.alloc(ugv_goal, uav_goal))
    bundle.objective = make_objective(request.objective, bundle, first_solution=not request.optimize,
                                      weights=request.weights)
    ss.setOptimizationObjective(bundle.objective)
    bundle.planner = make_planner(request.planner, si, bundle)
    ss.setPlanner(bundle.planner)
    if request.reference and request.kind == "marsupial":
        ref = shortest_ground_path(full, ugv_start, ugv_goal)
        base.ugv_reference_length = ref.length if ref is not None else float("nan")
    try:
        return _solve(bundle, request, checker, full, base, stop)
    finally:
        del ss, si
        bundle.release()


def _no_length_text(checker: TeamChecker, ugv: NDArray[np.float64], uav: NDArray[np.float64]) -> str:
    """Why no candidate length makes a state valid (``length_rule="planned"``): the reasons with the
    slack rule's length and with the tautest candidate [m]."""
    if int(checker.reasons(ugv, uav, with_tether=False)[0]) != 0:
        return checker.explain(ugv, uav)
    cand = length_candidates(np.array([float(np.linalg.norm(uav - checker.reel_positions(ugv)[0]))]),
                             checker.tether_lengths(checker.reel_positions(ugv), uav[None, :]), checker.model)[0]
    t = checker.model.tether
    return (f"no tether length up to {t.max_length:.2f} m is valid (the slack rule's {cand[0]:.2f} m: "
            f"{checker.explain(ugv, uav, lengths=cand[0])}; nearly taut {cand[1]:.2f} m: "
            f"{checker.explain(ugv, uav, lengths=cand[1])})")


def set_goal_lengths(bundle, start, lengths: list[float]) -> None:
    """Set ``start`` (an OMPL state) and the goal of a ``planned`` bundle: one goal state of length
    ``lengths[0]`` [m], or with several lengths a goal region over them (OMPL ``GoalStates`` of the
    goal pose and position at each length; kept on the bundle)."""
    import ompl.base as ob

    ss = bundle.ss
    if len(lengths) < 2 or not hasattr(ob, "GoalStates"):  # (bindings without GoalStates: the first length)
        ss.setStartAndGoalStates(start, bundle.alloc(bundle.ugv_goal, bundle.uav_goal, lengths[0]))
        return
    region = ob.GoalStates(bundle.si)
    for L in lengths:
        region.addState(bundle.alloc(bundle.ugv_goal, bundle.uav_goal, L))
    ss.setStartState(start)
    ss.setGoal(region)
    bundle.goal = region


#: Planners that evaluate the termination condition from their own threads (PRM's roadmap thread): a
#: Python termination condition can deadlock them, so they get OMPL's own timed one and ignore ``stop``.
THREADED_PLANNERS: tuple[str, ...] = ("PRM", "PRMstar")


def solve_until(ss, budget: float, stop: Callable[[], bool] | None = None, planner: str = ""):
    """``ss.solve`` for ``budget`` seconds [s] (at most :data:`MAX_TIME_BUDGET`, where OMPL's clock
    deadline stays far from overflowing), ended early when ``stop()`` turns True.

    With ``stop`` the deadline is kept here (``time.monotonic``) and polled with ``stop`` by OMPL through a
    Python ``PlannerTerminationCondition``; not for :data:`THREADED_PLANNERS`, which get the plain budget."""
    if stop is None or planner in THREADED_PLANNERS:
        return ss.solve(float(budget))
    import ompl.base as ob

    deadline = time.monotonic() + float(budget)
    return ss.solve(ob.PlannerTerminationCondition(lambda: bool(stop()) or time.monotonic() >= deadline))


def _solve(bundle, request: PlanRequest, checker: TeamChecker, full: TeamChecker, base: PlanResult,
           stop: Callable[[], bool] | None = None) -> PlanResult:
    import ompl.geometric as og

    ss = bundle.ss
    t0 = time.perf_counter()
    guided = None
    try:
        if request.planner in PYTHON_PLANNERS:
            # runs outside OMPL's solve and keeps its own path (handing a Python-made path to a
            # ProblemDefinition crashes the nanobind wheels when both are freed)
            ss.setup()
            guided = ground_guided_path(bundle, bundle.ugv_start, bundle.uav_start, bundle.ugv_goal,
                                        bundle.uav_goal, float(request.time_budget))
        else:
            solve_until(ss, request.time_budget, stop, request.planner)
    except RuntimeError as exc:  # OMPL reports setup problems as exceptions
        base.reason = f"OMPL error in {request.planner}: {exc}"
        return base
    wall = time.perf_counter() - t0
    solved = guided is not None if request.planner in PYTHON_PLANNERS else ss.haveExactSolutionPath()
    if not solved and stop is not None and stop():
        base.status = "interrupted"
        base.reason = f"interrupted after {wall:.1f} s ({request.planner}, {request.mode})"
        return base
    if not solved:
        base.status = "no_solution"
        base.reason = f"no solution within the {request.time_budget:g} s budget ({request.planner}, {request.mode})"
        base.solve_time = float("nan")
        return base
    if guided is not None:
        base.solve_time = wall
        path = guided
        raw_ugv, raw_uav = path_states(bundle, path)
        raw_len = path_lengths(bundle, path)
        if request.simplify:
            og.PathSimplifier(bundle.si, ss.getProblemDefinition().getGoal(), bundle.objective).simplify(
                path, float(request.simplify_time))
    else:
        base.solve_time = float(ss.getLastPlanComputationTime() or wall)
        raw_ugv, raw_uav = path_states(bundle, ss.getSolutionPath())
        raw_len = path_lengths(bundle, ss.getSolutionPath())
        if request.simplify:
            ss.simplifySolution(float(request.simplify_time))
        path = ss.getSolutionPath()
    ugv_path, uav_path = path_states(bundle, path)
    len_path = path_lengths(bundle, path)
    if request.simplify and not path_valid(checker, ugv_path, uav_path, lengths=len_path):
        LOG.warning("simplified path failed the motion check; keeping the raw path")
        ugv_path, uav_path, len_path = raw_ugv, raw_uav, raw_len
    base.waypoints = make_waypoints(full, ugv_path, uav_path, len_path)
    if len_path is not None and len(len_path) > 1:
        base.max_payout_rate = float(payout_rates(full.model, ugv_path, uav_path, len_path).max())
    base.path_length = float(np.linalg.norm(np.diff(uav_path, axis=0), axis=1).sum())
    base.ugv_path_length = float(np.hypot(*np.diff(ugv_path[:, :2], axis=0).T).sum())
    base.cost = float(path.cost(bundle.objective).value())
    base.max_tether_length = max((w.tether_length for w in base.waypoints), default=float("nan"))
    base.status = "solved"
    base.reason = f"solved by {request.planner} in {base.solve_time:.3f} s"
    if request.mode == "baseline" and not path_valid(full, ugv_path, uav_path, lengths=len_path):
        base.status = "tether_invalid"
        base.reason = "baseline path found but its tether is invalid: " + first_failure(full, ugv_path, uav_path,
                                                                                         lengths=len_path)
    return base


def path_valid(checker: TeamChecker, ugv: NDArray[np.float64], uav: NDArray[np.float64],
               resolution: float | None = None, lengths: ArrayLike | None = None) -> bool:
    """True if every vertex and every motion of the path is valid for ``checker``; ``lengths``
    ``(W,)`` [m] the vertices' planned tether lengths (None: the rule's)."""
    L = None if lengths is None else np.asarray(lengths, dtype=float).reshape(-1)
    if len(ugv) == 0 or not bool(checker.valid(ugv[:1], uav[:1], lengths=None if L is None else L[:1])[0]):
        return False
    if L is None:
        return all(checker.motion_valid(ugv[i], uav[i], ugv[i + 1], uav[i + 1], resolution)
                   for i in range(len(ugv) - 1))
    return all(checker.motion_valid(ugv[i], uav[i], ugv[i + 1], uav[i + 1], resolution,
                                    length_a=L[i], length_b=L[i + 1])
               for i in range(len(ugv) - 1))


def first_failure(checker: TeamChecker, ugv: NDArray[np.float64], uav: NDArray[np.float64],
                  lengths: ArrayLike | None = None) -> str:
    """Describe the first invalid state along a path (for messages); ``lengths`` ``(W,)`` [m] the
    vertices' planned tether lengths (None: the rule's), whose changes must also respect the reel's
    pay-out rate."""
    L = None if lengths is None else np.asarray(lengths, dtype=float).reshape(-1)
    for i in range(len(ugv) - 1):
        ends = None if L is None else (L[i], L[i + 1])
        if ends is not None and checker.tether_aware and not checker.payout_ok(ugv[i], uav[i], ugv[i + 1], uav[i + 1],
                                                                               *ends):
            limit = checker.model.tether.payout_rate * checker.motion_duration(ugv[i], uav[i], ugv[i + 1], uav[i + 1])
            return (f"segment {i}: the tether length changes by {abs(ends[1] - ends[0]):.2f} m, more than the reel's "
                    f"{limit:.2f} m at {checker.model.tether.payout_rate:g} m/s")
        n = checker.motion_steps(ugv[i], uav[i], ugv[i + 1], uav[i + 1], None, *(ends or (None, None)))
        t = np.arange(0, n + 1, dtype=float) / max(n, 1)
        g, u = interpolate_states(ugv[i], uav[i], ugv[i + 1], uav[i + 1], t)
        lt = None if ends is None else ends[0] + (ends[1] - ends[0]) * t
        codes = checker.reasons(g, u, lengths=lt)
        bad = np.flatnonzero(codes != 0)
        if bad.size:
            j = int(bad[0])
            return (f"segment {i} at {t[j]:.2f} (UAV at {np.round(u[j], 2).tolist()}): "
                    + checker.explain(g[j], u[j], lengths=None if lt is None else lt[j]))
    return "none"


def make_waypoints(checker: TeamChecker, ugv: NDArray[np.float64], uav: NDArray[np.float64],
                   lengths: ArrayLike | None = None) -> list[Waypoint]:
    """Waypoints with the planned tether length of each state [m]: ``lengths`` ``(W,)`` [m] when
    given (the planned length variable), otherwise the checker's length rule."""
    if lengths is None:
        lengths = checker.tether_lengths(checker.reel_positions(ugv), uav)
    return [Waypoint(tuple(float(x) for x in g), tuple(float(x) for x in u), float(L))
            for g, u, L in zip(ugv, uav, np.asarray(lengths, dtype=float).reshape(-1))]


def densify(checker: TeamChecker, waypoints: list[Waypoint], step: float = 0.25) -> list[Waypoint]:
    """Insert states along each segment so consecutive waypoints are at most ``step`` apart [m].

    The inserted states lie on the planned (checked) motions; their tether lengths follow the rule,
    or with ``length_rule="planned"`` are interpolated linearly between the waypoints' lengths (as
    the planner checked them).
    """
    if len(waypoints) < 2:
        return list(waypoints)
    planned = checker.model.tether.planned
    ugv = np.array([w.ugv for w in waypoints])
    uav = np.array([w.uav for w in waypoints])
    lens = np.array([w.tether_length for w in waypoints])
    out_g, out_u, out_l = [ugv[:1]], [uav[:1]], [lens[:1]]
    for i in range(len(waypoints) - 1):
        n = checker.motion_steps(ugv[i], uav[i], ugv[i + 1], uav[i + 1], resolution=step,
                                 length_a=lens[i] if planned else None, length_b=lens[i + 1] if planned else None)
        t = np.arange(1, max(n, 1) + 1, dtype=float) / max(n, 1)
        g, u = interpolate_states(ugv[i], uav[i], ugv[i + 1], uav[i + 1], t)
        out_g.append(g)
        out_u.append(u)
        out_l.append(lens[i] + (lens[i + 1] - lens[i]) * t)
    return make_waypoints(checker, np.vstack(out_g), np.vstack(out_u), np.concatenate(out_l) if planned else None)
