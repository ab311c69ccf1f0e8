"""``GroundGuided``: a planner for large worlds that lets a ground roadmap guide the UGV.

OMPL's sampling planners explore the whole ``SE(2) x R^3`` space; in a 100-200 m maze most of it is
useless and a single motion of OMPL's default range (a fifth of the space's extent, 30-70 m) costs
thousands of tether checks. ``GroundGuided`` (Python, using OMPL's state and motion checks and OMPL's RRTConnect for repairs; not
an ``ompl.base.Planner`` subclass, whose destruction crashes the OMPL 2.0.1 nanobind wheels) instead:

1. finds the UGV's shortest ground path from its start to its goal position in the map inflated by
   the footprint's circumradius plus clearance (so any heading is collision-free along it; if there is
   none, the inscribed radius plus 5 cm, then the reference's own map),
   :func:`~tether_planner.ground_bound.shortest_ground_path`;
2. turns it into a chain of team states: the UAV flies up to ``hover`` [m] above the reel, the UGV
   turns on the spot at each vertex and drives straight to the next with the UAV above the reel, and
   at the UGV goal the UAV flies to its goal (if the straight flight fails, a UAV-only RRTConnect
   with the UGV parked at its goal, in ``R^3``, plans that leg);
3. checks every motion of the chain with the same tether-aware motion validator as every other
   planner; a motion that fails is repaired by OMPL's RRTConnect between its ends (a short local
   query, ``repair_time`` [s]), and if that fails RRTConnect plans from there to the goal for the rest
   of the budget.

The path it returns is an ordinary OMPL path (shortcut afterwards by OMPL's ``PathSimplifier`` under
the full tether check, like every planner's). It never accepts a motion the validator rejects.
"""

from __future__ import annotations

import logging
import math
import time

import numpy as np

from tether_planner.checker import wrap_angle
from tether_planner.ground_bound import shortest_ground_path

LOG = logging.getLogger(__name__)


