"""Large generated worlds (100-200 m across) for the planner benchmark: walls, mazes, serpentine
corridors and column fields, as the same :class:`~tether_planner.world.World` objects the planner
reads from world files (boxes with a yaw, bounds, a floor).

All worlds are reproducible from a seed. Sizes are in metres, ``map`` frame, z up; the world spans
``[-size/2, size/2]^2 x [0, height]``. Walls are ``WALL_THICKNESS`` thick; maze and serpentine walls
reach the ceiling (neither robot nor tether can pass over them), the walls of ``"walls"`` and the
columns have mixed heights (the UAV and the tether may pass over the low ones).

- ``"walls"``: long straight wall segments at random positions and headings (some low).
- ``"maze"``: a perfect maze (randomized depth-first search) on a grid of ``cell``-metre cells;
  every cell is reachable from every other by exactly one corridor route.
- ``"serpentine"``: parallel walls across the world with a gap at alternating ends, one corridor
  winding through.
- ``"columns"``: a field of square columns on a jittered grid, some low.
"""

from __future__ import annotations

import math

import numpy as np

from tether_planner.world import Box, World

#: Kinds of large world, in the order the benchmark cycles through them.
LARGE_KINDS: tuple[str, ...] = ("walls", "maze", "serpentine", "columns")
#: Thickness of generated walls [m].
WALL_THICKNESS = 0.3


def _runs(mask) -> list[tuple[int, int]]:
    """``(start, end)`` index pairs (end exclusive) of the runs of True in a 1-D boolean array."""
    runs, j, n = [], 0, len(mask)
    while j < n:
        if mask[j]:
            j0 = j
            while j < n and mask[j]:
                j += 1
            runs.append((j0, j))
        else:
            j += 1
    return runs


def _wall(name: str, a: tuple[float, float], b: tuple[float, float], height: float) -> Box:
    """A wall box of ``WALL_THICKNESS`` from plan point ``a`` to ``b`` [m], standing on the floor."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    length = math.hypot(dx, dy)
    return Box(name=name, center=((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, height / 2),
               size=(length + WALL_THICKNESS, WALL_THICKNESS, height), yaw=math.atan2(dy, dx), kind="wall")


def large_world(kind: str, seed: int, size: float = 120.0, height: float = 12.0, cell: float = 12.0,
                name: str | None = None) -> World:
    """A large world of ``kind`` (one of :data:`LARGE_KINDS`), reproducible from ``seed``.

    Args:
        kind: ``"walls"``, ``"maze"``, ``"serpentine"`` or ``"columns"``.
        seed: RNG seed.
        size: side of the square world [m] (100-200 m intended; at least 20).
        height: ceiling height [m].
        cell: maze cell / corridor pitch [m] (``"maze"``, ``"serpentine"``; column pitch is half).
        name: world name (default ``<kind><seed>``).

    Raises:
        ValueError: unknown kind or unusable size.
    """
    if kind not in LARGE_KINDS:
        raise ValueError(f"large world kind: expected one of {LARGE_KINDS}, got {kind!r}")
    if not (math.isfinite(size) and size >= 20.0 and math.isfinite(height) and height > 1.0 and cell >= 4.0):
        raise ValueError(f"large world: need size >= 20 m, height > 1 m, cell >= 4 m (got {size}, {height}, {cell})")
    rng = np.random.default_rng(seed)
    half = size / 2.0
    boxes: list[Box] = []
    if kind == "walls":
        count = int(round(size * size / 600.0))
        for i in range(count):
            c = rng.uniform(-half + 5, half - 5, 2)
            ang = rng.uniform(-math.pi, math.pi)
            length = rng.uniform(0.1, 0.3) * size
            d = 0.5 * length * np.array([math.cos(ang), math.sin(ang)])
            a = np.clip(c - d, -half + 1, half - 1)
            b = np.clip(c + d, -half + 1, half - 1)
            h = height if rng.random() < 0.6 else rng.uniform(1.0, 3.0)
            boxes.append(_wall(f"wall_{i}", (float(a[0]), float(a[1])), (float(b[0]), float(b[1])), float(h)))
    elif kind == "maze":
        n = max(2, int(size // cell))
        pitch = size / n
        # walls between cells: east[i, j] between (i, j) and (i + 1, j); north[i, j] between (i, j) and (i, j + 1)
        east = np.ones((n - 1, n), dtype=bool)
        north = np.ones((n, n - 1), dtype=bool)
        seen = np.zeros((n, n), dtype=bool)
        stack = [(int(rng.integers(n)), int(rng.integers(n)))]
        seen[stack[0]] = True
        while stack:
            i, j = stack[-1]
            nbrs = [(i + di, j + dj) for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1))
                    if 0 <= i + di < n and 0 <= j + dj < n and not seen[i + di, j + dj]]
            if not nbrs:
                stack.pop()
                continue
            a, b = nbrs[int(rng.integers(len(nbrs)))]
            if a != i:
                east[min(a, i), j] = False
            else:
                north[i, min(b, j)] = False
            seen[a, b] = True
            stack.append((a, b))
        k = 0
        # merge runs of wall pieces along each grid line into one box
        for i in range(n - 1):
            x = -half + (i + 1) * pitch
            for j0, j in _runs(east[i, :]):
                boxes.append(_wall(f"maze_{k}", (x, -half + j0 * pitch), (x, -half + j * pitch), height))
                k += 1
        for j in range(n - 1):
            y = -half + (j + 1) * pitch
            for i0, i in _runs(north[:, j]):
                boxes.append(_wall(f"maze_{k}", (-half + i0 * pitch, y), (-half + i * pitch, y), height))
                k += 1
    elif kind == "serpentine":
        n = max(2, int(size // cell))
        pitch = size / n
        gap = min(0.5 * pitch + 2.0, 0.4 * size)
        for i in range(1, n):
            y = -half + i * pitch + rng.uniform(-0.1, 0.1) * pitch
            if i % 2:
                boxes.append(_wall(f"serp_{i}", (-half, y), (half - gap, y), height))
            else:
                boxes.append(_wall(f"serp_{i}", (-half + gap, y), (half, y), height))
    else:  # columns
        pitch = cell / 2.0
        n = max(2, int(size // pitch))
        k = 0
        for i in range(n):
            for j in range(n):
                if rng.random() < 0.25:
                    continue
                c = -half + (np.array([i, j]) + 0.5) * pitch + rng.uniform(-0.25, 0.25, 2) * pitch
                w = rng.uniform(0.5, 1.5)
                h = height if rng.random() < 0.7 else rng.uniform(1.0, 3.0)
                boxes.append(Box(name=f"column_{k}", center=(float(c[0]), float(c[1]), float(h / 2)),
                                 size=(float(w), float(w), float(h)), yaw=float(rng.uniform(0, math.pi / 2)),
                                 kind="box"))
                k += 1
    return World(name=name or f"{kind}{seed}", bounds_min=(-half, -half, 0.0), bounds_max=(half, half, height),
                 obstacles=tuple(boxes), ground=True,
                 description=f"generated {kind} world, {size:g} m, seed {seed}",
                 source=f"<large {kind} size={size:g} seed={seed}>")
