"""Dense, independent re-check of a finished path: does anything actually touch an obstacle?

Used to re-validate every success the planners report (benchmark and ``marsupial plan``). It shares
only the world file and the tether's shape definition with the planner; the tests themselves are
written differently on purpose:

- the path is re-interpolated at ``step`` [m] (default 0.02 m, finer than the planner's 0.05 m);
- UGV: rectangle-vs-rectangle overlap by corner containment and edge intersection (not the
  planner's separating-axis test), plus z-interval overlap, with no clearance;
- UAV: its sphere (radius only, no clearance) against boxes, bounds and the UGV body;
- tether: the curve recomputed at ``tether_step`` [m] (at least ``MIN_TETHER_POINTS`` points, and
  its lowest point, the vertex, as one more: :func:`~tether_planner.tether_shape.catenary_polylines`),
  its points tested against each box by projection onto the box's axes, its polyline length compared
  with the planned length (the shape must be what was planned), its length against the maximum, and
  its points against the floor.

Every state and every tether point is tested; only the (point, box) pairs are culled, by a plan-view
grid over the boxes' bounds written for this module (:class:`_BoxGrid`: a box in the cells near its
rotated rectangle, each cell with its boxes' height range), not by the planner's enclosures. The
tethers of a batch are computed in sub-blocks of at most ``POINTS_PER_BLOCK`` points with reused work
arrays (:class:`~tether_planner.tether_shape.Scratch`); neither changes a point or a verdict. The length test holds for short and near-vertical slack tethers because the vertex is a
sample: without it, uniform samples cut the fold of a U-shaped tether and the polyline comes out up
to two sample spacings short (0.300 m for a 0.315 m tether hanging from a reel 0.3 m below the UAV).

A failure is a real contact (zero clearance), so a tether-aware planner's paths, planned with
margins, should never fail; a baseline path whose tether runs through a wall does.

Planned lengths (``length_rule="planned"``, the ``lengths`` argument): the tether of each re-checked
state has the length interpolated linearly between its segment's waypoint lengths (not the rule's);
it must not be shorter than the reel-UAV distance (beyond ``SHORT_TOLERANCE``, relative) nor longer
than the maximum, and each segment's length change must be within the reel's pay-out rate times the
segment's duration at the robots' nominal speeds (the model's one definition,
:func:`tether_planner.length_variable.max_payout`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tether_planner.geometry import footprint_corners
from tether_planner.checker import TeamChecker, interpolate_states, wrap_angle
from tether_planner.length_variable import max_payout
from tether_planner.tether_shape import Scratch, catenary_polylines, polyline_length, straight_shapes

#: Least uniform points per tether in the re-check (plus the vertex, see :func:`catenary_polylines`).
MIN_TETHER_POINTS = 65
#: Tether points per vectorized batch of states (bounds memory for long tethers).
POINTS_PER_BATCH = 400_000
#: Most tether points computed at once within a batch (a batch sized by a short first tether may
#: hold long ones); the points and the verdict do not depend on it.
POINTS_PER_BLOCK = 400_000
#: Planned lengths may fall this much (relative) short of the reel-UAV distance between the planner's
#: checked states before the re-check calls the tether too short (the chord of a turning UGV's reel
#: is not exactly convex along a motion).
SHORT_TOLERANCE = 1e-3


@dataclass(frozen=True)
class Revalidation:
    """Outcome of :func:`revalidate_path`.

    Attributes:
        ok: True when nothing touches.
        reason: first failure (``"ok"`` when none), with the segment, fraction and box name.
        checked_states: number of interpolated states checked.
        max_tether_length: largest tether length met along the path [m].
    """

    ok: bool
    reason: str
    checked_states: int
    max_tether_length: float


class _BoxGrid:
    """Which boxes a point can touch: a uniform plan-view grid over the boxes' world-frame bounds
    grown by ``margin`` [m] (written for the re-check, independent of the planner's culling). A box
    is listed only in the cells near its rotated rectangle, and each cell keeps its boxes' height
    range (:meth:`pairs3` drops points outside it before forming pairs).

    :meth:`pairs` returns every (point, box) pair whose grown bounds hold the point in plan view: a
    superset of the pairs within ``margin`` of each other, which the caller then tests exactly.
    """

    def __init__(self, checker: TeamChecker, margin: float, cell: float = 0.5) -> None:
        b = checker.boxes
        self.n = len(b)
        ex = np.abs(b.cos_yaw) * b.half[:, 0] + np.abs(b.sin_yaw) * b.half[:, 1]
        ey = np.abs(b.sin_yaw) * b.half[:, 0] + np.abs(b.cos_yaw) * b.half[:, 1]
        grow = margin + 1e-9
        self.lo = np.stack([b.centers[:, 0] - ex, b.centers[:, 1] - ey, b.centers[:, 2] - b.half[:, 2]], 1) - grow
        self.hi = np.stack([b.centers[:, 0] + ex, b.centers[:, 1] + ey, b.centers[:, 2] + b.half[:, 2]], 1) + grow
        self.cell = float(cell)
        if self.n == 0:
            return
        self.origin = self.lo[:, :2].min(axis=0)
        span = self.hi[:, :2].max(axis=0) - self.origin
        self.nx, self.ny = (int(v) + 1 for v in np.floor(span / self.cell))
        i0 = np.floor((self.lo[:, :2] - self.origin) / self.cell).astype(np.int64)
        i1 = np.floor((self.hi[:, :2] - self.origin) / self.cell).astype(np.int64)
        # a box is listed in the cells of its bounds that can hold a point within ``margin`` of its
        # rotated plan rectangle: the cell's centre within margin + half the cell's diagonal of it
        # (a yawed wall's bounds cover many cells it is far from). Slack for the rounding of a
        # point's cell index; the exact tests decide.
        reach = margin + self.cell * math.sqrt(0.5) + 1e-6 * (1.0 + self.cell)
        cells, owners = [], []
        for j in range(self.n):
            gx, gy = np.meshgrid(np.arange(i0[j, 0], i1[j, 0] + 1), np.arange(i0[j, 1], i1[j, 1] + 1), indexing="ij")
            gx, gy = gx.ravel(), gy.ravel()
            rx = self.origin[0] + (gx + 0.5) * self.cell - b.centers[j, 0]
            ry = self.origin[1] + (gy + 0.5) * self.cell - b.centers[j, 1]
            qx = np.maximum(np.abs(b.cos_yaw[j] * rx + b.sin_yaw[j] * ry) - b.half[j, 0], 0.0)
            qy = np.maximum(np.abs(-b.sin_yaw[j] * rx + b.cos_yaw[j] * ry) - b.half[j, 1], 0.0)
            near = qx * qx + qy * qy <= reach * reach
            cells.append(gx[near] * self.ny + gy[near])
            owners.append(np.full(int(near.sum()), j, dtype=np.int64))
        cell_of = np.concatenate(cells)
        # padded by one empty cell on every side: clipped indices of outside points land there
        gx, gy = cell_of // self.ny + 1, cell_of % self.ny + 1
        self.pny = self.ny + 2
        padded = gx * self.pny + gy
        order = np.argsort(padded, kind="stable")
        self.box_of = np.concatenate(owners)[order]
        n_cells = (self.nx + 2) * self.pny
        self.count = np.bincount(padded, minlength=n_cells).astype(np.int64)
        self.start = np.concatenate([[0], np.cumsum(self.count)[:-1]])
        # height range of each cell's boxes (grown bounds; empty cells: +inf / -inf, an empty range)
        self.cell_zlo = np.full(n_cells, np.inf)
        self.cell_zhi = np.full(n_cells, -np.inf)
        np.minimum.at(self.cell_zlo, padded, self.lo[np.concatenate(owners), 2])
        np.maximum.at(self.cell_zhi, padded, self.hi[np.concatenate(owners), 2])

    def _cells(self, x: NDArray[np.float64], y: NDArray[np.float64], scratch: Scratch | None = None
               ) -> NDArray[np.int64]:
        """Padded cell index of each plan position ``x, y`` [m] (outside points: the empty border)."""
        work = Scratch() if scratch is None else scratch
        ix = self._axis_cells(x, 0, self.nx, "cell_ix", work)
        iy = self._axis_cells(y, 1, self.ny, "cell_iy", work)
        ix *= self.pny
        ix += iy
        return ix

    def _axis_cells(self, v: NDArray[np.float64], axis: int, n: int, name: str, work: Scratch) -> NDArray[np.int64]:
        """Padded cell index along one plan axis (``axis`` 0: x, 1: y; ``n`` cells) of positions ``v``
        [m], in the scratch array ``name``."""
        tmp = work.get("cell_f", v.shape)
        # truncation instead of floor only moves points of the first row/column's outer half-cell
        # into it: more candidates, never fewer (the exact bounds test decides)
        np.subtract(v, self.origin[axis], out=tmp)
        tmp *= 1.0 / self.cell
        idx = work.get(name, v.shape, np.int64)
        np.copyto(idx, tmp, casting="unsafe")
        idx += 1
        np.clip(idx, 0, n + 1, out=idx)
        return idx

    def _expand(self, pts: NDArray[np.int64], cid: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """Every (point, box) pair of the points ``pts`` in cells ``cid`` (boxes in cell order)."""
        cnt = self.count[cid]
        total = int(cnt.sum())
        first = np.cumsum(cnt) - cnt
        pi = np.repeat(pts, cnt)
        bi = self.box_of[np.repeat(self.start[cid] - first, cnt) + np.arange(total)]
        return pi, bi

    def pairs3(self, x: NDArray[np.float64], y: NDArray[np.float64], z: NDArray[np.float64],
               scratch: Scratch | None = None) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """``(point index, box index)`` arrays for points given by coordinate arrays ``x, y, z`` [m]
        (``(M,)`` each): the pairs whose grown bounds hold the point in all three axes, the same as
        :meth:`pairs` followed by the height test. Points outside their cell's height range (the
        boxes' grown bounds there) are dropped before any pair is formed."""
        if self.n == 0 or x.shape[0] == 0:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        work = Scratch() if scratch is None else scratch
        m = x.shape
        cid = self._cells(x, y, work)
        bound = np.take(self.cell_zlo, cid, out=work.get("cell_z", m))
        near = np.greater_equal(z, bound, out=work.get("near", m, np.bool_))
        np.take(self.cell_zhi, cid, out=bound)
        near &= np.less_equal(z, bound, out=work.get("near2", m, np.bool_))
        pts = np.flatnonzero(near)
        if pts.size == 0:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        pi, bi = self._expand(pts, cid[pts])
        px, py, pz = x[pi], y[pi], z[pi]
        keep = ((px >= self.lo[bi, 0]) & (px <= self.hi[bi, 0]) & (py >= self.lo[bi, 1]) & (py <= self.hi[bi, 1])
                & (pz >= self.lo[bi, 2]) & (pz <= self.hi[bi, 2]))
        return pi[keep], bi[keep]

    def pairs(self, xy: NDArray[np.float64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """``(point index, box index)`` arrays for ``(M, 2+)`` points (plan-view bounds test)."""
        if self.n == 0 or xy.shape[0] == 0:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        ix = self._cells(xy[:, 0], xy[:, 1])
        cnt = self.count[ix]
        pts = np.flatnonzero(cnt)
        if pts.size == 0:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        pi, bi = self._expand(pts, ix[pts])
        p = xy[pi]
        keep = ((p[:, 0] >= self.lo[bi, 0]) & (p[:, 0] <= self.hi[bi, 0])
                & (p[:, 1] >= self.lo[bi, 1]) & (p[:, 1] <= self.hi[bi, 1]))
        return pi[keep], bi[keep]


def _grid(checker: TeamChecker, margin: float) -> _BoxGrid:
    """The re-check's grid for ``checker``'s boxes and ``margin``, built once per checker."""
    cache = checker.__dict__.setdefault("_recheck_box_grids", {})
    grid = cache.get(margin)
    if grid is None:
        grid = cache[margin] = _BoxGrid(checker, margin)
    return grid


def _points_touch(checker: TeamChecker, pts: NDArray[np.float64] | tuple[NDArray[np.float64], ...],
                  margin: float, scratch: Scratch | None = None) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """``(point, box)`` pairs with the point within ``margin`` [m] of the box (closed), by projection on
    the box axes, for ``(M, 3)`` points or their coordinate arrays ``(x, y, z)`` (``(M,)`` each);
    candidates from :class:`_BoxGrid`. Pairs come in increasing point order, a point's boxes in
    increasing box order."""
    x, y, z = (pts[:, 0], pts[:, 1], pts[:, 2]) if isinstance(pts, np.ndarray) else pts
    grid = _grid(checker, margin)
    pi, bi = grid.pairs3(x, y, z, scratch)
    if pi.size == 0:
        return pi, bi
    b = checker.boxes
    cen = b.centers[bi]
    rx, ry, rz = x[pi] - cen[:, 0], y[pi] - cen[:, 1], z[pi] - cen[:, 2]
    c, s = b.cos_yaw[bi], b.sin_yaw[bi]
    px = np.maximum(np.abs(c * rx + s * ry) - b.half[bi, 0], 0.0)
    py = np.maximum(np.abs(-s * rx + c * ry) - b.half[bi, 1], 0.0)
    pz = np.maximum(np.abs(rz) - b.half[bi, 2], 0.0)
    touch = px * px + py * py + pz * pz <= margin * margin
    return pi[touch], bi[touch]


def _points_inside_boxes(checker: TeamChecker, pts: NDArray[np.float64], margin: float) -> NDArray[np.bool_]:
    """``(M, N)``: point ``m`` within ``margin`` [m] of box ``n``, by projection on the box axes."""
    out = np.zeros((pts.shape[0], len(checker.boxes)), dtype=bool)
    pi, bi = _points_touch(checker, pts, margin)
    out[pi, bi] = True
    return out


def _segments_intersect(p1, p2, q1, q2) -> NDArray[np.bool_]:
    """Proper or touching intersection of 2-D segments (broadcast arrays ``(..., 2)``)."""
    def cross(o, a, b):
        return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])
    d1, d2 = cross(q1, q2, p1), cross(q1, q2, p2)
    d3, d4 = cross(p1, p2, q1), cross(p1, p2, q2)
    return (d1 * d2 <= 0) & (d3 * d4 <= 0)


def _inside_convex(poly: NDArray[np.float64], pts: NDArray[np.float64]) -> NDArray[np.bool_]:
    """``pts (..., P, 2)`` inside convex counter-clockwise-or-clockwise polygons ``poly (..., 4, 2)``."""
    a = poly[..., :, None, :]
    b = np.roll(poly, -1, axis=-2)[..., :, None, :]
    p = pts[..., None, :, :]
    cr = (b[..., 0] - a[..., 0]) * (p[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (p[..., 0] - a[..., 0])
    return (cr >= 0).all(axis=-2) | (cr <= 0).all(axis=-2)


def footprints_touch(checker: TeamChecker, poses: NDArray[np.float64]) -> NDArray[np.bool_]:
    """``(K,)`` True where the UGV body (no clearance) overlaps a box (exact polygon test: corner
    containment and edge intersection, plus z-interval overlap), for the (pose, box) pairs close
    enough in plan view to touch at all."""
    b = checker.boxes
    u = checker.model.ugv
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    k = poses.shape[0]
    out = np.zeros(k, dtype=bool)
    if len(b) == 0 or k == 0:
        return out
    reach = math.hypot(u.length / 2, u.width / 2)
    pi, bi = _grid(checker, reach).pairs(poses[:, :2])
    zlo = b.centers[:, 2] - b.half[:, 2]
    zhi = b.centers[:, 2] + b.half[:, 2]
    z_overlap = (zhi >= 0.0) & (zlo <= u.height)
    sel = z_overlap[bi]
    pi, bi = pi[sel], bi[sel]
    if pi.size == 0:
        return out
    R = footprint_corners(poses[pi], u.length, u.width)                                   # (P, 4, 2)
    loc = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]], dtype=float)
    bx = b.half[bi, None, 0] * loc[None, :, 0]
    by = b.half[bi, None, 1] * loc[None, :, 1]
    B = np.stack([b.centers[bi, None, 0] + b.cos_yaw[bi, None] * bx - b.sin_yaw[bi, None] * by,
                  b.centers[bi, None, 1] + b.sin_yaw[bi, None] * bx + b.cos_yaw[bi, None] * by], -1)  # (P, 4, 2)
    overlap = _inside_convex(R, B).any(-1) | _inside_convex(B, R).any(-1)
    r1, r2 = R[..., :, None, :], np.roll(R, -1, axis=-2)[..., :, None, :]
    b1, b2 = B[..., None, :, :], np.roll(B, -1, axis=-2)[..., None, :, :]
    overlap |= _segments_intersect(r1, r2, b1, b2).any(axis=(-1, -2))
    out[pi[overlap]] = True
    return out


