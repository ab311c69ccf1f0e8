"""The paper's target grid (Sec. V, Fig. 5), fitted into this project's 2.5 m studio.

The paper flies 24 targets on a 0.5 m grid in the vertical plane at −45° azimuth from the reel.
Here the grid is 6 horizontal distances (0.5 … 3.0 m along the −45° direction, i.e. +x toward −y
in the REP-103 reel frame) × 4 heights above the floor (0.5 … 2.0 m, so the highest target keeps
0.5 m below the 2.5 m ceiling whatever the reel's mount height): tether lengths about 0.5 … 3.5 m,
like the paper's 0.5 … 4 m. A 3 m horizontal reach only fits the 2.5 m cube along its diagonal, so
the UGV is parked with its reel 5 cm inside the studio's (−x, +y) corner, heading +x: the −45°
plane is then the room's diagonal, as in the paper's studio where the targets' x and z both run 0.5 … 2.5 m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GridSpec:
    """Targets in the reel frame.

    Attributes:
        azimuth: azimuth of the vertical plane [rad] (paper: −45°).
        horizontal: horizontal distances from the reel along that azimuth [m].
        heights: heights above the floor (``map`` z) [m].
    """

    azimuth: float = math.radians(-45.0)
    horizontal: tuple[float, ...] = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0)
    heights: tuple[float, ...] = (0.5, 1.0, 1.5, 2.0)


def grid_targets(spec: GridSpec | None = None, reel_height: float = 0.0) -> np.ndarray:
    """All grid targets ``(N, 3)`` in the reel frame [m], in serpentine flying order.

    ``reel_height`` is the reel's height above the floor [m] (turns floor heights into reel z).

    The order sweeps the heights up at the nearest distance, down at the next, and so on, so
    consecutive targets are 0.5 m apart (the UAV flies the grid in one pass, like the paper).
    """
    spec = spec or GridSpec()
    c, s = math.cos(spec.azimuth), math.sin(spec.azimuth)
    pts = []
    for i, d in enumerate(spec.horizontal):
        hs = spec.heights if i % 2 == 0 else tuple(reversed(spec.heights))
        for h in hs:
            pts.append((d * c, d * s, h - reel_height))
    return np.asarray(pts, dtype=float)


def select_points(targets: np.ndarray, n: int | None) -> np.ndarray:
    """Indices of ``n`` targets spread over the tether lengths, the longest always included.

    ``None`` or ``n >= len(targets)`` keeps all. Used by ``--points`` for short (CI) runs; the
    chosen indices keep the serpentine order.
    """
    total = len(targets)
    if n is None or n >= total:
        return np.arange(total)
    if n < 1:
        raise ValueError(f"--points must be >= 1, got {n}")
    by_len = np.argsort(np.linalg.norm(targets, axis=1), kind="stable")
    pick = by_len[np.unique(np.round(np.linspace(total - 1, 0, n)).astype(int))]
    return np.sort(pick)


def park_pose_for_grid(bounds_min: np.ndarray, bounds_max: np.ndarray, reel_offset_xy: np.ndarray,
                       targets_reel: np.ndarray, margin: float, reel_margin: float = 0.05) -> tuple[float, float, float]:
    """UGV pose ``(x, y, yaw)`` [m, m, rad] that puts every target ``margin`` inside the bounds.

    The UGV heads +x (yaw 0); its reel sits ``reel_offset_xy`` [m] from ``base_link`` (the mount's
    x, y). The reel goes into the corner the targets point away from, ``reel_margin`` [m] inside
    the bounds, which leaves the most room beyond the farthest targets for the set-point
    corrections (a biased localizer needs its set point beyond the target). The studio has no
    walls, so the carrier's body may stand outside the flyable box.

    Raises:
        ValueError: the grid does not fit the bounds with that margin (names the extent).
    """
    lo = np.asarray(bounds_min, float)[:2]
    hi = np.asarray(bounds_max, float)[:2]
    pts = np.vstack([targets_reel[:, :2], np.zeros((1, 2))])   # the reel itself stays inside too
    t_min = pts.min(axis=0)
    t_max = pts.max(axis=0)
    extent = t_max - t_min
    room = hi - lo - margin - reel_margin
    if np.any(extent > room + 1e-9):
        raise ValueError(f"target grid spans {extent.round(3).tolist()} m in x, y but the world only has "
                         f"{room.round(3).tolist()} m inside the margins ({margin} m, reel {reel_margin} m)")
    reel_xy = np.empty(2)
    for k in range(2):
        # targets mostly on the + side of the reel: reel near the low bound, else near the high one
        if abs(t_max[k]) >= abs(t_min[k]):
            reel_xy[k] = lo[k] + reel_margin - t_min[k]
        else:
            reel_xy[k] = hi[k] - reel_margin - t_max[k]
    base_xy = reel_xy - np.asarray(reel_offset_xy, float)[:2]
    return float(base_xy[0]), float(base_xy[1]), 0.0


def obstacles_in_the_way(obstacles, reel_map: np.ndarray, targets_map: np.ndarray,
                         clearance: float = 0.15, samples: int = 20) -> list[str]:
    """Names of world obstacles within ``clearance`` [m] of a target or of the straight line from
    the reel to it (a sagging tether hangs below that line, so this is a lower bound on trouble).

    Args:
        obstacles: ``world_file.Box`` objects (``center``, ``half_extents``, ``yaw``).
        reel_map: the reel in ``map`` [m].
        targets_map: ``(N, 3)`` targets in ``map`` [m].
    """
    pts = [reel_map + (t - reel_map) * f for t in targets_map for f in np.linspace(0.1, 1.0, samples)]
    pts = np.asarray(pts, float)
    hits = []
    for box in obstacles:
        d = pts - np.asarray(box.center, float)
        c, s = np.cos(-box.yaw), np.sin(-box.yaw)
        local = np.stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1], d[:, 2]], axis=1)
        outside = np.maximum(np.abs(local) - np.asarray(box.half_extents, float), 0.0)
        if np.any(np.linalg.norm(outside, axis=1) < clearance):
            hits.append(box.name)
    return hits
