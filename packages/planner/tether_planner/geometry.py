"""Pure geometric collision checks against the boxes of a world file (no PyBullet).

Obstacles are boxes with a yaw about z (:class:`tether_planner.world.Box`, the sim's world-file format). All tests are
numpy-vectorized over many query points or footprints and all boxes at once. Units: metres,
radians, ``map`` frame, z up.

- :meth:`BoxSet.distance` — exact Euclidean distance from points to the nearest box (0 inside).
- :meth:`BoxSet.points_clear` — points (spheres of radius ``clearance``) free of every box.
- :meth:`BoxSet.segments_clear` — straight segments sampled at a resolution.
- :meth:`BoxSet.footprints_clear` — oriented rectangles (a ground robot's footprint, extruded to a
  height) against every box, separating-axis test in the plane plus a z-interval overlap.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tether_planner.world import Box, World


@dataclass(frozen=True)
class BoxSet:
    """Boxes as arrays, for vectorized tests.

    Attributes:
        centers: ``(N, 3)`` box centres [m].
        half: ``(N, 3)`` half extents along each box's own axes [m].
        cos_yaw, sin_yaw: ``(N,)`` of each box's yaw.
        names: box names, for messages.
    """

    centers: NDArray[np.float64]
    half: NDArray[np.float64]
    cos_yaw: NDArray[np.float64]
    sin_yaw: NDArray[np.float64]
    names: tuple[str, ...]

    @classmethod
    def from_boxes(cls, boxes: tuple[Box, ...] | list[Box]) -> "BoxSet":
        """Build from world-file boxes."""
        if not boxes:
            z = np.zeros((0, 3))
            return cls(z, z.copy(), np.zeros(0), np.zeros(0), ())
        centers = np.array([b.center for b in boxes], dtype=float)
        half = np.array([b.half_extents for b in boxes], dtype=float)
        yaw = np.array([b.yaw for b in boxes], dtype=float)
        return cls(centers, half, np.cos(yaw), np.sin(yaw), tuple(b.name for b in boxes))

    @classmethod
    def from_world(cls, world: World) -> "BoxSet":
        """All obstacles of ``world``."""
        return cls.from_boxes(world.obstacles)

    def __len__(self) -> int:
        return len(self.names)

    def __post_init__(self) -> None:
        # world-frame axis-aligned bounds of each box and its planar radius, for cheap culling
        ex = np.abs(self.cos_yaw) * self.half[:, 0] + np.abs(self.sin_yaw) * self.half[:, 1]
        ey = np.abs(self.sin_yaw) * self.half[:, 0] + np.abs(self.cos_yaw) * self.half[:, 1]
        ext = np.stack([ex, ey, self.half[:, 2]], axis=1) if len(self.names) else np.zeros((0, 3))
        object.__setattr__(self, "_aabb_lo", self.centers - ext)
        object.__setattr__(self, "_aabb_hi", self.centers + ext)
        object.__setattr__(self, "_radius_xy", np.hypot(self.half[:, 0], self.half[:, 1]))
        object.__setattr__(self, "_subsets", {})
        # for strip_distance_bound: box-frame plan coordinates are p @ _frame_m - _frame_k (x | y)
        c, sn = self.cos_yaw, self.sin_yaw
        cx, cy = self.centers[:, 0], self.centers[:, 1]
        object.__setattr__(self, "_frame_m", np.block([[c, -sn], [sn, c]]) if len(self.names) else np.zeros((2, 0)))
        object.__setattr__(self, "_frame_k", np.concatenate([c * cx + sn * cy, -sn * cx + c * cy]))
        object.__setattr__(self, "_half_xy", np.concatenate([self.half[:, 0], self.half[:, 1]]))
        object.__setattr__(self, "_axes_m", np.block([[c, -sn], [sn, c]]) if len(self.names) else np.zeros((2, 0)))
        object.__setattr__(self, "_centers_xy_t", self.centers[:, :2].T.copy())
        zeros = np.zeros(len(self.names))
        object.__setattr__(self, "_axes3", np.block([[c, -sn, zeros], [sn, c, zeros], [zeros, zeros, zeros + 1.0]])
                           if len(self.names) else np.zeros((3, 0)))
        object.__setattr__(self, "_half3", np.concatenate([self.half[:, 0], self.half[:, 1], self.half[:, 2]]))
        object.__setattr__(self, "_centers_t", self.centers.T.copy())
        object.__setattr__(self, "_ztop", self.centers[:, 2] + self.half[:, 2])
        object.__setattr__(self, "_zbot", self.centers[:, 2] - self.half[:, 2])

    def subset_cached(self, mask: NDArray[np.bool_]) -> "BoxSet":
        """:meth:`subset`, memoized per mask (a world has few distinct near-box sets)."""
        key = np.packbits(mask).tobytes()
        sub = self._subsets.get(key)
        if sub is None:
            sub = self if mask.all() else self.subset(mask)
            if len(self._subsets) < 4096:
                self._subsets[key] = sub
        return sub

    def subset(self, mask: NDArray[np.bool_]) -> "BoxSet":
        """The boxes where ``mask`` is True."""
        idx = np.flatnonzero(mask)
        return BoxSet(self.centers[idx], self.half[idx], self.cos_yaw[idx], self.sin_yaw[idx],
                      tuple(self.names[i] for i in idx))

    def near(self, lo: NDArray[np.float64], hi: NDArray[np.float64], margin: float) -> NDArray[np.bool_]:
        """Boxes whose world-frame bounds come within ``margin`` [m] of the box ``[lo, hi]``."""
        return ((self._aabb_lo <= hi + margin) & (self._aabb_hi >= lo - margin)).all(axis=1)

    def _local(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """``(M, N, 3)`` coordinates of ``(M, 3)`` points in each box's frame."""
        d = points[:, None, :] - self.centers[None, :, :]
        c, s = self.cos_yaw[None, :], self.sin_yaw[None, :]
        out = np.empty_like(d)
        out[..., 0] = c * d[..., 0] + s * d[..., 1]
        out[..., 1] = -s * d[..., 0] + c * d[..., 1]
        out[..., 2] = d[..., 2]
        return out

    def distance(self, points: ArrayLike) -> NDArray[np.float64]:
        """Distance from each point to the nearest box [m] (0 inside a box, inf with no boxes).

        Args:
            points: ``(M, 3)`` or ``(3,)`` points [m].
        """
        p = np.atleast_2d(np.asarray(points, dtype=float))
        if len(self) == 0:
            return np.full(p.shape[0], np.inf)
        q = np.maximum(np.abs(self._local(p)) - self.half[None, :, :], 0.0)
        return np.sqrt((q * q).sum(axis=2)).min(axis=1)

    def points_clear(self, points: ArrayLike, clearance: float = 0.0) -> NDArray[np.bool_]:
        """True for each point farther than ``clearance`` [m] from every box; NaN points are not clear.

        Args:
            points: ``(..., 3)`` points [m]; the result has shape ``(...)``.
            clearance: margin [m] (a sphere of this radius around each point must be free).
        """
        p = np.asarray(points, dtype=float)
        shape = p.shape[:-1]
        flat = p.reshape(-1, 3)
        finite = np.isfinite(flat).all(axis=1)
        if len(self) == 0:
            return finite.reshape(shape)
        flat = np.where(finite[:, None], flat, 0.0)
        if flat.shape[0] > 1:
            near = self.near(flat.min(axis=0), flat.max(axis=0), clearance)
            if not near.any():
                return finite.reshape(shape)
            boxes = self if near.all() else self.subset(near)
        else:
            boxes = self
        if flat.shape[0] > 300:  # measured crossover of the two methods
            hit = boxes._hits_per_box(flat, clearance)
        else:
            local = boxes._local(flat)
            q = np.maximum(np.abs(local) - boxes.half[None, :, :], 0.0)
            hit = ((q * q).sum(axis=2) <= clearance * clearance).any(axis=1)
        return (~hit & finite).reshape(shape)

    def _hits_per_box(self, flat: NDArray[np.float64], clearance: float) -> NDArray[np.bool_]:
        """``(M,)`` points within ``clearance`` of some box: per box, a world-bounds pre-filter, then
        the exact distance for the candidates only (faster than the full ``(M, N)`` table for many points)."""
        hit = np.zeros(flat.shape[0], dtype=bool)
        lo = self._aabb_lo - clearance
        hi = self._aabb_hi + clearance
        c2 = clearance * clearance
        for j in range(len(self.names)):
            idx = np.flatnonzero(((flat >= lo[j]) & (flat <= hi[j])).all(axis=1))
            if idx.size == 0:
                continue
            d = flat[idx] - self.centers[j]
            c, s = self.cos_yaw[j], self.sin_yaw[j]
            qx = np.maximum(np.abs(c * d[:, 0] + s * d[:, 1]) - self.half[j, 0], 0.0)
            qy = np.maximum(np.abs(-s * d[:, 0] + c * d[:, 1]) - self.half[j, 1], 0.0)
            qz = np.maximum(np.abs(d[:, 2]) - self.half[j, 2], 0.0)
            hit[idx[qx * qx + qy * qy + qz * qz <= c2]] = True
        return hit

    def strip_distance_bound(self, a_xy: NDArray[np.float64], b_xy: NDArray[np.float64],
                             z_lo: NDArray[np.float64], z_hi: NDArray[np.float64],
                             chord_a: NDArray[np.float64] | None = None,
                             chord_b: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """``(K, N)`` lower bound of the distance [m] from each vertical strip to each box.

        Strip ``k`` is the set of points over the plan-view segment ``a_xy[k] -> b_xy[k]`` with
        height in ``[z_lo[k], z_hi[k]]`` (a monotone tether arc lies in one). The plan-view gap is
        the largest separating-axis gap over the box's two axes and the segment's normal (a lower
        bound of the plan-view distance); the height gap is the interval gap; both combine as
        ``hypot`` because a box is a rectangle times an interval. 0 where they may touch.

        With ``chord_a``, ``chord_b`` the strip is also known to lie on or below the line through
        them in its vertical plane (a convex arc lies below its chord): a box entirely above that
        line is then as far as its separating-axis gap along the line's upward normal.

        Args:
            a_xy, b_xy: ``(K, 2)`` segment ends [m].
            z_lo, z_hi: ``(K,)`` height range [m].
            chord_a, chord_b: ``(K, 3)`` optional chord ends [m] (plan positions over the segment).
        """
        n = len(self.names)
        k = a_xy.shape[0]
        # plan coordinates of both ends in every box frame at once: (2K, 2) @ (2, 2N) - offsets
        ends = np.concatenate([a_xy, b_xy])
        loc = ends @ self._frame_m - self._frame_k                                   # (2K, 2N)
        la, lb_ = loc[:k], loc[k:]
        gap2 = np.maximum(np.minimum(la, lb_), -np.maximum(la, lb_)) - self._half_xy   # (K, 2N)
        gap = np.maximum(gap2[:, :n], gap2[:, n:])
        # the segment's own normal
        e = b_xy - a_xy
        norm = np.hypot(e[:, 0], e[:, 1])
        good = norm > 1e-12
        if good.any():
            nrm = np.zeros_like(e)
            nrm[good, 0] = -e[good, 1] / norm[good]
            nrm[good, 1] = e[good, 0] / norm[good]
            sup = np.abs(nrm @ self._axes_m) * self._half_xy                         # (K, 2N)
            gap_n = np.abs((nrm * a_xy).sum(axis=1)[:, None] - nrm @ self._centers_xy_t) - (sup[:, :n] + sup[:, n:])
            gap = np.maximum(gap, np.where(good[:, None], gap_n, -np.inf))
        gz = np.maximum(np.maximum(z_lo[:, None] - self._ztop, self._zbot - z_hi[:, None]), 0.0)
        out = np.hypot(np.maximum(gap, 0.0), gz)
        if chord_a is not None and chord_b is not None:
            d = chord_b - chord_a
            h = np.hypot(d[:, 0], d[:, 1])
            length = np.sqrt(h * h + d[:, 2] * d[:, 2])
            up = h > 1e-9
            if up.any():
                safe_h = np.where(up, h, 1.0)
                safe_l = np.where(up, length, 1.0)
                n3 = np.empty((k, 3))
                n3[:, 0] = -d[:, 2] * d[:, 0] / safe_h / safe_l
                n3[:, 1] = -d[:, 2] * d[:, 1] / safe_h / safe_l
                n3[:, 2] = h / safe_l
                proj = n3 @ self._axes3 * self._half3                                # (K, 3N) support terms
                sup = np.abs(proj[:, :n]) + np.abs(proj[:, n:2 * n]) + np.abs(proj[:, 2 * n:])
                gap_c = n3 @ self._centers_t - (n3 * chord_a).sum(axis=1)[:, None] - sup
                out = np.maximum(out, np.where(up[:, None], gap_c, -np.inf))
        return out

    def points_hit_boxes(self, points: NDArray[np.float64], pairs: NDArray[np.bool_],
                         clearance: float = 0.0) -> NDArray[np.bool_]:
        """``(K,)``: some point of group ``k`` is within ``clearance`` [m] of a box ``j`` with
        ``pairs[k, j]`` (the exact test of :meth:`points_clear`, restricted to the given pairs).

        Args:
            points: ``(K, n, 3)`` groups of points [m] (e.g. one tether each); NaN counts as a hit.
            pairs: ``(K, N)`` which boxes to test for each group.
        """
        hit = ~np.isfinite(points).all(axis=(1, 2))
        c2 = clearance * clearance
        for j in np.flatnonzero(pairs.any(axis=0)):
            rows = np.flatnonzero(pairs[:, j] & ~hit)
            if rows.size == 0:
                continue
            d = points[rows] - self.centers[j]
            cj, sj = self.cos_yaw[j], self.sin_yaw[j]
            qx = np.maximum(np.abs(cj * d[..., 0] + sj * d[..., 1]) - self.half[j, 0], 0.0)
            qy = np.maximum(np.abs(-sj * d[..., 0] + cj * d[..., 1]) - self.half[j, 1], 0.0)
            qz = np.maximum(np.abs(d[..., 2]) - self.half[j, 2], 0.0)
            hit[rows[(qx * qx + qy * qy + qz * qz <= c2).any(axis=1)]] = True
        return hit

    def first_hit(self, points: ArrayLike, clearance: float = 0.0) -> str | None:
        """Name of a box within ``clearance`` of some point, or None (for diagnostics)."""
        p = np.atleast_2d(np.asarray(points, dtype=float)).reshape(-1, 3)
        if len(self) == 0:
            return None
        q = np.maximum(np.abs(self._local(np.nan_to_num(p))) - self.half[None, :, :], 0.0)
        hits = ((q * q).sum(axis=2) <= clearance * clearance).any(axis=0)
        idx = np.flatnonzero(hits)
        return self.names[int(idx[0])] if idx.size else None

    def segments_clear(self, a: ArrayLike, b: ArrayLike, clearance: float = 0.0,
                       resolution: float = 0.02) -> NDArray[np.bool_]:
        """True for each straight segment ``a -> b`` whose samples (spacing <= ``resolution`` [m])
        are all farther than ``clearance`` [m] from every box.

        Every point of the segment is then at least ``clearance - resolution / 2`` from the boxes.

        Args:
            a, b: ``(K, 3)`` or ``(3,)`` end points [m].
        """
        a2 = np.atleast_2d(np.asarray(a, dtype=float))
        b2 = np.atleast_2d(np.asarray(b, dtype=float))
        a2, b2 = np.broadcast_arrays(a2, b2)
        longest = float(np.nanmax(np.linalg.norm(b2 - a2, axis=1))) if a2.size else 0.0
        n = max(2, int(np.ceil(longest / max(resolution, 1e-6))) + 1)
        t = np.linspace(0.0, 1.0, n)[None, :, None]
        pts = a2[:, None, :] + (b2 - a2)[:, None, :] * t
        return self.points_clear(pts, clearance).all(axis=1)

    def footprints_clear(self, poses: ArrayLike, length: float, width: float, height: float,
                         clearance: float = 0.0, z0: float = 0.0) -> NDArray[np.bool_]:
        """True for each footprint that overlaps no box.

        A footprint is a rectangle ``length x width`` [m] centred on ``(x, y)`` with heading
        ``yaw`` [rad], grown by ``clearance`` [m] on every side, extruded from ``z0`` to
        ``z0 + height`` [m]. Separating-axis test in the plane (4 axes) plus z-interval overlap.

        Args:
            poses: ``(K, 3)`` or ``(3,)`` rows ``x, y, yaw``.
        """
        P = np.atleast_2d(np.asarray(poses, dtype=float))
        finite = np.isfinite(P).all(axis=1)
        if len(self) == 0:
            return finite
        P0 = np.where(finite[:, None], P, 0.0)
        hl = np.array([length / 2.0 + clearance, width / 2.0 + clearance])
        # boxes out of reach of every footprint (planar radii) or above/below the body are skipped
        reach = float(np.hypot(hl[0], hl[1]))
        lo = np.array([P0[:, 0].min() - reach, P0[:, 1].min() - reach, z0 - clearance])
        hi = np.array([P0[:, 0].max() + reach, P0[:, 1].max() + reach, z0 + height + clearance])
        near = self.near(lo, hi, 0.0)
        if not near.any():
            return finite
        if not near.all():
            return self.subset(near).footprints_clear(P, length, width, height, clearance, z0)
        cr, sr = np.cos(P0[:, 2]), np.sin(P0[:, 2])
        # axes (K or N, 2): robot x, robot y, box x, box y
        r_ax = np.stack([np.stack([cr, sr], 1), np.stack([-sr, cr], 1)], 1)            # (K, 2, 2)
        b_ax = np.stack([np.stack([self.cos_yaw, self.sin_yaw], 1),
                         np.stack([-self.sin_yaw, self.cos_yaw], 1)], 1)              # (N, 2, 2)
        d = self.centers[None, :, :2] - P0[:, None, :2]                               # (K, N, 2)
        bh = self.half[:, :2]                                                          # (N, 2)
        separated = np.zeros(d.shape[:2], dtype=bool)
        # robot axes
        for i in range(2):
            ax = r_ax[:, i, :][:, None, :]                                             # (K, 1, 2)
            proj_d = np.abs((d * ax).sum(-1))
            proj_b = (bh[None, :, 0] * np.abs((ax * b_ax[None, :, 0, :]).sum(-1))
                      + bh[None, :, 1] * np.abs((ax * b_ax[None, :, 1, :]).sum(-1)))
            separated |= proj_d > hl[i] + proj_b
        # box axes
        for j in range(2):
            ax = b_ax[:, j, :][None, :, :]                                             # (1, N, 2)
            proj_d = np.abs((d * ax).sum(-1))
            proj_r = (hl[0] * np.abs((ax * r_ax[:, None, 0, :]).sum(-1))
                      + hl[1] * np.abs((ax * r_ax[:, None, 1, :]).sum(-1)))
            separated |= proj_d > bh[None, :, j] + proj_r
        zlo = self.centers[:, 2] - self.half[:, 2]
        zhi = self.centers[:, 2] + self.half[:, 2]
        z_sep = (zhi < z0 - clearance) | (zlo > z0 + height + clearance)
        separated |= z_sep[None, :]
        return separated.all(axis=1) & finite


def in_bounds(points: ArrayLike, lo: ArrayLike, hi: ArrayLike, margin: float = 0.0) -> NDArray[np.bool_]:
    """True for each ``(..., d)`` point inside ``[lo + margin, hi - margin]`` on every axis [m]."""
    p = np.asarray(points, dtype=float)
    lo_a = np.asarray(lo, dtype=float) + margin
    hi_a = np.asarray(hi, dtype=float) - margin
    with np.errstate(invalid="ignore"):
        return ((p >= lo_a) & (p <= hi_a)).all(axis=-1)


def footprint_corners(poses: ArrayLike, length: float, width: float) -> NDArray[np.float64]:
    """``(K, 4, 2)`` corners of rectangles ``length x width`` [m] at poses ``(K, 3)`` ``x, y, yaw``."""
    P = np.atleast_2d(np.asarray(poses, dtype=float))
    local = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]], dtype=float) * [length / 2.0, width / 2.0]
    c, s = np.cos(P[:, 2])[:, None], np.sin(P[:, 2])[:, None]
    x = P[:, 0:1] + c * local[None, :, 0] - s * local[None, :, 1]
    y = P[:, 1:2] + s * local[None, :, 0] + c * local[None, :, 1]
    return np.stack([x, y], axis=-1)
