"""Small rigid-transform helpers (numpy only) used by the mission tools: quaternions are xyzw.

A transform ``(t, q)`` maps child-frame points into the parent frame: ``p_parent = R(q) p + t``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


def quat_to_matrix(q: ArrayLike) -> Array:
    """Rotation matrix (3, 3) of a quaternion xyzw (normalized first)."""
    x, y, z, w = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def quat_multiply(a: ArrayLike, b: ArrayLike) -> Array:
    """Hamilton product ``a * b`` of xyzw quaternions."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ])


def quat_conjugate(q: ArrayLike) -> Array:
    """Inverse of a unit quaternion xyzw."""
    x, y, z, w = q
    return np.array([-x, -y, -z, w], dtype=float)


def quat_from_rpy(roll: float, pitch: float, yaw: float) -> Array:
    """Quaternion xyzw of fixed-axis X-Y-Z roll, pitch, yaw [rad]."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy])


def yaw_of(q: ArrayLike) -> float:
    """Heading [rad] of a quaternion xyzw."""
    x, y, z, w = q
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def compose(t1: ArrayLike, q1: ArrayLike, t2: ArrayLike, q2: ArrayLike) -> tuple[Array, Array]:
    """``(t1, q1) ∘ (t2, q2)``: the transform of frame 2's child in frame 1's parent."""
    t = np.asarray(t1, dtype=float) + quat_to_matrix(q1) @ np.asarray(t2, dtype=float)
    q = quat_multiply(q1, q2)
    return t, q / np.linalg.norm(q)


def invert(t: ArrayLike, q: ArrayLike) -> tuple[Array, Array]:
    """Inverse transform."""
    qi = quat_conjugate(np.asarray(q, dtype=float) / np.linalg.norm(q))
    return -quat_to_matrix(qi) @ np.asarray(t, dtype=float), qi


def transform_point(t: ArrayLike, q: ArrayLike, p: ArrayLike) -> Array:
    """Map point(s) ``p`` (3,) or (N, 3) from the child into the parent frame."""
    p = np.asarray(p, dtype=float)
    return p @ quat_to_matrix(q).T + np.asarray(t, dtype=float)
