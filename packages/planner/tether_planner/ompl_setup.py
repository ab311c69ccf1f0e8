"""OMPL state spaces, validity checker and tether-aware motion validator (OMPL 2.x nanobind API).

Two problems:

``"uav"``
    UAV only, reel fixed (UGV parked at its start pose). State space ``R^3`` (UAV position in
    ``map`` [m]), bounded by the world bounds shrunk by the UAV radius and clearance.
``"marsupial"``
    UGV and UAV together: compound space ``SE(2) x R^3`` (UGV ``x, y, yaw`` + UAV position),
    subspace weights 1 and 1. The tether joins them at every state and along every motion.

With the length rules ``slack`` and ``tapered`` the tether length is not a state dimension: it follows
from each state by the rule of :class:`~tether_planner.options.TetherOptions` (a path's length schedule
is a function of its states). With ``length_rule="planned"`` the UAV part gains one dimension, the
paid-out length ``L`` [m] in ``[min_length, max_length]``: ``R^4`` (UAV x, y, z, L) instead of
``R^3`` in both problems; OMPL interpolates it linearly like the position, and the checks use it
(:mod:`tether_planner.length_variable`). OMPL samples the length uniformly over its bounds (the
OMPL 2.0.1 bindings cannot install a Python state sampler that would draw it near each state's chord).

Objectives (:data:`OBJECTIVES`): ``"length"`` (OMPL's path length in the space's metric) and ``"team"``
(:class:`TeamCostWeights`). ``GroundGuided`` (:mod:`tether_planner.guided`) is a Python planner run
outside OMPL's ``solve`` (:data:`PYTHON_PLANNERS`).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tether_planner.checker import TeamChecker

LOG = logging.getLogger(__name__)

#: Planner names accepted everywhere (OMPL geometric planners).
PLANNER_NAMES: tuple[str, ...] = ("RRTConnect", "RRTstar", "BITstar", "PRMstar", "InformedRRTstar", "RRT", "PRM",
                                  "GroundGuided")
#: Planners written in Python (not OMPL's own): the benchmark runs them outside ``ompl.tools.Benchmark``.
PYTHON_PLANNERS: tuple[str, ...] = ("GroundGuided",)
DEFAULT_PLANNERS: tuple[str, ...] = ("RRTConnect", "RRTstar", "BITstar", "PRMstar")
PROBLEM_KINDS: tuple[str, ...] = ("uav", "marsupial")
#: Optimization objectives: ``"length"`` (OMPL's path length in the state space's metric) and
#: ``"team"`` (:class:`TeamCostWeights`: UGV and UAV path length and tether pay-out).
OBJECTIVES: tuple[str, ...] = ("length", "team")


@dataclass(frozen=True)
class TeamCostWeights:
    """Weights of the ``"team"`` objective; the cost of a straight motion ``a -> b`` is

    ``ugv * |xy_b - xy_a| + yaw * |yaw_b - yaw_a| + uav * |uav_b - uav_a| + tether * |L_b - L_a|``

    in metres (``yaw`` in metres per radian): UGV plan path length, its turning, UAV path length and the
    tether paid out or reeled in (``L`` the planned length of each state). A path's cost is the sum over
    its motions. The straight motion's cost is a lower bound of any path's cost between the same states
    (each term obeys the triangle inequality), so it is also the admissible heuristic informed planners
    (BIT*, Informed RRT*) use.

    Attributes:
        ugv: per metre the UGV drives (default 1: the UGV's path is what a ground robot pays most for).
        yaw: per radian the UGV turns [m/rad] (default 0.1).
        uav: per metre the UAV flies (default 0.5).
        tether: per metre of tether paid out or reeled in (default 0.2).
    """

    ugv: float = 1.0
    yaw: float = 0.1
    uav: float = 0.5
    tether: float = 0.2


def quiet_ompl() -> None:
    """Limit OMPL's console output to errors."""
    import ompl.util as ou

    ou.setLogLevel(ou.LogLevel.LOG_ERROR)


def make_planner(name: str, si, bundle: "SetupBundle | None" = None):
    """Allocate the OMPL planner ``name`` (one of :data:`PLANNER_NAMES`) on ``si`` (for the Python
    planners of :data:`PYTHON_PLANNERS`, the OMPL planner the setup holds while they run)."""
    import ompl.geometric as og

    if name not in PLANNER_NAMES:
        raise ValueError(f"unknown planner {name!r}; known: {', '.join(PLANNER_NAMES)}")
    if name in PYTHON_PLANNERS:
        # GroundGuided runs outside OMPL's solve (tether_planner.guided); OMPL's RRTConnect is the
        # setup's planner so SimpleSetup is configured and simplification works
        return og.RRTConnect(si)
    # OMPL names its default (k-nearest) BIT* "kBITstar" and refuses "BITstar" for it.
    return getattr(og, name)(si)


@dataclass
class SetupBundle:
    """An OMPL SimpleSetup with the objects that must outlive it (callbacks hold Python state)."""

    ss: object
    space: object
    si: object
    kind: str
    checker: TeamChecker
    parked_ugv: NDArray[np.float64]
    motion_validator: object
    validity: object
    objective: object = None
    planner: object = None
    ugv_start: object = None
    uav_start: object = None
    ugv_goal: object = None
    uav_goal: object = None
    #: the tether length is a state dimension (``length_rule="planned"``, see the module docstring)
    planned: bool = False
    #: planned lengths [m] of the start and goal states (default lengths of :meth:`alloc` for them)
    length_start: float | None = None
    length_goal: float | None = None
    goal: object = None

    def release(self) -> None:
        """Drop the references that tie the Python callbacks and the OMPL objects into cycles.

        OMPL objects hold the Python callbacks and the callbacks hold this bundle, a cycle the
        garbage collector cannot see through C++; releasing frees them (and keeps nanobind from
        reporting leaks at exit). The bundle is unusable afterwards.
        """
        self.ss = self.si = self.space = self.motion_validator = self.validity = self.objective = self.planner = None
        self.goal = None

    def to_length(self, state) -> float:
        """Planned tether length [m] of an OMPL state (``planned`` spaces only; NaN otherwise)."""
        if not self.planned:
            return float("nan")
        return float(state[3]) if self.kind == "uav" else float(state[1][3])

    def default_length(self, ugv: NDArray[np.float64], uav: NDArray[np.float64]) -> float:
        """Length [m] :meth:`alloc` gives a state without one: the start's or the goal's planned
        length for those states, otherwise the rule's (:meth:`TeamChecker.tether_lengths`) clipped to
        ``[min_length, max_length]``."""
        for g, u, L in ((self.ugv_start, self.uav_start, self.length_start),
                        (self.ugv_goal, self.uav_goal, self.length_goal)):
            if L is not None and g is not None and np.array_equal(np.asarray(g, float), np.asarray(ugv, float)) \
                    and np.array_equal(np.asarray(u, float), np.asarray(uav, float)):
                return float(L)
        t = self.checker.model.tether
        L = self.checker.tether_lengths(self.checker.reel_positions(ugv), np.asarray(uav, dtype=float)[None, :])
        return float(np.clip(L[0], t.min_length, t.max_length))

    def to_arrays(self, state) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """UGV pose ``(3,)`` and UAV position ``(3,)`` of an OMPL state."""
        if self.kind == "uav":
            return self.parked_ugv, np.array([state[0], state[1], state[2]])
        se2, r3 = state[0], state[1]
        return (np.array([se2.getX(), se2.getY(), se2.getYaw()]), np.array([r3[0], r3[1], r3[2]]))

    def alloc(self, ugv: NDArray[np.float64], uav: NDArray[np.float64], length: float | None = None):
        """A new OMPL state for UGV pose ``ugv`` [m, rad] and UAV position ``uav`` [m]; in a ``planned``
        space with the tether length ``length`` [m] (None: :meth:`default_length`)."""
        st = self.space.allocState()
        if self.kind == "uav":
            st[0], st[1], st[2] = float(uav[0]), float(uav[1]), float(uav[2])
            r3 = st
        else:
            st[0].setX(float(ugv[0]))
            st[0].setY(float(ugv[1]))
            st[0].setYaw(float(ugv[2]))
            r3 = st[1]
            r3[0], r3[1], r3[2] = float(uav[0]), float(uav[1]), float(uav[2])
        if self.planned:
            r3[3] = float(self.default_length(np.asarray(ugv, dtype=float), np.asarray(uav, dtype=float))
                          if length is None else length)
        return st


def build_setup(checker: TeamChecker, kind: str, parked_ugv=(0.0, 0.0, 0.0)) -> SetupBundle:
    """Build a SimpleSetup for problem ``kind`` (``"uav"`` or ``"marsupial"``) over ``checker``.

    Args:
        checker: validity rules (tether-aware or baseline) and the world.
        kind: problem kind, see the module docstring.
        parked_ugv: UGV pose ``x, y, yaw`` [m, rad] for ``"uav"`` problems.
    """
    import ompl.base as ob
    import ompl.geometric as og

    if kind not in PROBLEM_KINDS:
        raise ValueError(f"unknown problem kind {kind!r}; known: {PROBLEM_KINDS}")
    quiet_ompl()
    world = checker.world
    m = checker.model
    # the length variable needs a TeamChecker (the team planner's joint views keep the rule)
    planned = isinstance(checker, TeamChecker) and m.tether.planned
    r_uav = m.uav.radius + m.uav.clearance
    lo = np.asarray(world.bounds_min, dtype=float) + r_uav
    hi = np.asarray(world.bounds_max, dtype=float) - r_uav
    if np.any(hi <= lo):
        raise ValueError(f"world {world.name!r} is too small for the UAV (radius + clearance {r_uav} m)")
    if planned:
        lo = np.append(lo, m.tether.min_length)
        hi = np.append(hi, m.tether.max_length)
    dim = len(lo)
    r3 = ob.RealVectorStateSpace(dim)
    b3 = ob.RealVectorBounds(dim)
    for i in range(dim):
        b3.setLow(i, float(lo[i]))
        b3.setHigh(i, float(hi[i]))
    r3.setBounds(b3)
    parked = np.asarray(parked_ugv, dtype=float)
    if kind == "uav":
        space = r3
    else:
        se2 = ob.SE2StateSpace()
        b2 = ob.RealVectorBounds(2)
        margin = min(m.ugv.length, m.ugv.width) / 2.0
        for i in range(2):
            b2.setLow(i, float(world.bounds_min[i] + margin))
            b2.setHigh(i, float(world.bounds_max[i] - margin))
        se2.setBounds(b2)
        space = ob.CompoundStateSpace()
        space.addSubspace(se2, 1.0)
        space.addSubspace(r3, 1.0)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    bundle = SetupBundle(ss=ss, space=space, si=si, kind=kind, checker=checker, parked_ugv=parked,
                         motion_validator=None, validity=None, planned=planned)

    is_valid, mv = install_checks(ss, si, bundle.to_arrays, checker,
                                  to_length=bundle.to_length if planned else None)
    bundle.motion_validator = mv
    bundle.validity = is_valid
    return bundle


def install_checks(ss, si, to_arrays, checker, what: str = "", to_length=None):
    """Make OMPL's state validity checker and motion validator from ``checker`` (a
    :class:`~tether_planner.checker.TeamChecker`, or anything with ``state_valid(g, u)`` and
    ``motion_valid(ga, ua, gb, ub)``) and install them on ``ss`` / ``si``; ``to_arrays(state)`` turns
    an OMPL state into the checker's ``(ugv, uav)`` arrays. With ``to_length(state)`` (the planned
    tether length [m] of a state, ``length_rule="planned"``) the checks get the states' lengths
    (``state_valid(g, u, length=L)``, ``motion_valid(..., length_a=, length_b=)``). Returns
    ``(is_valid, motion_validator)`` (keep both alive: OMPL holds them by reference). An exception
    never crosses into C++: the state or motion is invalid and the error is logged (``what`` names
    the checks)."""
    import ompl.base as ob

    def is_valid(state) -> bool:
        try:
            g, u = to_arrays(state)
            if to_length is not None:
                return checker.state_valid(g, u, length=to_length(state))
            return checker.state_valid(g, u)
        except Exception:  # never let an exception cross into C++; an unknown state is invalid
            LOG.exception("%sstate validity check failed", what)
            return False

    class TetherMotionValidator(ob.MotionValidator):
        """Checks interpolated states of each motion, tether included (see ``TeamChecker.motion_valid``)."""

        def checkMotion(self, s1, s2, *last_valid) -> bool:  # noqa: N802 (OMPL's name)
            try:
                ga, ua = to_arrays(s1)
                gb, ub = to_arrays(s2)
                if to_length is not None:
                    return checker.motion_valid(ga, ua, gb, ub, length_a=to_length(s1), length_b=to_length(s2))
                return checker.motion_valid(ga, ua, gb, ub)
            except Exception:
                LOG.exception("%smotion check failed", what)
                return False

    mv = TetherMotionValidator(si)
    ss.setStateValidityChecker(is_valid)
    si.setMotionValidator(mv)
    return is_valid, mv


def path_length_objective(si, compound: bool, first_solution: bool = True):
    """Path-length objective; with ``first_solution`` any solution satisfies it, so optimizing
    planners (RRT*, BIT*, PRM*) stop at their first one.

    On a compound space OMPL's direct informed sampler for path length is unavailable, so the
    objective is wrapped in a MultiOptimizationObjective, whose informed sampler is rejection-based
    and works on any space (BIT* and Informed RRT* need one).
    """
    import ompl.base as ob

    obj = ob.PathLengthOptimizationObjective(si)
    if compound:
        multi = ob.MultiOptimizationObjective(si)
        multi.addObjective(obj, 1.0)
        multi.lock()
        obj = multi
    if first_solution:
        obj.setCostThreshold(ob.Cost(float("inf")))
    return obj


def team_objective(bundle: "SetupBundle", weights: TeamCostWeights | None = None, first_solution: bool = True):
    """The ``"team"`` objective (:class:`TeamCostWeights`) as an OMPL ``OptimizationObjective``.

    Implemented in Python (an ``ompl.base.OptimizationObjective`` subclass): ``motionCost`` and
    ``motionCostHeuristic`` are the weighted straight-motion cost, states cost nothing. With
    ``first_solution`` any solution satisfies it; otherwise optimizing planners use the whole budget.
    Keep the returned object (and ``bundle``) alive while OMPL uses it.
    """
    import math

    import ompl.base as ob

    w = weights or TeamCostWeights()
    checker = bundle.checker
    to_arrays = bundle.to_arrays

    def cost(s1, s2) -> float:
        g1, u1 = to_arrays(s1)
        g2, u2 = to_arrays(s2)
        c = w.uav * math.dist(u1, u2)
        if bundle.kind == "marsupial":
            dyaw = abs((float(g2[2] - g1[2]) + math.pi) % (2 * math.pi) - math.pi)
            c += w.ugv * math.hypot(g2[0] - g1[0], g2[1] - g1[1]) + w.yaw * dyaw
        if w.tether and bundle.planned:
            c += w.tether * abs(bundle.to_length(s2) - bundle.to_length(s1))
        elif w.tether:
            L = checker.tether_lengths(checker.reel_positions(np.array([g1, g2])), np.array([u1, u2]))
            c += w.tether * abs(float(L[1] - L[0]))
        return c

    class TeamObjective(ob.OptimizationObjective):
        def __init__(self, si) -> None:
            super().__init__(si)
            self.setCostThreshold(ob.Cost(float("inf") if first_solution else 0.0))

        def stateCost(self, s):  # noqa: N802 (OMPL's name)
            return ob.Cost(0.0)

        def motionCost(self, s1, s2):  # noqa: N802
            try:
                return ob.Cost(cost(s1, s2))
            except Exception:  # never raise into C++
                LOG.exception("motion cost failed")
                return ob.Cost(float("inf"))

        def motionCostHeuristic(self, s1, s2):  # noqa: N802
            return self.motionCost(s1, s2)

    return TeamObjective(bundle.si)


def make_objective(name: str, bundle: "SetupBundle", first_solution: bool = True,
                   weights: TeamCostWeights | None = None):
    """The objective ``name`` (one of :data:`OBJECTIVES`) for ``bundle``'s problem."""
    if name == "length":
        return path_length_objective(bundle.si, bundle.kind == "marsupial", first_solution=first_solution)
    if name == "team":
        return team_objective(bundle, weights, first_solution=first_solution)
    raise ValueError(f"objective: expected one of {OBJECTIVES}, got {name!r}")


def path_lengths(bundle: SetupBundle, path) -> NDArray[np.float64] | None:
    """``(W,)`` planned tether lengths [m] of an OMPL PathGeometric's states, None unless the
    bundle's space is ``planned``."""
    if not bundle.planned:
        return None
    return np.array([bundle.to_length(st) for st in path.getStates()], dtype=float)


def path_states(bundle: SetupBundle, path) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(W, 3)`` UGV poses and ``(W, 3)`` UAV positions of an OMPL PathGeometric."""
    ugv, uav = [], []
    for st in path.getStates():
        g, u = bundle.to_arrays(st)
        ugv.append(g)
        uav.append(u)
    return np.array(ugv).reshape(-1, 3), np.array(uav).reshape(-1, 3)