def revalidate_path(checker: TeamChecker, ugv: ArrayLike, uav: ArrayLike, step: float = 0.02,
                    tether_step: float = 0.02, length_tolerance: float = 0.02,
                    check_ugv: bool | None = None, chunk: int = 2048,
                    lengths: ArrayLike | None = None) -> Revalidation:
    """Re-check a path densely (see the module docstring).

    Args:
        checker: supplies the world, the robots and the tether rule (its margins are not used).
        ugv: ``(W, 3)`` UGV poses ``x, y, yaw`` [m, rad] of the path vertices.
        uav: ``(W, 3)`` UAV positions [m].
        step: largest displacement of any robot point between checked states [m].
        tether_step: spacing of the tether check points [m].
        length_tolerance: allowed relative mismatch between the recomputed curve's polyline length
            and the planned length (discretisation of sharp U shapes makes it slightly shorter).
        check_ugv: check the UGV body (default: the checker's ``check_ugv``).
        chunk: most states per vectorized batch (fewer for long tethers, see ``POINTS_PER_BATCH``).
        lengths: ``(W,)`` planned tether lengths [m] of the vertices (``length_rule="planned"``);
            None: the checker's length rule.
    """
    g = np.atleast_2d(np.asarray(ugv, dtype=float))
    u = np.atleast_2d(np.asarray(uav, dtype=float))
    if g.shape != u.shape or g.ndim != 2 or g.shape[1] != 3 or g.shape[0] == 0:
        return Revalidation(False, f"malformed path: UGV {g.shape}, UAV {u.shape}", 0, float("nan"))
    if not (np.isfinite(g).all() and np.isfinite(u).all()):
        return Revalidation(False, "path has non-finite values", 0, float("nan"))
    lv = None
    if lengths is not None:
        lv = np.asarray(lengths, dtype=float).reshape(-1)
        if lv.shape != (g.shape[0],):
            return Revalidation(False, f"malformed path: {lv.size} tether lengths for {g.shape[0]} vertices", 0,
                                float("nan"))
        if not np.isfinite(lv).all():
            return Revalidation(False, "path has non-finite tether lengths", 0, float("nan"))
    check_ugv = checker.check_ugv if check_ugv is None else check_ugv
    states_g, states_u, seg_of, frac_of = [g[:1]], [u[:1]], [np.array([0])], [np.array([0.0])]
    states_l = [] if lv is None else [lv[:1]]
    m = checker.model
    reach = max(math.hypot(m.ugv.length / 2, m.ugv.width / 2), math.hypot(*m.ugv.reel_offset[:2]))
    for i in range(len(g) - 1):
        d = max(float(np.linalg.norm(u[i + 1] - u[i])),
                float(np.hypot(*(g[i + 1, :2] - g[i, :2]))) + reach * abs(float(wrap_angle(g[i + 1, 2] - g[i, 2]))))
        if lv is not None:
            dl = abs(float(lv[i + 1] - lv[i]))
            allowed = max_payout(m, g[i], u[i], g[i + 1], u[i + 1])
            if dl > allowed * (1.0 + 1e-9) + 1e-9:
                return Revalidation(False, f"tether length changes by {dl:.3f} m on segment {i}, more than the "
                                           f"reel's {allowed:.3f} m at {m.tether.payout_rate:g} m/s", 0, float("nan"))
            d = max(d, dl)
        n = max(1, math.ceil(d / step))
        t = np.arange(1, n + 1) / n
        gi, ui = interpolate_states(g[i], u[i], g[i + 1], u[i + 1], t)
        states_g.append(gi)
        states_u.append(ui)
        if lv is not None:
            states_l.append(lv[i] + (lv[i + 1] - lv[i]) * t)
        seg_of.append(np.full(n, i))
        frac_of.append(t)
    G, U = np.vstack(states_g), np.vstack(states_u)
    seg, frac = np.concatenate(seg_of), np.concatenate(frac_of)
    world = checker.world
    lo, hi = np.asarray(world.bounds_min), np.asarray(world.bounds_max)
    max_len = 0.0

    def where(j: int) -> str:
        return f"segment {int(seg[j])} at {float(frac[j]):.2f}, UAV at {np.round(U[j], 3).tolist()}"

    # all states' lengths first: the spacing of the tether points is set per batch from its longest
    reel_all = checker.reel_positions(G)
    L_all = checker.tether_lengths(reel_all, U) if lv is None else np.concatenate(states_l)
    work = Scratch()                # the batches' large work arrays, reused from batch to batch
    s0 = 0
    while s0 < len(G):
        # batches of about POINTS_PER_BATCH tether points, so memory stays bounded for long tethers
        n_pts = _tether_points(float(L_all[s0]), tether_step, m.tether.max_points)
        size = max(8, min(chunk, POINTS_PER_BATCH // n_pts))
        gs, us = G[s0:s0 + size], U[s0:s0 + size]
        # UAV: sphere inside the bounds, touching no box and not the UGV body
        r = m.uav.radius
        out = ((us - r < lo) | (us + r > hi)).any(axis=1)
        if out.any():
            return Revalidation(False, f"UAV leaves the world bounds ({where(s0 + int(np.argmax(out)))})", len(G), max_len)
        pi, bi = _points_touch(checker, us, r)
        if pi.size:
            j = int(pi.min())
            n = int(bi[pi == j][0])
            return Revalidation(False, f"UAV touches {checker.boxes.names[n]!r} ({where(s0 + j)})", len(G), max_len)
        c, s = np.cos(gs[:, 2]), np.sin(gs[:, 2])
        dx, dy = us[:, 0] - gs[:, 0], us[:, 1] - gs[:, 1]
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        inside_body = ((np.abs(lx) < m.ugv.length / 2 + r) & (np.abs(ly) < m.ugv.width / 2 + r)
                       & (us[:, 2] - r < m.ugv.height))
        # corner regions of the rounded box: exact distance
        qx = np.maximum(np.abs(lx) - m.ugv.length / 2, 0)
        qy = np.maximum(np.abs(ly) - m.ugv.width / 2, 0)
        qz = np.maximum(us[:, 2] - m.ugv.height, 0)
        inside_body &= qx * qx + qy * qy + qz * qz < r * r
        if inside_body.any():
            return Revalidation(False, f"UAV touches the UGV ({where(s0 + int(np.argmax(inside_body)))})", len(G), max_len)
        # UGV body
        if check_ugv:
            corners = footprint_corners(gs, m.ugv.length, m.ugv.width)
            outg = ((corners < lo[:2]) | (corners > hi[:2])).any(axis=(1, 2))
            if outg.any():
                return Revalidation(False, f"UGV leaves the world bounds ({where(s0 + int(np.argmax(outg)))})", len(G), max_len)
            touch = footprints_touch(checker, gs)
            if touch.any():
                return Revalidation(False, f"UGV touches an obstacle ({where(s0 + int(np.argmax(touch)))})", len(G), max_len)
        # tether
        reel = reel_all[s0:s0 + size]
        L = L_all[s0:s0 + size]
        max_len = max(max_len, float(L.max()))
        long_ = L > m.tether.max_length + 1e-9
        if long_.any():
            j = int(np.argmax(long_))
            return Revalidation(False, f"tether needs {L[j]:.2f} m > max {m.tether.max_length:.2f} m ({where(s0 + j)})",
                                len(G), max_len)
        if lv is not None:
            chord = np.linalg.norm(us - reel, axis=1)
            short = L < np.maximum(chord * (1.0 - SHORT_TOLERANCE), m.tether.min_length - 1e-9)
            if short.any():
                j = int(np.argmax(short))
                return Revalidation(False, f"planned tether {L[j]:.3f} m is shorter than the reel-UAV distance "
                                           f"{chord[j]:.3f} m (or the shortest length) ({where(s0 + j)})",
                                    len(G), max_len)
        n_pts = _tether_points(float(L.max()), tether_step, m.tether.max_points)
        # the batch's tethers, all with n_pts points, in sub-blocks of at most POINTS_PER_BLOCK points
        # (a batch sized by its first, short tether can hold long ones: 2048 x 1601 points); the
        # batch's first failure is the one the whole batch at once gives: the first failing test in
        # the order below, at its first state
        first: tuple[int, int, str] | None = None
        per = max(1, POINTS_PER_BLOCK // (n_pts + 1))
        for b0 in range(0, len(us), per):
            found = _tether_failure(checker, reel[b0:b0 + per], us[b0:b0 + per], L[b0:b0 + per], n_pts,
                                    length_tolerance, work)
            if found is not None:
                rank, j, msg = found
                if first is None or rank < first[0]:
                    first = (rank, b0 + j, msg)
                if rank == 0:
                    break                   # nothing in a later sub-block comes first
        if first is not None:
            return Revalidation(False, f"{first[2]} ({where(s0 + first[1])})", len(G), max_len)
        s0 += size
    return Revalidation(True, "ok", len(G), max_len)


def _tether_failure(checker: TeamChecker, reel: NDArray[np.float64], us: NDArray[np.float64], L: NDArray[np.float64],
                    n_pts: int, length_tolerance: float, work: Scratch) -> tuple[int, int, str] | None:
    """The first failure of the tethers ``reel -> us`` (``(K, 3)`` [m]) of lengths ``L`` [m], each with
    ``n_pts`` uniform points (plus the vertex): ``(rank, state, message)`` with the rank of the test
    (0 shape not computable, 1 polyline length, 2 floor, 3 box contact) and the first state failing
    it, for the lowest failing rank; None when every tether is clear."""
    m = checker.model
    if m.tether.model == "straight":
        shapes = straight_shapes(reel, us, n_pts)
    else:
        shapes = catenary_polylines(reel, us, L, n_pts, scratch=work)
    if not shapes.valid.all():
        return 0, int(np.argmin(shapes.valid)), "tether shape not computable"
    poly = polyline_length(shapes.points, scratch=work)
    expect = np.where(shapes.taut, np.linalg.norm(us - reel, axis=1), L)
    bad_len = np.abs(poly - expect) > length_tolerance * np.maximum(expect, 1e-9) + 1e-6
    if bad_len.any():
        j = int(np.argmax(bad_len))
        return 1, j, f"tether curve length {poly[j]:.3f} m differs from planned {expect[j]:.3f} m"
    # per coordinate, state-major (contiguous for catenary_polylines' coordinate-major points)
    xs, ys, zs = (shapes.points[..., i].ravel() for i in range(3))
    if checker.world.ground and (zs < 0.0).any():
        return 2, int(np.argmax(zs < 0.0)) // shapes.points.shape[1], "tether goes below the floor"
    pi, bi = _points_touch(checker, (xs, ys, zs), 0.0, scratch=work)
    if pi.size:
        p = int(pi.min())
        n = int(bi[pi == p][0])
        return 3, p // shapes.points.shape[1], f"tether touches {checker.boxes.names[n]!r}"
    return None


def _tether_points(longest: float, step: float, max_points: int) -> int:
    """Uniform points per tether for the re-check: spacing ``step`` [m] for the batch's longest tether,
    at least ``MIN_TETHER_POINTS`` (short tethers bend sharply at their scale), at most ``4 * max_points``."""
    if not math.isfinite(longest):
        return MIN_TETHER_POINTS
    return int(min(max(MIN_TETHER_POINTS, math.ceil(longest / step) + 1), 4 * max_points))