def ground_guided_path(bundle, ugv_start, uav_start, ugv_goal, uav_goal, seconds: float, hover: float = 1.0,
                       repair_time: float = 1.0):
    """Plan ``start -> goal`` (OMPL states of ``bundle``'s space) as described in the module docstring.

    Args:
        bundle: :class:`~tether_planner.ompl_setup.SetupBundle` of the problem (its ``si`` checks
            states and motions with the tether-aware validators).
        ugv_start, uav_start, ugv_goal, uav_goal: ``(3,)`` UGV poses [m, rad] and UAV positions [m].
        seconds: time budget [s] (ground path, checks and repairs).
        hover: UAV height above the reel while the UGV drives [m].
        repair_time: time for each local RRTConnect repair [s].

    Returns:
        An ``ompl.geometric.PathGeometric`` whose every motion passed the motion validator, or None
        when the budget ran out.
    """
    import ompl.base as ob
    import ompl.geometric as og

    si = bundle.si
    checker = bundle.checker
    deadline = time.perf_counter() + float(seconds)

    def left() -> float:
        return deadline - time.perf_counter()

    def rrt(a, b, limit: float):
        """RRTConnect from state ``a`` to state ``b`` within ``limit`` seconds: its path or None."""
        if limit <= 0.005:
            return None
        sub = og.SimpleSetup(si)
        sub.setStartAndGoalStates(a, b)
        planner = og.RRTConnect(si)
        # OMPL's default range (a fifth of the extent) is 30-70 m in large worlds: far too long a
        # motion to check for a tether; 5 % of the extent, 1-10 m
        planner.setRange(min(10.0, max(1.0, 0.05 * bundle.space.getMaximumExtent())))
        sub.setPlanner(planner)
        sub.setOptimizationObjective(bundle.objective) if bundle.objective is not None else None
        sub.solve(float(limit))
        if not sub.haveExactSolutionPath():
            return None
        return sub.getSolutionPath(), (planner, sub)

    def uav_leg(a_uav, b_uav, ugv, limit: float):
        """UAV-only RRTConnect (UGV parked at ``ugv``, ``R^3``, the same rules) from ``a_uav`` to
        ``b_uav`` within ``limit`` seconds: a list of UAV positions or None."""
        from tether_planner.checker import TeamChecker
        from tether_planner.ompl_setup import build_setup, path_states

        if limit <= 0.005:
            return None
        sub = build_setup(TeamChecker(checker.world, checker.model, tether_aware=checker.tether_aware,
                                      check_ugv=False), "uav", parked_ugv=ugv)
        try:
            sub.ss.setStartAndGoalStates(sub.alloc(ugv, a_uav), sub.alloc(ugv, b_uav))
            planner = og.RRTConnect(sub.si)
            planner.setRange(min(5.0, max(0.5, 0.05 * sub.space.getMaximumExtent())))
            sub.ss.setPlanner(planner)
            sub.ss.solve(float(limit))
            if not sub.ss.haveExactSolutionPath():
                return None
            sub.ss.simplifySolution(min(0.2, max(left(), 0.0)))
            return path_states(sub, sub.ss.getSolutionPath())[1]
        finally:
            sub.release()

    g0, u0 = np.asarray(ugv_start, dtype=float), np.asarray(uav_start, dtype=float)
    g1, u1 = np.asarray(ugv_goal, dtype=float), np.asarray(uav_goal, dtype=float)
    chain = [(g0, u0)]
    if bundle.kind == "marsupial" and math.hypot(*(g1[:2] - g0[:2])) > 1e-6:
        ug = checker.model.ugv
        reach = math.hypot(ug.length / 2 + ug.clearance, ug.width / 2 + ug.clearance)
        ref = None
        extent = float(max(np.subtract(checker.world.bounds_max[:2], checker.world.bounds_min[:2])))
        # any heading clear (coarse grid), then room for the footprint's width, then the reference's
        # own (narrower) map; the motion checks and repairs decide in every case
        for cell, radius, conservative in ((min(max(extent / 400.0, 0.1), 0.5), reach + 0.1, True),
                                           (None, ug.width / 2 + ug.clearance + 0.05, True), (None, None, False)):
            if left() <= 0:
                break
            ref = shortest_ground_path(checker, g0, g1, cell=cell, radius=radius, conservative=conservative)
            if ref is not None:
                break
        if ref is not None:
            pts = ref.points
            lift = checker.reel_positions(g0)[0][2] + hover
            cur = g0.copy()
            for k in range(1, len(pts)):
                # OMPL's SO(2) bounds are [-pi, pi): atan2's +pi is out of bounds
                heading = float(wrap_angle(math.atan2(pts[k, 1] - pts[k - 1, 1], pts[k, 0] - pts[k - 1, 0])))
                for pose in (np.array([cur[0], cur[1], heading]), np.array([pts[k, 0], pts[k, 1], heading])):
                    up = checker.reel_positions(pose)[0]
                    up[2] = lift
                    chain.append((pose, up))
                cur = chain[-1][0]
            up = checker.reel_positions(g1)[0]
            up[2] = lift
            chain.append((g1.copy(), up))
    chain.append((g1, u1))
    states = [bundle.alloc(*c) for c in chain]
    LOG.debug("guide: %d chain states, %.2f s left", len(states), left())
    keep = []                       # repair planners and paths, alive until the result is copied
    result = og.PathGeometric(si)
    result.append(states[0])        # copies the state
    cur = states[0]                 # never take states out of OMPL paths: their owner frees them
    i = 0
    while i < len(states) - 1:
        if left() <= 0:
            return None
        j = i + 1
        if si.isValid(states[j]) and si.checkMotion(cur, states[j]):
            result.append(states[j])
            cur = states[j]
            i = j
            continue
        if j == len(states) - 1 and bundle.kind == "marsupial":
            # the last leg (UGV at its goal, the UAV flies to its goal): plan the UAV alone first
            g_cur, u_cur = bundle.to_arrays(cur)
            if np.allclose(g_cur, g1):
                leg = uav_leg(u_cur, u1, g1, left())
                if leg is not None:
                    leg_states = [bundle.alloc(g1, u) for u in leg[1:]]
                    keep.append(leg_states)
                    ok = True
                    for st in leg_states:
                        if not si.checkMotion(cur, st):
                            ok = False
                            break
                        result.append(st)
                        cur = st
                    if ok:
                        i = j
                        continue
        # skip invalid chain states, repair towards the next valid one, else towards the goal
        if LOG.isEnabledFor(logging.DEBUG):   # the arguments cost state checks
            LOG.debug("guide: motion %d -> %d fails (state valid: %s), %.2f s left", i, j, si.isValid(states[j]),
                      left())
        while j < len(states) - 1 and not si.isValid(states[j]):
            j += 1
        rep = rrt(cur, states[j], min(repair_time, left())) if j < len(states) - 1 else None
        if rep is None:
            j = len(states) - 1
            rep = rrt(cur, states[j], left())
        if rep is None:
            return None
        path, objs = rep
        keep.append((path, objs))
        result.append(path)         # copies its states (the first repeats the current one)
        cur = states[j]
        i = j
    return result
