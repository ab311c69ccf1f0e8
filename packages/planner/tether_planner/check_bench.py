"""Speed of the validity checks: the fast paths of :class:`~tether_planner.model.TeamChecker` against
their dense references, on the same random states and motions (and whether they agree).

States and motions are drawn in random worlds (:func:`~tether_planner.problems.random_world`): half
near box surfaces (where the enclosures are tight), half anywhere. Motions start from valid states (as
OMPL asks) and go to a state displaced by up to ``reach`` metres (and radians) per coordinate, like a
planner's extensions; the end states are also timed as single-state checks. Times are CPU time of this
process, so they are less sensitive to other load, not insensitive.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np

from tether_planner.checker import TeamChecker, TeamModel
from tether_planner.problems import random_world

LOG = logging.getLogger(__name__)


@dataclass(frozen=True)
class CheckBenchResult:
    """Outcome of :func:`time_checks` (times in milliseconds per call)."""

    motions: int
    motion_fast_ms: float
    motion_dense_ms: float
    motion_valid_fraction: float
    motion_disagreements: int
    states: int
    state_fast_ms: float
    state_dense_ms: float
    state_disagreements: int

    def to_dict(self) -> dict:
        """JSON-friendly dictionary."""
        return dict(self.__dict__)


def _draw(rng: np.random.Generator, world, k: int) -> tuple[np.ndarray, np.ndarray]:
    boxes = world.obstacles
    g = np.c_[rng.uniform(-3.6, 3.6, (k, 2)), rng.uniform(-np.pi, np.pi, k)]
    u = np.c_[rng.uniform(-3.9, 3.9, (k, 2)), rng.uniform(0.1, 2.9, k)]
    if boxes:
        near = rng.random(k) < 0.5
        pick = rng.integers(len(boxes), size=k)
        c = np.array([boxes[i].center for i in pick])
        h = np.array([boxes[i].half_extents for i in pick])
        u_near = c + rng.uniform(-1.0, 1.0, (k, 3)) * (h + 0.35)
        u_near[:, 2] = np.clip(u_near[:, 2], 0.1, 2.9)
        g_near = np.c_[c[:, :2] + rng.uniform(-1.5, 1.5, (k, 2)), rng.uniform(-np.pi, np.pi, k)]
        u[near], g[near] = u_near[near], g_near[near]
    return g, u


def time_checks(worlds: int = 10, motions_per_world: int = 60, seed: int = 0,
                model: TeamModel | None = None, reach: float = 1.5) -> CheckBenchResult:
    """Time ``motion_valid`` vs ``motion_valid_dense`` and ``state_valid`` vs ``reasons`` (dense
    tether) on the same random inputs; count disagreements (expected 0).

    Args:
        worlds: random worlds.
        motions_per_world: motions (and end states) timed per world.
        seed: RNG seed.
        model: robots and tether (defaults of :class:`TeamModel`).
        reach: largest displacement per coordinate of a motion [m] (and [rad] for the yaw).
    """
    model = model or TeamModel()
    rng = np.random.default_rng(seed)
    t_fast = t_dense = s_fast = s_dense = 0.0
    n_mot = n_st = valid = bad_m = bad_s = 0
    for w in range(worlds):
        checker = TeamChecker(random_world(seed * 1000 + w), model)
        g, u = _draw(rng, checker.world, 20 * motions_per_world)
        ok = np.flatnonzero(checker.valid(g, u))[:motions_per_world]
        for i in ok:
            gb, ub = g[i] + rng.uniform(-reach, reach, 3), u[i] + rng.uniform(-reach, reach, 3)
            t0 = time.process_time()
            a = checker.motion_valid(g[i], u[i], gb, ub)
            t1 = time.process_time()
            b = checker.motion_valid_dense(g[i], u[i], gb, ub)
            t2 = time.process_time()
            t_fast += t1 - t0
            t_dense += t2 - t1
            n_mot += 1
            valid += a
            bad_m += a != b
            t0 = time.process_time()
            a = checker.state_valid(gb, ub)
            t1 = time.process_time()
            cheap = checker.reasons(gb, ub, with_tether=False)[0] == 0
            b = bool(cheap and checker.tether_reasons_dense(gb[None], ub[None])[0] == 0)
            t2 = time.process_time()
            s_fast += t1 - t0
            s_dense += t2 - t1
            n_st += 1
            bad_s += a != b
    return CheckBenchResult(motions=n_mot, motion_fast_ms=1e3 * t_fast / n_mot, motion_dense_ms=1e3 * t_dense / n_mot,
                            motion_valid_fraction=valid / n_mot, motion_disagreements=int(bad_m), states=n_st,
                            state_fast_ms=1e3 * s_fast / n_st, state_dense_ms=1e3 * s_dense / n_st,
                            state_disagreements=int(bad_s))


@dataclass(frozen=True)
class RecheckBenchResult:
    """Outcome of :func:`time_recheck`: one planned path with a long tether and its re-check time."""

    world: str
    boxes: int
    waypoints: int
    ugv_path_length_m: float
    uav_path_length_m: float
    max_tether_length_m: float
    checked_states: int
    recheck_ok: bool
    recheck_s: float
    recheck_runs: list

    def to_dict(self) -> dict:
        """JSON-friendly dictionary."""
        return dict(self.__dict__)


def long_tether_path(seed: int = 0, size: float = 120.0, max_length: float = 50.0, reel_height: float = 2.0,
                     min_tether: float = 0.9, kind: str = "columns", attempts: int = 40, slack: float = 0.02):
    """Plan a marsupial path whose tether reaches at least ``min_tether * max_length`` [m] in a large
    generated world (:func:`~tether_planner.large_worlds.large_world`), reproducibly from ``seed``.

    The UGV drives 10-20 m between two random valid poses; the UAV starts 1 m above the reel and its
    goal is a random valid position whose chord from the reel at the UGV goal is within
    ``[min_tether, 0.95] * max_length / (1 + slack)`` (``slack`` 0.02 by default: with 5 % a 45 m
    tether sags about 6 m and lies on the floor). Returns ``(checker, ugv, uav, world)`` or None.
    """
    import math

    from tether_planner.large_worlds import large_world
    from tether_planner.options import TetherOptions, UgvModel
    from tether_planner.planning import PlanRequest, plan

    model = TeamModel(ugv=UgvModel(reel_offset=(0.0, 0.0, reel_height)), tether=TetherOptions(max_length=max_length, slack=slack))
    world = large_world(kind, seed, size=size)
    checker = TeamChecker(world, model)
    rng = np.random.default_rng(seed)
    half = size / 2 - 2.0
    reach = max_length / (1.0 + model.tether.slack)
    for _ in range(attempts):
        g0 = np.array([*rng.uniform(-half, half, 2), rng.uniform(-math.pi, math.pi)])
        u0 = checker.reel_positions(g0)[0] + [0.0, 0.0, 1.0]
        if not checker.valid(g0, u0)[0]:
            continue
        ang = rng.uniform(-math.pi, math.pi)
        dist = rng.uniform(10.0, 20.0)
        g1 = g0 + [dist * math.cos(ang), dist * math.sin(ang), 0.0]
        g1[2] = ang
        r1 = checker.reel_positions(g1)[0]
        ok = False
        for _ in range(200):
            d = rng.normal(size=3)
            d[2] = abs(d[2]) * 0.3
            d /= np.linalg.norm(d)
            u1 = r1 + d * rng.uniform(min_tether, 0.95) * reach
            if checker.valid(g1, u1)[0]:
                ok = True
                break
        if not ok:
            continue
        res = plan(world, PlanRequest(uav_start=tuple(u0), uav_goal=tuple(u1), ugv_start=tuple(g0),
                                      ugv_goal=tuple(g1), time_budget=10.0, seed=seed), model)
        LOG.debug("long_tether_path: %s %s max tether %.1f", res.status, res.reason, res.max_tether_length)
        if res.ok and res.max_tether_length >= min_tether * max_length:
            g = np.array([w.ugv for w in res.waypoints])
            u = np.array([w.uav for w in res.waypoints])
            return checker, g, u, world
    return None


def time_recheck(seed: int = 0, repeats: int = 3, **kwargs) -> RecheckBenchResult | None:
    """Wall time of :func:`~tether_planner.revalidate.revalidate_path` on :func:`long_tether_path`
    (best of ``repeats``; all runs are listed). None when no such path was planned."""
    import ompl.util as ou

    from tether_planner.revalidate import revalidate_path

    ou.RNG.setSeed(seed + 1)   # OMPL's sampling too, so the planned path is the same on every run
    found = long_tether_path(seed, **kwargs)
    if found is None:
        return None
    checker, g, u, world = found
    runs = []
    rv = None
    for _ in range(max(1, repeats)):
        fresh = TeamChecker(world, checker.model)   # no cached grids: each run builds its own
        t0 = time.perf_counter()
        rv = revalidate_path(fresh, g, u)
        runs.append(round(time.perf_counter() - t0, 3))
    return RecheckBenchResult(world=world.name, boxes=len(world.obstacles), waypoints=len(g),
                              ugv_path_length_m=float(np.hypot(*np.diff(g[:, :2], axis=0).T).sum()),
                              uav_path_length_m=float(np.linalg.norm(np.diff(u, axis=0), axis=1).sum()),
                              max_tether_length_m=rv.max_tether_length, checked_states=rv.checked_states,
                              recheck_ok=rv.ok, recheck_s=min(runs), recheck_runs=runs)
