"""Benchmark problems: random worlds and random start/goal queries with valid ends.

A random world is an ``8 x 8 x 3`` m room (bounds ``[-4, 4] x [-4, 4] x [0, 3]``) with
``ground_boxes`` boxes standing on the floor (0.4-1.2 m wide, 0.3-1.2 m tall) and ``aerial_boxes``
floating boxes (0.3-1.0 m, centred 1.2-2.6 m up), all with random yaw. A query puts the UGV at a
random valid pose with the UAV hovering 1 m above the reel, and the UAV goal at a random valid
position at least ``min_distance`` from the start; the UGV goal pose is then chosen by
:func:`~tether_planner.planning.choose_ugv_goal`, so both ends are valid with the tether (a query
can still be unsolvable in between). Everything is reproducible from the seed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tether_planner.world import Box, World

from tether_planner.checker import TeamChecker, TeamModel
from tether_planner.planning import choose_ugv_goal


@dataclass(frozen=True)
class Problem:
    """One benchmark query.

    Attributes:
        name: unique label (``<world>-q<i>``).
        world: the scene.
        kind: ``"uav"`` or ``"marsupial"``.
        ugv_start, ugv_goal: UGV poses ``x, y, yaw`` [m, rad] (equal for ``"uav"``).
        uav_start, uav_goal: UAV positions [m].
    """

    name: str
    world: World
    kind: str
    ugv_start: tuple[float, float, float]
    ugv_goal: tuple[float, float, float]
    uav_start: tuple[float, float, float]
    uav_goal: tuple[float, float, float]


def random_world(seed: int, ground_boxes: int = 5, aerial_boxes: int = 5, name: str | None = None) -> World:
    """A random room (see the module docstring), reproducible from ``seed``."""
    rng = np.random.default_rng(seed)
    boxes = []
    for i in range(ground_boxes):
        sx, sy = rng.uniform(0.4, 1.2, 2)
        sz = rng.uniform(0.3, 1.2)
        cx, cy = rng.uniform(-3.6, 3.6, 2)
        boxes.append(Box(name=f"ground_{i}", center=(float(cx), float(cy), float(sz / 2)),
                         size=(float(sx), float(sy), float(sz)), yaw=float(rng.uniform(-math.pi, math.pi)),
                         kind="debris"))
    for i in range(aerial_boxes):
        sx, sy, sz = rng.uniform(0.3, 1.0, 3)
        cx, cy = rng.uniform(-3.6, 3.6, 2)
        cz = min(rng.uniform(1.2, 2.6), 3.0 - sz / 2)
        boxes.append(Box(name=f"aerial_{i}", center=(float(cx), float(cy), float(cz)),
                         size=(float(sx), float(sy), float(sz)), yaw=float(rng.uniform(-math.pi, math.pi)),
                         kind="box"))
    return World(name=name or f"random{seed}", bounds_min=(-4.0, -4.0, 0.0), bounds_max=(4.0, 4.0, 3.0),
                 obstacles=tuple(boxes), ground=True, description=f"random world, seed {seed}",
                 source=f"<random seed={seed}>")


def random_query(world: World, seed: int, kind: str = "marsupial", model: TeamModel | None = None,
                 min_distance: float = 2.0, hover: float = 1.0, attempts: int = 500,
                 name: str | None = None) -> Problem | None:
    """A random query in ``world`` with valid start and goal (tether included), or None.

    Args:
        world: the scene.
        seed: RNG seed.
        kind: ``"uav"`` (UGV parked at its start) or ``"marsupial"``.
        model: robots and tether (defaults of :class:`TeamModel`).
        min_distance: least UAV start-goal distance [m].
        hover: UAV start height above the reel [m].
        attempts: sampling attempts for each end.
    """
    model = model or TeamModel()
    rng = np.random.default_rng(seed)
    checker = TeamChecker(world, model, tether_aware=True, check_ugv=True)
    lo, hi = np.asarray(world.bounds_min, float), np.asarray(world.bounds_max, float)
    margin = max(model.ugv.length, model.ugv.width) / 2 + model.ugv.clearance
    # start: UGV pose and UAV above the reel
    for _ in range(attempts):
        g = np.array([rng.uniform(lo[0] + margin, hi[0] - margin), rng.uniform(lo[1] + margin, hi[1] - margin),
                      rng.uniform(-math.pi, math.pi)])
        u = checker.reel_positions(g)[0] + np.array([0.0, 0.0, hover])
        if checker.valid(g, u)[0]:
            break
    else:
        return None
    r_uav = model.uav.radius + model.uav.clearance
    for _ in range(attempts):
        goal = np.array([rng.uniform(lo[0] + r_uav, hi[0] - r_uav), rng.uniform(lo[1] + r_uav, hi[1] - r_uav),
                         rng.uniform(max(lo[2] + 0.5, lo[2] + r_uav), hi[2] - max(0.3, r_uav))])
        if np.linalg.norm(goal - u) < min_distance:
            continue
        if kind == "uav":
            if checker.valid(g, goal)[0]:
                gg = g
                break
            continue
        gg, _ = choose_ugv_goal(checker, g, goal, samples=200, seed=int(rng.integers(1 << 31)))
        if gg is not None:
            break
    else:
        return None
    return Problem(name=name or f"{world.name}-q{seed}", world=world, kind=kind,
                   ugv_start=tuple(float(x) for x in g), ugv_goal=tuple(float(x) for x in gg),
                   uav_start=tuple(float(x) for x in u), uav_goal=tuple(float(x) for x in goal))


def make_problems(worlds: list[World], queries_per_world: int, random_worlds: int, seed: int,
                  kind: str = "marsupial", model: TeamModel | None = None) -> list[Problem]:
    """Queries in the given worlds plus one query in each of ``random_worlds`` random worlds.

    Worlds where no valid query can be drawn (e.g. too small for the tether rules) contribute fewer.
    """
    out: list[Problem] = []
    rng = np.random.default_rng(seed)
    for w in worlds:
        for q in range(queries_per_world):
            p = random_query(w, int(rng.integers(1 << 31)), kind, model, name=f"{w.name}-q{q}")
            if p is not None:
                out.append(p)
    made = 0
    tries = 0
    while made < random_worlds and tries < 5 * random_worlds + 10:
        wseed = int(rng.integers(1 << 31))
        tries += 1
        w = random_world(wseed, name=f"random{made}")
        p = random_query(w, wseed + 1, kind, model, name=f"random{made}")
        if p is not None:
            out.append(p)
            made += 1
    return out


def make_large_problems(count: int, seed: int, kinds: tuple[str, ...] | None = None, size: float | None = None,
                        kind: str = "marsupial", model: TeamModel | None = None,
                        min_distance_fraction: float = 0.25) -> list[Problem]:
    """One query in each of ``count`` large generated worlds (:mod:`~tether_planner.large_worlds`),
    cycling through ``kinds`` (default all), reproducible from ``seed``; each world ``size`` metres
    across (None: drawn uniformly in 100-200 m per world).

    The UAV goal is at least ``min_distance_fraction * size`` [m] from its start; the rest is as
    :func:`random_query` (UAV 1 m above the reel at the start, UGV goal by the tether-aware rule).
    Worlds where no valid query is drawn, or (marsupial) whose UGV goal is not connected to its start
    in the ground map (:func:`~tether_planner.ground_bound.shortest_ground_path`), are replaced by the
    next seed.
    """
    from tether_planner.ground_bound import shortest_ground_path
    from tether_planner.large_worlds import LARGE_KINDS, large_world

    kinds = tuple(kinds) if kinds else LARGE_KINDS
    rng = np.random.default_rng(seed)
    out: list[Problem] = []
    tries = 0
    while len(out) < count and tries < 5 * count + 10:
        tries += 1
        wkind = kinds[len(out) % len(kinds)]
        wseed = int(rng.integers(1 << 31))
        side = float(rng.uniform(100.0, 200.0)) if size is None else float(size)
        w = large_world(wkind, wseed, size=side, name=f"{wkind}{len(out)}")
        p = random_query(w, wseed + 1, kind, model, min_distance=min_distance_fraction * side,
                         name=f"{wkind}{len(out)}")
        if p is not None and kind == "marsupial" and p.ugv_goal != p.ugv_start:
            # random walls can enclose the UGV goal: keep queries whose UGV goal is reachable in the
            # ground map (inflated by the inscribed radius); others are infeasible for every planner
            if shortest_ground_path(TeamChecker(w, model or TeamModel()), p.ugv_start, p.ugv_goal) is None:
                p = None
        if p is not None:
            out.append(p)
    return out
