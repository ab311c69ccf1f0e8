"""Dense, independent re-check of a finished path: does anything actually touch an obstacle?

Used to re-validate every success the planners report (benchmark and ``marsupial plan``). It shares
only the world file and the tether's shape definition with the planner; the tests themselves are
written differently on purpose:

- the path is re-interpolated at ``step`` [m] (default 0.02 m, finer than the planner's 0.05 m);
- UGV: rectangle-vs-rectangle overlap by corner containment and edge intersection (not the
  planner's separating-axis test), plus z-interval overlap, with no clearance;
- UAV: its sphere (radius only, no clearance) against boxes, bounds and the UGV body;
- tether: the curve recomputed at ``tether_step`` [m], its points tested against each box by
  projection onto the box's axes, its polyline length compared with the planned length (the shape
  must be what was planned), its length against the maximum, and its lowest point against the floor.

A failure is a real contact (zero clearance), so a tether-aware planner's paths, planned with
margins, should never fail; a baseline path whose tether runs through a wall does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tether_planner.geometry import footprint_corners
from tether_planner.checker import TeamChecker, interpolate_states, wrap_angle
from tether_planner.tether_shape import catenary_shapes, polyline_length, straight_shapes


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


def _points_inside_boxes(checker: TeamChecker, pts: NDArray[np.float64], margin: float) -> NDArray[np.bool_]:
    """``(M, N)``: point ``m`` within ``margin`` [m] of box ``n``, by projection on the box axes."""
    b = checker.boxes
    if len(b) == 0:
        return np.zeros((pts.shape[0], 0), dtype=bool)
    axes_x = np.stack([b.cos_yaw, b.sin_yaw, np.zeros_like(b.cos_yaw)], 1)
    axes_y = np.stack([-b.sin_yaw, b.cos_yaw, np.zeros_like(b.cos_yaw)], 1)
    rel = pts[:, None, :] - b.centers[None]
    px = np.abs(np.einsum("mnk,nk->mn", rel, axes_x)) - b.half[None, :, 0]
    py = np.abs(np.einsum("mnk,nk->mn", rel, axes_y)) - b.half[None, :, 1]
    pz = np.abs(rel[..., 2]) - b.half[None, :, 2]
    out = np.sqrt(np.maximum(px, 0) ** 2 + np.maximum(py, 0) ** 2 + np.maximum(pz, 0) ** 2)
    return out <= margin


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
    """``(K,)`` True where the UGV body (no clearance) overlaps a box (exact polygon test)."""
    b = checker.boxes
    u = checker.model.ugv
    k = poses.shape[0]
    if len(b) == 0:
        return np.zeros(k, dtype=bool)
    robot = footprint_corners(poses, u.length, u.width)                                # (K, 4, 2)
    loc = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]], dtype=float)
    bx = b.half[:, None, 0] * loc[None, :, 0]
    by = b.half[:, None, 1] * loc[None, :, 1]
    boxes = np.stack([b.centers[:, None, 0] + b.cos_yaw[:, None] * bx - b.sin_yaw[:, None] * by,
                      b.centers[:, None, 1] + b.sin_yaw[:, None] * bx + b.cos_yaw[:, None] * by], -1)  # (N, 4, 2)
    R = np.broadcast_to(robot[:, None], (k, len(b), 4, 2))
    B = np.broadcast_to(boxes[None], (k, len(b), 4, 2))
    overlap = _inside_convex(R, B).any(-1) | _inside_convex(B, R).any(-1)
    r1, r2 = R[..., :, None, :], np.roll(R, -1, axis=-2)[..., :, None, :]
    b1, b2 = B[..., None, :, :], np.roll(B, -1, axis=-2)[..., None, :, :]
    overlap |= _segments_intersect(r1, r2, b1, b2).any(axis=(-1, -2))
    zlo = b.centers[:, 2] - b.half[:, 2]
    zhi = b.centers[:, 2] + b.half[:, 2]
    z_overlap = (zhi >= 0.0) & (zlo <= u.height)
    return (overlap & z_overlap[None, :]).any(axis=1)


def revalidate_path(checker: TeamChecker, ugv: ArrayLike, uav: ArrayLike, step: float = 0.02,
                    tether_step: float = 0.02, length_tolerance: float = 0.02,
                    check_ugv: bool | None = None, chunk: int = 256) -> Revalidation:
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
        chunk: states per vectorized batch.
    """
    g = np.atleast_2d(np.asarray(ugv, dtype=float))
    u = np.atleast_2d(np.asarray(uav, dtype=float))
    if g.shape != u.shape or g.ndim != 2 or g.shape[1] != 3 or g.shape[0] == 0:
        return Revalidation(False, f"malformed path: UGV {g.shape}, UAV {u.shape}", 0, float("nan"))
    if not (np.isfinite(g).all() and np.isfinite(u).all()):
        return Revalidation(False, "path has non-finite values", 0, float("nan"))
    check_ugv = checker.check_ugv if check_ugv is None else check_ugv
    states_g, states_u, seg_of, frac_of = [g[:1]], [u[:1]], [np.array([0])], [np.array([0.0])]
    m = checker.model
    reach = max(math.hypot(m.ugv.length / 2, m.ugv.width / 2), math.hypot(*m.ugv.reel_offset[:2]))
    for i in range(len(g) - 1):
        d = max(float(np.linalg.norm(u[i + 1] - u[i])),
                float(np.hypot(*(g[i + 1, :2] - g[i, :2]))) + reach * abs(float(wrap_angle(g[i + 1, 2] - g[i, 2]))))
        n = max(1, math.ceil(d / step))
        t = np.arange(1, n + 1) / n
        gi, ui = interpolate_states(g[i], u[i], g[i + 1], u[i + 1], t)
        states_g.append(gi)
        states_u.append(ui)
        seg_of.append(np.full(n, i))
        frac_of.append(t)
    G, U = np.vstack(states_g), np.vstack(states_u)
    seg, frac = np.concatenate(seg_of), np.concatenate(frac_of)
    world = checker.world
    lo, hi = np.asarray(world.bounds_min), np.asarray(world.bounds_max)
    max_len = 0.0

    def where(j: int) -> str:
        return f"segment {int(seg[j])} at {float(frac[j]):.2f}, UAV at {np.round(U[j], 3).tolist()}"

    for s0 in range(0, len(G), chunk):
        gs, us = G[s0:s0 + chunk], U[s0:s0 + chunk]
        # UAV: sphere inside the bounds, touching no box and not the UGV body
        r = m.uav.radius
        out = ((us - r < lo) | (us + r > hi)).any(axis=1)
        if out.any():
            return Revalidation(False, f"UAV leaves the world bounds ({where(s0 + int(np.argmax(out)))})", len(G), max_len)
        hit = _points_inside_boxes(checker, us, r)
        if hit.any():
            j, n = np.argwhere(hit)[0]
            return Revalidation(False, f"UAV touches {checker.boxes.names[n]!r} ({where(s0 + int(j))})", len(G), max_len)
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
        reel = checker.reel_positions(gs)
        L = checker.tether_lengths(reel, us)
        max_len = max(max_len, float(L.max()))
        long_ = L > m.tether.max_length + 1e-9
        if long_.any():
            j = int(np.argmax(long_))
            return Revalidation(False, f"tether needs {L[j]:.2f} m > max {m.tether.max_length:.2f} m ({where(s0 + j)})",
                                len(G), max_len)
        n_pts = int(min(max(2, math.ceil(float(L.max()) / tether_step) + 1), 4 * m.tether.max_points))
        if m.tether.model == "straight":
            shapes = straight_shapes(reel, us, n_pts)
        else:
            shapes = catenary_shapes(reel, us, L, n_pts)
        if not shapes.valid.all():
            j = int(np.argmin(shapes.valid))
            return Revalidation(False, f"tether shape not computable ({where(s0 + j)})", len(G), max_len)
        poly = polyline_length(shapes.points)
        expect = np.where(shapes.taut, np.linalg.norm(us - reel, axis=1), L)
        bad_len = np.abs(poly - expect) > length_tolerance * np.maximum(expect, 1e-9) + 1e-6
        if bad_len.any():
            j = int(np.argmax(bad_len))
            return Revalidation(False, f"tether curve length {poly[j]:.3f} m differs from planned {expect[j]:.3f} m "
                                       f"({where(s0 + j)})", len(G), max_len)
        if world.ground and (shapes.points[..., 2] < 0.0).any():
            j = int(np.argmax((shapes.points[..., 2] < 0.0).any(axis=1)))
            return Revalidation(False, f"tether goes below the floor ({where(s0 + j)})", len(G), max_len)
        flat = shapes.points.reshape(-1, 3)
        hit = _points_inside_boxes(checker, flat, 0.0)
        if hit.any():
            p, n = np.argwhere(hit)[0]
            j = int(p) // shapes.points.shape[1]
            return Revalidation(False, f"tether touches {checker.boxes.names[n]!r} ({where(s0 + j)})", len(G), max_len)
    return Revalidation(True, "ok", len(G), max_len)
