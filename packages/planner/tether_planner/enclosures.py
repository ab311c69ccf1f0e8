"""Conservative enclosures of tethers, used by :class:`~tether_planner.checker.TeamChecker` to skip
sampling tethers that cannot touch a box or the floor.

Each tether is enclosed without sampling it densely, in two levels:

(0) the vertical strip over its plan-view chord between the lowest point of its focal spheroid and
    its higher end, below its chord (:func:`~tether_planner.tether_shape.lowest_bound`, no solve);
(1) for the doubtful ones, ``ARC_POINTS`` points of the curve (one solve each) split it into
    sub-arcs, each in a narrower strip (:func:`~tether_planner.tether_shape.arc_bounds`).

A tether whose enclosure keeps ``clearance + BOUND_MARGIN`` [m] from every box and whose enclosure
bottom is ``BOUND_MARGIN`` above the floor margin is valid as is: its sampled points lie inside the
enclosure and would all pass. The others must be sampled and tested against the boxes their
enclosure comes near.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tether_planner.geometry import BoxSet
from tether_planner.tether_shape import arc_bounds, lowest_bound

#: Extra margin [m] by which a tether's enclosure must clear a box (or the floor) before the tether is
#: accepted without sampling: covers rounding between the enclosure and the sampled points.
BOUND_MARGIN = 1e-4
#: Points per tether of the coarse (level 1) enclosure.
ARC_POINTS = 9


@dataclass(frozen=True)
class TetherScreen:
    """Outcome of :func:`screen_tethers`.

    Attributes:
        doubt: indices of the tethers the enclosures cannot clear (to be sampled); with
            ``most_suspicious_first`` the ones whose sub-arcs come closest to a box first.
        near: ``(K, N)`` which boxes each tether's enclosure comes within ``clearance +
            BOUND_MARGIN`` of (the only boxes its samples must be tested against).
    """

    doubt: NDArray[np.int_]
    near: NDArray[np.bool_]


def screen_tethers(boxes: BoxSet, p0: NDArray[np.float64], p1: NDArray[np.float64],
                   length: NDArray[np.float64] | None, clearance: float, floor_margin: float | None,
                   most_suspicious_first: bool = False) -> TetherScreen:
    """Enclose tethers ``p0 -> p1`` (``(K, 3)`` [m]; arc ``length`` ``(K,)`` [m], None when straight)
    and return the ones that must be sampled (see the module docstring).

    Args:
        boxes: the obstacles.
        clearance: required distance from every box [m].
        floor_margin: lowest allowed height [m], None without a floor.
        most_suspicious_first: order ``doubt`` by the least sub-arc distance bound.
    """
    straight = length is None
    k = p0.shape[0]
    c = clearance
    z_hi = np.maximum(p0[:, 2], p1[:, 2])
    z_lo = np.minimum(p0[:, 2], p1[:, 2]) if straight else lowest_bound(p0, p1, length)
    ok = np.isfinite(p0).all(axis=1) & np.isfinite(p1).all(axis=1) & np.isfinite(z_lo)
    near = np.zeros((k, len(boxes)), dtype=bool)
    if len(boxes):
        # the boxes near the batch's bounding box at all, then each tether against those
        if ok.all():
            lo = np.minimum(p0.min(axis=0), p1.min(axis=0))
            hi = np.maximum(p0.max(axis=0), p1.max(axis=0))
            lo[2], hi[2] = z_lo.min(), z_hi.max()
            cols = boxes.near(lo, hi, c + BOUND_MARGIN)
        else:
            cols = np.ones(len(boxes), dtype=bool)
        if cols.any():
            sb = boxes.subset_cached(cols)
            near[:, cols] = ~(sb.strip_distance_bound(p0[:, :2], p1[:, :2], z_lo, z_hi, p0, p1) > c + BOUND_MARGIN)
    floor_ok = (z_lo >= floor_margin + BOUND_MARGIN) if floor_margin is not None else True
    doubt = np.flatnonzero(~(ok & floor_ok & ~near.any(axis=1)))
    if doubt.size:
        # level 1: a few points per tether (one solve each), the curve enclosed sub-arc by sub-arc
        arcs = ARC_POINTS - 1
        ab = arc_bounds(p0[doubt], p1[doubt], None if straight else length[doubt], ARC_POINTS)
        nd = near[doubt]
        cols = nd.any(axis=0)
        suspicion = np.full(doubt.size, np.inf)
        if cols.any():
            # only the boxes level 0 could not rule out
            sb = boxes.subset_cached(cols)
            lb = sb.strip_distance_bound(ab.a_xy, ab.b_xy, ab.z_lo, ab.z_hi, ab.a3, ab.b3)
            lb = lb.reshape(doubt.size, arcs, -1).min(axis=1)
            nd[:, cols] &= ~(lb > c + BOUND_MARGIN)
            suspicion = np.where(nd[:, cols], lb, np.inf).min(axis=1)
        near[doubt] = nd
        fl = (ab.lowest_z >= floor_margin + BOUND_MARGIN) if floor_margin is not None else True
        sure1 = ab.ok & fl & ~nd.any(axis=1)
        keep = np.flatnonzero(~sure1)
        doubt = doubt[keep[np.argsort(suspicion[keep], kind="stable")]] if most_suspicious_first else doubt[keep]
    return TetherScreen(doubt=doubt, near=near)
