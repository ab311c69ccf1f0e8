"""Small SE(3) and quaternion helpers (pure numpy).

Conventions (REP-103):
- Quaternions are ``[x, y, z, w]`` (the ``geometry_msgs/Quaternion`` field order), unit norm.
- Roll-pitch-yaw ``(roll, pitch, yaw)`` [rad] are fixed-axis X-Y-Z angles, i.e.
  ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` (the tf2 / ``nav_msgs`` covariance convention).
- A transform ``(t, R)`` of frame ``child`` in frame ``parent`` maps child coordinates to parent
  coordinates: ``p_parent = t + R @ p_child``; ``t`` in metres.

Every function accepts leading batch dimensions (``(..., 4)`` quaternions, ``(..., 3, 3)`` matrices)
unless its docstring says otherwise.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "wrap_angle",
    "skew",
    "quat_normalize",
    "quat_to_matrix",
    "matrix_to_quat",
    "quat_multiply",
    "quat_conjugate",
    "rpy_to_matrix",
    "matrix_to_rpy",
    "rpy_to_quat",
    "quat_to_rpy",
    "rpy_matrix_derivatives",
    "compose",
    "transform_points",
    "invert",
]

Array = NDArray[np.float64]


def wrap_angle(angle: ArrayLike) -> Array:
    """Wrap angles [rad] into ``[-pi, pi)``."""
    a = np.asarray(angle, dtype=float)
    return (a + np.pi) % (2.0 * np.pi) - np.pi


def skew(v: ArrayLike) -> Array:
    """Cross-product matrix ``[v]x`` (so ``skew(a) @ b == cross(a, b)``); ``v`` is ``(..., 3)``."""
    v = np.asarray(v, dtype=float)
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1] = -v[..., 2]
    out[..., 0, 2] = v[..., 1]
    out[..., 1, 0] = v[..., 2]
    out[..., 1, 2] = -v[..., 0]
    out[..., 2, 0] = -v[..., 1]
    out[..., 2, 1] = v[..., 0]
    return out


def quat_normalize(q: ArrayLike) -> Array:
    """Return ``q`` (``(..., 4)``, xyzw) scaled to unit norm.

    Raises:
        ValueError: if any quaternion is non-finite or has (near) zero norm.
    """
    q = np.asarray(q, dtype=float)
    if q.shape[-1] != 4:
        raise ValueError(f"quaternion must have 4 components (x, y, z, w), got shape {q.shape}")
    if not np.all(np.isfinite(q)):
        raise ValueError("quaternion has non-finite components")
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(n < 1e-9):
        raise ValueError("quaternion has zero norm")
    return q / n


def quat_to_matrix(q: ArrayLike) -> Array:
    """Rotation matrix ``(..., 3, 3)`` of quaternion(s) ``q`` (``(..., 4)``, xyzw; normalized here)."""
    q = quat_normalize(q)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    out = np.empty(q.shape[:-1] + (3, 3))
    out[..., 0, 0] = 1 - 2 * (y * y + z * z)
    out[..., 0, 1] = 2 * (x * y - z * w)
    out[..., 0, 2] = 2 * (x * z + y * w)
    out[..., 1, 0] = 2 * (x * y + z * w)
    out[..., 1, 1] = 1 - 2 * (x * x + z * z)
    out[..., 1, 2] = 2 * (y * z - x * w)
    out[..., 2, 0] = 2 * (x * z - y * w)
    out[..., 2, 1] = 2 * (y * z + x * w)
    out[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return out


def matrix_to_quat(r: ArrayLike) -> Array:
    """Unit quaternion(s) (xyzw, ``w >= 0``) of rotation matrix/matrices ``r`` (``(..., 3, 3)``).

    Uses Shepperd's method (numerically stable for every rotation).
    """
    r = np.asarray(r, dtype=float)
    if r.shape[-2:] != (3, 3):
        raise ValueError(f"rotation matrix must be (..., 3, 3), got shape {r.shape}")
    batch = r.shape[:-2]
    m = r.reshape((-1, 3, 3))
    out = np.empty((m.shape[0], 4))
    tr = np.trace(m, axis1=1, axis2=2)
    diag = np.stack([m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]], axis=1)
    choice = np.argmax(np.concatenate([tr[:, None], diag], axis=1), axis=1)
    for c in range(4):
        sel = choice == c
        if not np.any(sel):
            continue
        a = m[sel]
        if c == 0:
            s = 2.0 * np.sqrt(np.maximum(1.0 + tr[sel], 0.0))
            q = [(a[:, 2, 1] - a[:, 1, 2]) / s, (a[:, 0, 2] - a[:, 2, 0]) / s, (a[:, 1, 0] - a[:, 0, 1]) / s, 0.25 * s]
        elif c == 1:
            s = 2.0 * np.sqrt(np.maximum(1.0 + a[:, 0, 0] - a[:, 1, 1] - a[:, 2, 2], 0.0))
            q = [0.25 * s, (a[:, 0, 1] + a[:, 1, 0]) / s, (a[:, 0, 2] + a[:, 2, 0]) / s, (a[:, 2, 1] - a[:, 1, 2]) / s]
        elif c == 2:
            s = 2.0 * np.sqrt(np.maximum(1.0 + a[:, 1, 1] - a[:, 0, 0] - a[:, 2, 2], 0.0))
            q = [(a[:, 0, 1] + a[:, 1, 0]) / s, 0.25 * s, (a[:, 1, 2] + a[:, 2, 1]) / s, (a[:, 0, 2] - a[:, 2, 0]) / s]
        else:
            s = 2.0 * np.sqrt(np.maximum(1.0 + a[:, 2, 2] - a[:, 0, 0] - a[:, 1, 1], 0.0))
            q = [(a[:, 0, 2] + a[:, 2, 0]) / s, (a[:, 1, 2] + a[:, 2, 1]) / s, 0.25 * s, (a[:, 1, 0] - a[:, 0, 1]) / s]
        out[sel] = np.stack(q, axis=1)
    out *= np.where(out[:, 3:4] < 0.0, -1.0, 1.0)
    out /= np.linalg.norm(out, axis=1, keepdims=True)
    return out.reshape(batch + (4,))


def quat_multiply(q1: ArrayLike, q2: ArrayLike) -> Array:
    """Hamilton product ``q1 * q2`` (xyzw): the rotation ``q2`` followed, in the parent, by ``q1``."""
    a = np.asarray(q1, dtype=float)
    b = np.asarray(q2, dtype=float)
    x1, y1, z1, w1 = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    x2, y2, z2, w2 = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return np.stack([
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
    ], axis=-1)


def quat_conjugate(q: ArrayLike) -> Array:
    """Conjugate (the inverse, for a unit quaternion) of ``q`` (xyzw)."""
    q = np.asarray(q, dtype=float)
    return np.concatenate([-q[..., :3], q[..., 3:]], axis=-1)


def _rx(a: Array) -> Array:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)


def _ry(a: Array) -> Array:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def _rz(a: Array) -> Array:
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def rpy_to_matrix(rpy: ArrayLike) -> Array:
    """``Rz(yaw) @ Ry(pitch) @ Rx(roll)`` for ``rpy = (..., [roll, pitch, yaw])`` [rad]."""
    rpy = np.asarray(rpy, dtype=float)
    return _rz(rpy[..., 2]) @ _ry(rpy[..., 1]) @ _rx(rpy[..., 0])


def rpy_matrix_derivatives(rpy: ArrayLike) -> Array:
    """Partial derivatives of :func:`rpy_to_matrix` w.r.t. roll, pitch, yaw.

    Returns:
        ``(..., 3, 3, 3)``: index ``[..., k, :, :]`` is ``dR/d(rpy[k])`` [1/rad].
    """
    rpy = np.asarray(rpy, dtype=float)
    rx, ry, rz = _rx(rpy[..., 0]), _ry(rpy[..., 1]), _rz(rpy[..., 2])
    ex, ey, ez = (skew(np.eye(3)[i]) for i in range(3))
    d_roll = rz @ ry @ rx @ ex      # d/dr Rx(r) = Rx(r) [ex]x
    d_pitch = rz @ ry @ ey @ rx     # d/dp Ry(p) = Ry(p) [ey]x
    d_yaw = ez @ rz @ ry @ rx       # d/dy Rz(y) = [ez]x Rz(y)
    return np.stack([d_roll, d_pitch, d_yaw], axis=-3)


def matrix_to_rpy(r: ArrayLike) -> Array:
    """Roll, pitch, yaw [rad] (``(..., 3)``) of rotation matrix/matrices ``r``.

    Pitch is in ``[-pi/2, pi/2]``; at gimbal lock (``|pitch| = pi/2``) roll is set to 0.
    """
    r = np.asarray(r, dtype=float)
    pitch = np.arcsin(np.clip(-r[..., 2, 0], -1.0, 1.0))
    locked = np.abs(r[..., 2, 0]) > 1.0 - 1e-12
    roll = np.where(locked, 0.0, np.arctan2(r[..., 2, 1], r[..., 2, 2]))
    yaw = np.where(locked, np.arctan2(-r[..., 0, 1], r[..., 1, 1]), np.arctan2(r[..., 1, 0], r[..., 0, 0]))
    return np.stack([roll, pitch, yaw], axis=-1)


def rpy_to_quat(rpy: ArrayLike) -> Array:
    """Quaternion (xyzw) of roll-pitch-yaw angles ``(..., 3)`` [rad]."""
    rpy = np.asarray(rpy, dtype=float)
    hr, hp, hy = rpy[..., 0] / 2, rpy[..., 1] / 2, rpy[..., 2] / 2
    cr, sr, cp, sp, cy, sy = np.cos(hr), np.sin(hr), np.cos(hp), np.sin(hp), np.cos(hy), np.sin(hy)
    q = np.stack([
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    ], axis=-1)
    return q


def quat_to_rpy(q: ArrayLike) -> Array:
    """Roll, pitch, yaw [rad] of quaternion(s) ``q`` (xyzw)."""
    return matrix_to_rpy(quat_to_matrix(q))


def compose(t1: ArrayLike, q1: ArrayLike, t2: ArrayLike, q2: ArrayLike) -> tuple[Array, Array]:
    """Compose transforms: ``(t1, q1)`` of B in A with ``(t2, q2)`` of C in B -> C in A.

    Args:
        t1, t2: translations [m], ``(..., 3)``.
        q1, q2: rotations, quaternions xyzw ``(..., 4)``.

    Returns:
        ``(t, q)`` with ``t = t1 + R(q1) t2`` [m] and ``q = q1 * q2`` (unit, ``w >= 0``).
    """
    t1 = np.asarray(t1, dtype=float)
    t2 = np.asarray(t2, dtype=float)
    r1 = quat_to_matrix(q1)
    t = t1 + np.einsum("...ij,...j->...i", r1, t2)
    q = quat_normalize(quat_multiply(quat_normalize(q1), quat_normalize(q2)))
    q = q * np.where(q[..., 3:4] < 0.0, -1.0, 1.0)
    return t, q


def invert(t: ArrayLike, q: ArrayLike) -> tuple[Array, Array]:
    """Inverse of transform ``(t [m], q xyzw)``: returns ``(-R^T t, conj(q))``."""
    r = quat_to_matrix(q)
    t = np.asarray(t, dtype=float)
    return -np.einsum("...ji,...j->...i", r, t), quat_conjugate(quat_normalize(q))


def transform_points(t: ArrayLike, q: ArrayLike, points: ArrayLike) -> Array:
    """Map ``points`` (``(..., 3)`` [m], child frame) to the parent frame: ``t + R(q) p``."""
    r = quat_to_matrix(q)
    return np.asarray(t, dtype=float) + np.einsum("...ij,...j->...i", r, np.asarray(points, dtype=float))
