"""Following the planner's paths: pure pursuit for the UGV, a carrot tracker for the UAV and reel.

Pure numpy/Python: no ROS, no PyBullet. Paths are arrays of waypoints; the node turns
``nav_msgs/Path`` messages into them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def _clean_path(path: np.ndarray, dim: int, name: str) -> np.ndarray:
    pts = np.asarray(path, dtype=float)
    if pts.ndim != 2 or pts.shape[1] < dim or pts.shape[0] == 0:
        raise ValueError(f"{name}: expected an (N, {dim}) array of waypoints, got shape {pts.shape}")
    pts = pts[:, :dim]
    if not np.all(np.isfinite(pts)):
        raise ValueError(f"{name}: waypoints must be finite")
    # drop repeated consecutive points (zero-length segments)
    keep = np.ones(len(pts), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9
    return pts[keep]


def _arc_lengths(pts: np.ndarray) -> np.ndarray:
    if len(pts) == 1:
        return np.zeros(1)
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])


def _point_at(pts: np.ndarray, s_nodes: np.ndarray, s: float) -> np.ndarray:
    s = min(max(s, 0.0), float(s_nodes[-1]))
    return np.array([np.interp(s, s_nodes, pts[:, k]) for k in range(pts.shape[1])])


def _project(pts: np.ndarray, s_nodes: np.ndarray, q: np.ndarray, s_min: float = 0.0) -> float:
    """Arc-length coordinate of the closest point of the polyline to ``q`` (at or after s_min)."""
    if len(pts) == 1:
        return 0.0
    a, b = pts[:-1], pts[1:]
    d = b - a
    seg_len2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-18)
    t = np.clip(np.einsum("ij,ij->i", q - a, d) / seg_len2, 0.0, 1.0)
    proj = a + d * t[:, None]
    s = s_nodes[:-1] + t * np.sqrt(seg_len2)
    dist = np.linalg.norm(proj - q, axis=1)
    dist = np.where(s >= s_min - 1e-9, dist, np.inf)
    if not np.any(np.isfinite(dist)):
        return float(s_min)
    return float(s[int(np.argmin(dist))])


@dataclass(frozen=True)
class PurePursuitParams:
    """Options of :class:`PurePursuit` (UGV path follower).

    Attributes:
        lookahead: look-ahead distance along the path [m].
        max_linear: forward speed limit [m/s].
        max_angular: yaw rate limit [rad/s].
        goal_tolerance: distance to the last waypoint that counts as arrived [m].
        rotate_threshold: heading error above which the UGV turns in place [rad].
        slow_down_distance: distance to the goal over which the speed ramps down [m].
        pass_tolerance: a UGV that has passed the end of the path with the goal behind it (beyond
            ``rotate_threshold``) stops when it is within this of the goal, instead of turning
            round [m].
    """

    lookahead: float = 0.5
    max_linear: float = 0.5
    max_angular: float = 1.0
    goal_tolerance: float = 0.15
    rotate_threshold: float = math.radians(60.0)
    slow_down_distance: float = 0.6
    pass_tolerance: float = 0.5

    def __post_init__(self) -> None:
        for name in ("lookahead", "max_linear", "max_angular", "goal_tolerance", "slow_down_distance",
                     "pass_tolerance"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"PurePursuitParams.{name} must be > 0, got {v!r}")


@dataclass(frozen=True)
class DriveCommand:
    """UGV command: forward speed [m/s], yaw rate [rad/s], whether the goal is reached, status."""

    linear: float
    angular: float
    done: bool
    status: str


class PurePursuit:
    """Pure pursuit on a planar path ``(N, 2)`` in the frame of the UGV pose (``odom``)."""

    def __init__(self, params: PurePursuitParams | None = None) -> None:
        self.params = params or PurePursuitParams()
        self._pts: np.ndarray | None = None
        self._s: np.ndarray | None = None
        self._progress = 0.0

    def set_path(self, path_xy: np.ndarray) -> None:
        """Replace the path ([m]); progress restarts at the path's start."""
        self._pts = _clean_path(path_xy, 2, "ugv path")
        self._s = _arc_lengths(self._pts)
        self._progress = 0.0

    @property
    def has_path(self) -> bool:
        """True once a path is set."""
        return self._pts is not None

    def update(self, x: float, y: float, yaw: float) -> DriveCommand:
        """Command for the UGV at ``(x [m], y [m], yaw [rad])``."""
        p = self.params
        if self._pts is None or self._s is None:
            return DriveCommand(0.0, 0.0, True, "no path")
        if not all(math.isfinite(v) for v in (x, y, yaw)):
            return DriveCommand(0.0, 0.0, False, "invalid pose, stopped")
        q = np.array([x, y])
        goal = self._pts[-1]
        dist_goal = float(np.linalg.norm(goal - q))
        total = float(self._s[-1])
        self._progress = max(self._progress, _project(self._pts, self._s, q, self._progress))
        if dist_goal < p.goal_tolerance and self._progress >= total - p.lookahead:
            return DriveCommand(0.0, 0.0, True, "goal reached")
        carrot = _point_at(self._pts, self._s, self._progress + p.lookahead)
        if self._progress + p.lookahead >= total:
            carrot = goal
        dx, dy = carrot - q
        # carrot in the robot frame
        c, s = math.cos(yaw), math.sin(yaw)
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        heading_err = math.atan2(ly, lx)
        if (self._progress >= total - 1e-6 and abs(heading_err) > p.rotate_threshold
                and dist_goal < p.pass_tolerance):
            # driven past the end (slip, a goal off to the side): stop here instead of turning
            # round in place, which is where a skid-steer base's odometry loses the most yaw
            return DriveCommand(0.0, 0.0, True, "goal passed")
        if abs(heading_err) > p.rotate_threshold:
            w = math.copysign(p.max_angular, heading_err)
            return DriveCommand(0.0, w, False, "turning in place")
        ld2 = max(lx * lx + ly * ly, 1e-9)
        curvature = 2.0 * ly / ld2
        v = p.max_linear * min(1.0, dist_goal / p.slow_down_distance) if self._progress + p.lookahead >= total \
            else p.max_linear
        v = max(v, 0.05)
        w = v * curvature
        if abs(w) > p.max_angular:  # keep the curvature, reduce speed
            v *= p.max_angular / abs(w)
            w = math.copysign(p.max_angular, w)
        return DriveCommand(v, w, False, "following")


