"""Speed of the validity checks: the fast paths of :class:`~tether_planner.model.TeamChecker` against
their dense references, on the same random states and motions (and whether they agree).

States and motions are drawn in random worlds (:func:`~tether_planner.problems.random_world`): half
near box surfaces (where the enclosures are tight), half anywhere. Motions start from valid states (as
OMPL asks) and go to a state displaced by up to ``reach`` metres (and radians) per coordinate, like a
planner's extensions; the end states are also timed as single-state checks. Times are CPU time of this
process, so they are less sensitive to other load, not insensitive.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from tether_planner.checker import TeamChecker, TeamModel
from tether_planner.problems import random_world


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
