"""The shortest ground path for the UGV, ignoring the UAV and the tether: the reference UGV path
lengths are reported against.

Any valid UGV pose keeps its footprint (grown by the clearance) off every box that reaches the body's
height band, so its centre stays at least the inscribed radius ``r = width / 2 + clearance`` [m] from
those boxes in plan view, and ``r`` inside the world bounds. The shortest path of a point in that
inflated map is therefore no longer than any valid UGV path between the same positions. It is found on
a grid:

1. cells of ``cell`` metres are blocked when their centre lies within ``r - cell / sqrt(2)`` of a box
   (so a blocked cell is blocked everywhere: the free region is over-approximated by at most a cell);
2. an 8-connected A* from the start cell to the goal cell, then the path string-pulled (each vertex
   joined to the farthest later one in line of sight over free cells), measured from the true start
   and goal positions.

The result is a lower bound of the UGV path length up to the grid's error (string-pulling leaves the
path within about a cell of the taut shortest path), and it ignores the footprint's turning and
length (a 1 m long robot needs more room to turn than its inscribed circle). None when the goal is
not connected to the start in the inflated map.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tether_planner.checker import TeamChecker


@dataclass(frozen=True)
class GroundPath:
    """Outcome of :func:`shortest_ground_path`.

    Attributes:
        length: path length [m] from start to goal position.
        points: ``(P, 2)`` string-pulled path [m] from start to goal.
        cell: grid cell size used [m].
    """

    length: float
    points: NDArray[np.float64]
    cell: float


def _blocked_grid(checker: TeamChecker, cell: float, radius: float | None = None, conservative: bool = False
                  ) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
    """``(nx, ny)`` blocked cells and the grid origin (centre of cell 0, 0) [m].

    A cell is blocked when its centre is within ``radius - cell / sqrt(2)`` of a box or a bound (all
    of the cell is then too close: free space over-approximated, for lower bounds), or with
    ``conservative`` within ``radius + cell / sqrt(2)`` (all of a free cell is far enough: for guides).
    """
    m = checker.model.ugv
    r = m.width / 2.0 + m.clearance if radius is None else float(radius)
    lo = np.asarray(checker.world.bounds_min[:2], dtype=float)
    hi = np.asarray(checker.world.bounds_max[:2], dtype=float)
    nx, ny = (int(v) for v in np.ceil((hi - lo) / cell))
    origin = lo + cell / 2.0
    xs = origin[0] + cell * np.arange(nx)
    ys = origin[1] + cell * np.arange(ny)
    shrink = r + cell / math.sqrt(2.0) if conservative else max(r - cell / math.sqrt(2.0), 0.0)
    blocked = np.zeros((nx, ny), dtype=bool)
    blocked[xs < lo[0] + shrink, :] = True
    blocked[xs > hi[0] - shrink, :] = True
    blocked[:, ys < lo[1] + shrink] = True
    blocked[:, ys > hi[1] - shrink] = True
    b = checker.boxes
    for j in range(len(b)):
        z0, z1 = b.centers[j, 2] - b.half[j, 2], b.centers[j, 2] + b.half[j, 2]
        if z1 < -m.clearance or z0 > m.height + m.clearance:
            continue  # above the body (a lintel) or below the floor
        c, s = b.cos_yaw[j], b.sin_yaw[j]
        ex = abs(c) * b.half[j, 0] + abs(s) * b.half[j, 1] + shrink
        ey = abs(s) * b.half[j, 0] + abs(c) * b.half[j, 1] + shrink
        i0 = max(int(math.floor((b.centers[j, 0] - ex - origin[0]) / cell)), 0)
        i1 = min(int(math.ceil((b.centers[j, 0] + ex - origin[0]) / cell)), nx - 1)
        k0 = max(int(math.floor((b.centers[j, 1] - ey - origin[1]) / cell)), 0)
        k1 = min(int(math.ceil((b.centers[j, 1] + ey - origin[1]) / cell)), ny - 1)
        if i1 < i0 or k1 < k0:
            continue
        gx, gy = np.meshgrid(xs[i0:i1 + 1] - b.centers[j, 0], ys[k0:k1 + 1] - b.centers[j, 1], indexing="ij")
        qx = np.maximum(np.abs(c * gx + s * gy) - b.half[j, 0], 0.0)
        qy = np.maximum(np.abs(-s * gx + c * gy) - b.half[j, 1], 0.0)
        blocked[i0:i1 + 1, k0:k1 + 1] |= qx * qx + qy * qy < shrink * shrink
    return blocked, origin


def _line_free(blocked: NDArray[np.bool_], a: NDArray[np.float64], b: NDArray[np.float64]) -> bool:
    """Cells along the grid-coordinate segment ``a -> b`` (sampled at a quarter cell) are all free."""
    n = max(2, int(math.ceil(4.0 * float(np.abs(b - a).max()))) + 1)
    t = np.linspace(0.0, 1.0, n)[:, None]
    ij = np.rint(a[None, :] + (b - a)[None, :] * t).astype(int)
    return not bool(blocked[ij[:, 0], ij[:, 1]].any())


def shortest_ground_path(checker: TeamChecker, start: ArrayLike, goal: ArrayLike, cell: float | None = None,
                         radius: float | None = None, conservative: bool = False) -> GroundPath | None:
    """Shortest path of the UGV's centre from ``start`` to ``goal`` (plan positions [m]; a yaw is
    ignored) in the map inflated by its inscribed radius (see the module docstring).

    Args:
        checker: world and UGV model.
        cell: grid cell [m]; default 0.1 m for worlds up to 20 m across, else ``extent / 800`` (at most
            0.25 m).
        radius: clearance of the centre from boxes and bounds [m] (default: the inscribed radius
            ``width / 2 + clearance``, which makes the length a lower bound).
        conservative: block every cell any of whose points is within ``radius`` (a guide path whose
            cells are all far enough; the cells within ``radius`` of the start and goal that the
            lower-bound grid leaves free are freed so the ends connect). Default False: the lower bound.
    """
    s = np.asarray(start, dtype=float).reshape(-1)[:2]
    g = np.asarray(goal, dtype=float).reshape(-1)[:2]
    lo = np.asarray(checker.world.bounds_min[:2], dtype=float)
    hi = np.asarray(checker.world.bounds_max[:2], dtype=float)
    if cell is None:
        extent = float((hi - lo).max())
        cell = 0.1 if extent <= 20.0 else min(extent / 800.0, 0.25)
    blocked, origin = _blocked_grid(checker, cell, radius, conservative)
    nx, ny = blocked.shape
    if conservative:
        loose, _ = _blocked_grid(checker, cell)
        xs = origin[0] + cell * np.arange(nx)
        ys = origin[1] + cell * np.arange(ny)
        r_end = (radius or 0.0) + cell
        for p in (s, g):
            near = np.hypot(xs[:, None] - p[0], ys[None, :] - p[1]) <= r_end
            blocked &= ~(near & ~loose)

    def to_cell(p: NDArray[np.float64]) -> tuple[int, int]:
        ij = np.clip(np.rint((p - origin) / cell).astype(int), 0, [nx - 1, ny - 1])
        return int(ij[0]), int(ij[1])

    sc, gc = to_cell(s), to_cell(g)
    # a valid pose's own cell may be marked blocked by the conservative rounding: free the end cells
    blocked[sc] = blocked[gc] = False
    free = ~blocked
    steps = [(1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0),
             (1, 1, math.sqrt(2)), (1, -1, math.sqrt(2)), (-1, 1, math.sqrt(2)), (-1, -1, math.sqrt(2))]
    dist = np.full((nx, ny), np.inf)
    parent = np.full((nx, ny, 2), -1, dtype=np.int32)
    dist[sc] = 0.0
    heap = [(math.hypot(sc[0] - gc[0], sc[1] - gc[1]), 0.0, sc)]
    found = False
    while heap:
        _, d, (i, j) = heapq.heappop(heap)
        if (i, j) == gc:
            found = True
            break
        if d > dist[i, j]:
            continue
        for di, dj, w in steps:
            a, b = i + di, j + dj
            if not (0 <= a < nx and 0 <= b < ny) or not free[a, b]:
                continue
            if di and dj and not (free[i + di, j] and free[i, j + dj]):
                continue  # no corner cutting
            nd = d + w
            if nd < dist[a, b]:
                dist[a, b] = nd
                parent[a, b] = (i, j)
                heapq.heappush(heap, (nd + math.hypot(a - gc[0], b - gc[1]), nd, (a, b)))
    if not found:
        return None
    cells = [gc]
    while cells[-1] != sc:
        p = parent[cells[-1]]
        cells.append((int(p[0]), int(p[1])))
    cells.reverse()
    grid_pts = np.array(cells, dtype=float)
    # string-pulling: from each kept vertex, jump to the farthest cell in line of sight
    keep = [0]
    i = 0
    while i < len(grid_pts) - 1:
        lo_j, hi_j = i + 1, len(grid_pts) - 1
        best = lo_j
        # line of sight is not monotone in j in general; scan back from the end in halving steps
        j = hi_j
        while j > best:
            if _line_free(blocked, grid_pts[i], grid_pts[j]):
                best = j
                break
            j = best + (j - best) // 2 if j - best > 8 else j - 1
        keep.append(best)
        i = best
    # second pass over the kept vertices: join each to the farthest later one in sight
    kept = grid_pts[keep]
    out = [0]
    i = 0
    while i < len(kept) - 1:
        j = len(kept) - 1
        while j > i + 1 and not _line_free(blocked, kept[i], kept[j]):
            j -= 1
        out.append(j)
        i = j
    pts = origin + cell * kept[out]
    pts[0], pts[-1] = s, g
    length = float(np.hypot(*np.diff(pts, axis=0).T).sum())
    return GroundPath(length=length, points=pts, cell=float(cell))
