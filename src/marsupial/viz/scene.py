"""The 3-D scene of a run as plain marker descriptions (pure: no rclpy, no foxglove).

One :class:`Marker` maps one to one onto a ``visualization_msgs/Marker`` (``viz.node`` converts),
so the live view and a recording show the same geometry. Frames are the run's: the world in
``map``, the carrier in ``base_link``, the UAV in ``uav``, the believed tether in ``reel``, the true
tether chain and the planned paths in the frame their messages carry. Units: metres, radians,
colours RGBA in 0-1.

Namespaces (``ns``): ``world/<kind>`` (walls, boxes, debris, door frames), ``world/bounds``,
``world/floor``, ``ugv``, ``uav``, ``tether/true``, ``tether/believed``, ``path/uav``, ``path/ugv``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from marsupial_core import frames
from marsupial_core.world import World

__all__ = ["Marker", "CUBE", "SPHERE", "CYLINDER", "LINE_STRIP", "LINE_LIST", "KIND_COLORS",
           "world_markers", "ugv_marker", "uav_marker", "polyline_marker", "believed_tether",
           "UGV_SIZE"]

# visualization_msgs/Marker type constants
CUBE, SPHERE, CYLINDER, LINE_STRIP, LINE_LIST = 1, 2, 3, 4, 5

RGBA = tuple[float, float, float, float]
KIND_COLORS: dict[str, RGBA] = {
    "wall": (0.62, 0.62, 0.66, 1.0), "box": (0.55, 0.42, 0.30, 1.0),
    "debris": (0.80, 0.45, 0.15, 1.0), "doorframe": (0.35, 0.35, 0.45, 1.0),
}
#: carrier body box [m] (the simulated Husky's hull, centred on base_link, its bottom 0.07 m up)
UGV_SIZE = (0.99, 0.67, 0.39)
_IDENTITY = (0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True)
class Marker:
    """One ``visualization_msgs/Marker`` (ADD action): ``kind`` is the Marker type constant,
    ``position`` [m] / ``orientation`` (xyzw) the pose in ``frame_id``, ``scale`` [m] (line
    width in ``scale[0]`` for lines), ``points`` [m] for lines, ``color`` RGBA."""

    ns: str
    id: int
    kind: int
    frame_id: str
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    orientation: tuple[float, float, float, float] = _IDENTITY
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    color: RGBA = (1.0, 1.0, 1.0, 1.0)
    points: tuple[tuple[float, float, float], ...] = ()
    text: str = ""


def _yaw_quat(yaw: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def _pts(points: np.ndarray | Sequence[Sequence[float]]) -> tuple[tuple[float, float, float], ...]:
    arr = np.asarray(points, dtype=float).reshape(-1, 3)
    return tuple((float(x), float(y), float(z)) for x, y, z in arr[np.all(np.isfinite(arr), axis=1)])


def world_markers(world: World) -> list[Marker]:
    """Every obstacle as a box (coloured by kind), the floor and the bounds' outline, in ``map``."""
    out: list[Marker] = []
    for i, box in enumerate(world.obstacles):
        out.append(Marker(ns=f"world/{box.kind}", id=i, kind=CUBE, frame_id=frames.MAP,
                          position=tuple(float(c) for c in box.center), orientation=_yaw_quat(box.yaw),
                          scale=tuple(float(s) for s in box.size),
                          color=KIND_COLORS.get(box.kind, KIND_COLORS["box"]), text=box.name))
    lo, hi = np.asarray(world.bounds_min, float), np.asarray(world.bounds_max, float)
    if world.ground:
        out.append(Marker(ns="world/floor", id=0, kind=CUBE, frame_id=frames.MAP,
                          position=(float((lo[0] + hi[0]) / 2), float((lo[1] + hi[1]) / 2), -0.005),
                          scale=(float(hi[0] - lo[0]), float(hi[1] - lo[1]), 0.01),
                          color=(0.85, 0.85, 0.80, 1.0)))
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    edges = [(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1]
    out.append(Marker(ns="world/bounds", id=0, kind=LINE_LIST, frame_id=frames.MAP, scale=(0.01, 0.0, 0.0),
                      color=(0.2, 0.6, 0.9, 0.6), points=_pts([corners[k] for e in edges for k in e])))
    return out


def ugv_marker(size: Sequence[float] = UGV_SIZE) -> Marker:
    """The carrier's body in ``base_link``."""
    sx, sy, sz = (float(s) for s in size)
    return Marker(ns="ugv", id=0, kind=CUBE, frame_id=frames.BASE_LINK, position=(0.0, 0.0, 0.07 + sz / 2),
                  scale=(sx, sy, sz), color=(0.95, 0.75, 0.10, 1.0))


def uav_marker(frame_id: str = frames.UAV, span: float = 0.45) -> Marker:
    """The UAV as a flat disc centred on its centre of mass (the ``uav`` frame is the tether
    attachment point, :data:`marsupial_core.frames.UAV_TETHER_ATTACHMENT` below the centre)."""
    centre = tuple(-float(c) for c in frames.UAV_TETHER_ATTACHMENT)
    return Marker(ns="uav", id=0, kind=CYLINDER, frame_id=frame_id, position=centre,
                  scale=(span, span, 0.06), color=(0.15, 0.45, 0.95, 1.0))


def polyline_marker(ns: str, points, frame_id: str, color: RGBA, width: float = 0.02, id: int = 0) -> Marker | None:
    """A line through ``points`` ``(n, 3)`` [m] (non-finite points dropped); None with < 2 points."""
    pts = _pts(points)
    if len(pts) < 2:
        return None
    return Marker(ns=ns, id=id, kind=LINE_STRIP, frame_id=frame_id, scale=(float(width), 0.0, 0.0),
                  color=color, points=pts)


def believed_tether(uav_in_reel: Sequence[float], length: float, n: int = 40) -> Marker | None:
    """The catenary the localizer believes in: from the reel exit (the ``reel`` origin) to its
    estimate of the attachment point ``uav_in_reel`` [m], arc length ``length`` [m] (the reel
    encoder's); straight when the length does not exceed the chord. None on non-finite input."""
    from tether_planner.tether_shape import catenary_shapes

    p1 = np.asarray(uav_in_reel, dtype=float)
    if p1.shape != (3,) or not np.all(np.isfinite(p1)) or not math.isfinite(float(length)) or length <= 0:
        return None
    shape = catenary_shapes(np.zeros(3), p1, float(length), int(n))
    if not bool(shape.valid[0]):
        return None
    return polyline_marker("tether/believed", shape.points[0], frames.REEL, (0.1, 0.85, 0.3, 1.0), width=0.015)
