"""Small rigid-body helpers on numpy arrays (quaternions are (x, y, z, w)); no pybullet."""

from __future__ import annotations

import math

import numpy as np


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product ``a * b`` of quaternions (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ])


def quat_conjugate(q: np.ndarray) -> np.ndarray:
    """Inverse of a unit quaternion (x, y, z, w)."""
    return np.array([-q[0], -q[1], -q[2], q[3]])


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) of a unit quaternion (x, y, z, w)."""
    x, y, z, w = (float(v) for v in q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def quat_from_rotvec(v: np.ndarray) -> np.ndarray:
    """Quaternion (x, y, z, w) of a rotation vector [rad] (axis times angle)."""
    v = np.asarray(v, dtype=float)
    angle = float(np.linalg.norm(v))
    if angle < 1e-12:
        return np.array([0.5 * v[0], 0.5 * v[1], 0.5 * v[2], 1.0]) / math.sqrt(1 + 0.25 * angle * angle)
    axis = v / angle
    s = math.sin(0.5 * angle)
    return np.array([axis[0] * s, axis[1] * s, axis[2] * s, math.cos(0.5 * angle)])


def quat_from_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Quaternion (x, y, z, w) of fixed-axis roll, pitch, yaw [rad] (R = Rz Ry Rx)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array([
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    ])


def quat_between(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Shortest rotation (x, y, z, w) taking direction ``u`` onto direction ``v``."""
    u = np.asarray(u, float) / np.linalg.norm(u)
    v = np.asarray(v, float) / np.linalg.norm(v)
    c = float(np.dot(u, v))
    if c < -1.0 + 1e-12:
        perp = np.cross(u, [1.0, 0.0, 0.0])
        if np.linalg.norm(perp) < 1e-6:
            perp = np.cross(u, [0.0, 1.0, 0.0])
        perp /= np.linalg.norm(perp)
        return np.array([perp[0], perp[1], perp[2], 0.0])
    axis = np.cross(u, v)
    q = np.array([axis[0], axis[1], axis[2], 1.0 + c])
    return q / np.linalg.norm(q)


def yaw_of(q: np.ndarray) -> float:
    """Heading [rad] of the body x axis projected on the horizontal plane."""
    r = quat_to_matrix(q)
    return math.atan2(r[1, 0], r[0, 0])


def wrap_angle(a: float) -> float:
    """Angle wrapped to [-pi, pi) [rad]."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def sag_polyline(p0: np.ndarray, p1: np.ndarray, length: float, count: int) -> np.ndarray:
    """``count + 1`` points from ``p0`` to ``p1`` [m], equally spaced along a parabola that sags
    downward (sideways for a vertical chord) with total arc length ``length`` [m].

    Used as the tether's start shape; it is deliberately *not* the catenary, so the settled chain's
    agreement with the catenary is the physics' doing. ``length`` at most the chord gives the
    straight chord.
    """
    p0 = np.asarray(p0, float)
    p1 = np.asarray(p1, float)
    d = p1 - p0
    chord = float(np.linalg.norm(d))
    s = np.linspace(0.0, 1.0, count + 1)
    if chord < 1e-9 or length <= chord * (1.0 + 1e-9):
        return p0 + np.outer(s, d)
    dh = d / chord
    down = np.array([0.0, 0.0, -1.0])
    sdir = down - np.dot(down, dh) * dh
    if np.linalg.norm(sdir) < 1e-6:
        sdir = np.cross(dh, [0.0, 1.0, 0.0])
    sdir /= np.linalg.norm(sdir)
    dense = np.linspace(0.0, 1.0, 801)

    def curve(h: float) -> np.ndarray:
        return p0 + np.outer(dense, d) + np.outer(h * 4.0 * dense * (1.0 - dense), sdir)

    def arc(h: float) -> float:
        return float(np.sum(np.linalg.norm(np.diff(curve(h), axis=0), axis=1)))

    lo, hi = 0.0, max(length, chord)
    while arc(hi) < length:
        hi *= 2.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if arc(mid) < length:
            lo = mid
        else:
            hi = mid
    pts = curve(0.5 * (lo + hi))
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    targets = np.linspace(0.0, cum[-1], count + 1)
    return np.column_stack([np.interp(targets, cum, pts[:, k]) for k in range(3)])