@dataclass(frozen=True)
class UavPathParams:
    """Options of :class:`UavPathTracker`.

    Attributes:
        cruise_speed: speed of the carrot along the path [m/s].
        max_lead: the carrot waits when it is this far ahead of the UAV [m].
        acceptance_radius: distance to the final waypoint that counts as arrived [m].
    """

    cruise_speed: float = 0.4
    max_lead: float = 0.6
    acceptance_radius: float = 0.2

    def __post_init__(self) -> None:
        for name in ("cruise_speed", "max_lead", "acceptance_radius"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"UavPathParams.{name} must be > 0, got {v!r}")


@dataclass(frozen=True)
class UavPathCommand:
    """UAV set point [m], velocity [m/s], reel length command [m] (NaN = none), done, status."""

    setpoint: np.ndarray
    velocity: np.ndarray
    length_cmd: float
    done: bool
    status: str


class UavPathTracker:
    """Moves a carrot along the UAV path at cruise speed; the reel follows the length schedule.

    The tether length schedule gives one length [m] per waypoint (the planner's output); between
    waypoints it is interpolated by arc length. Without a schedule ``length_cmd`` is NaN.
    """

    def __init__(self, params: UavPathParams | None = None) -> None:
        self.params = params or UavPathParams()
        self._pts: np.ndarray | None = None
        self._s: np.ndarray | None = None
        self._lengths: np.ndarray | None = None
        self._carrot = 0.0
        self._last_stamp: float | None = None

    def set_path(self, path_xyz: np.ndarray, lengths: np.ndarray | None = None) -> None:
        """Replace the path ``(N, 3)`` [m] and optional length schedule ``(N,)`` [m]."""
        raw = np.asarray(path_xyz, dtype=float)
        pts = _clean_path(raw, 3, "uav path")
        sched = None
        if lengths is not None:
            lengths = np.asarray(lengths, dtype=float).reshape(-1)
            if len(lengths) != len(raw):
                raise ValueError(f"length schedule has {len(lengths)} entries for {len(raw)} waypoints")
            if not np.all(np.isfinite(lengths)) or np.any(lengths < 0):
                raise ValueError("length schedule must be finite and >= 0")
            keep = np.ones(len(raw), dtype=bool)
            keep[1:] = np.linalg.norm(np.diff(raw[:, :3], axis=0), axis=1) > 1e-9
            sched = lengths[keep]
        self._pts, self._s, self._lengths = pts, _arc_lengths(pts), sched
        self._carrot = 0.0
        self._last_stamp = None

    def set_schedule(self, lengths: np.ndarray) -> None:
        """Attach a length schedule to the current path (one entry per kept waypoint) [m]."""
        if self._pts is None:
            raise ValueError("set a path before its length schedule")
        lengths = np.asarray(lengths, dtype=float).reshape(-1)
        if len(lengths) != len(self._pts) or not np.all(np.isfinite(lengths)):
            raise ValueError(f"length schedule must have {len(self._pts)} finite entries")
        self._lengths = lengths

    @property
    def has_path(self) -> bool:
        """True once a path is set."""
        return self._pts is not None

    def update(self, stamp: float, estimate: np.ndarray) -> UavPathCommand:
        """Set point for the UAV whose estimated position is ``estimate`` [m] at ``stamp`` [s]."""
        p = self.params
        if self._pts is None or self._s is None:
            nan3 = np.full(3, np.nan)
            return UavPathCommand(nan3, np.zeros(3), math.nan, True, "no path")
        dt = 0.0 if self._last_stamp is None else min(max(stamp - self._last_stamp, 0.0), 0.5)
        self._last_stamp = stamp
        est = np.asarray(estimate, dtype=float).reshape(3)
        total = float(self._s[-1])
        status = "following"
        carrot_pt = _point_at(self._pts, self._s, self._carrot)
        if np.all(np.isfinite(est)):
            if np.linalg.norm(carrot_pt - est) < p.max_lead:
                self._carrot = min(total, self._carrot + p.cruise_speed * dt)
            else:
                status = "waiting for the UAV"
        else:
            status = "no valid estimate, carrot held"
        sp = _point_at(self._pts, self._s, self._carrot)
        if self._carrot < total and len(self._pts) > 1:
            ahead = _point_at(self._pts, self._s, min(total, self._carrot + 1e-3))
            tangent = ahead - sp
            n = np.linalg.norm(tangent)
            vel = tangent / n * p.cruise_speed if n > 0 and status == "following" else np.zeros(3)
        else:
            vel = np.zeros(3)
        length = math.nan
        if self._lengths is not None:
            length = float(np.interp(self._carrot, self._s, self._lengths))
        done = bool(self._carrot >= total and np.all(np.isfinite(est))
                    and np.linalg.norm(self._pts[-1] - est) < p.acceptance_radius)
        if done:
            status = "arrived"
        return UavPathCommand(sp, vel, length, done, status)
