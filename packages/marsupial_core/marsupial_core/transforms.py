"""Rigid transforms: quaternions, roll-pitch-yaw, SE(3) and SE(2) (numpy only).

Conventions (REP-103):

- Quaternions are ``[x, y, z, w]`` (the ``geometry_msgs/Quaternion`` field order).
- Roll-pitch-yaw ``(roll, pitch, yaw)`` [rad] are fixed-axis X-Y-Z angles:
  ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` (the tf2 / ``nav_msgs`` covariance convention).
- An SE(3) transform ``(t, q)`` of frame ``child`` in frame ``parent`` maps child coordinates to
  parent coordinates: ``p_parent = t + R(q) @ p_child``; ``t`` in metres.
- An SE(2) pose is ``(x [m], y [m], yaw [rad])``: the child's origin and heading in the parent.
- Angles are wrapped into ``[-pi, pi)``.

Shapes: every function accepts leading batch dimensions (``(..., 4)`` quaternions, ``(..., 3)``
vectors, ``(..., 3, 3)`` matrices). A single quaternion given as a 4-sequence (list, tuple or a
``(4,)`` array) takes a pure-``math`` path, several times faster than numpy on one value, for
per-step calls in control loops; the result is the same up to the last bit or two.

NaN behaviour (one rule for all): **values never raise, NaN in gives NaN out.** A quaternion
with a non-finite component, or of zero norm, gives a NaN rotation (matrix, product, yaw, ...);
``wrap_angle(nan)`` is NaN. Rotations are normalized where they are used (``quat_to_matrix``,
``compose``, ``invert``), so a non-unit quaternion is the rotation it points at. Validation is
explicit: :func:`quat_normalize` and ``quat_to_matrix(q, check=True)`` raise ``ValueError``
("non-finite" / "zero norm") for a boundary that must refuse bad input with a clear message. A
wrong *shape* (not 4 components) always raises ``ValueError``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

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
    "quat_from_yaw",
    "quat_from_rpy",
    "quat_from_rotvec",
    "quat_between",
    "yaw_of",
    "rpy_to_matrix",
    "matrix_to_rpy",
    "rpy_to_quat",
    "quat_to_rpy",
    "rpy_matrix_derivatives",
    "compose",
    "invert",
    "transform_points",
    "transform_point",
    "se2_compose",
    "se2_invert",
    "se2_transform_point",
]

Array = NDArray[np.float64]

_NAN_MATRIX = ((math.nan,) * 3,) * 3


def _single(q) -> bool:
    """True for one quaternion given as a plain 4-sequence or a ``(4,)`` array (the fast path)."""
    if isinstance(q, np.ndarray):
        return q.shape == (4,)
    return isinstance(q, (list, tuple)) and len(q) == 4 and not isinstance(q[0], (list, tuple, np.ndarray))


def _check_shape(q: Array, what: str = "quaternion") -> None:
    if q.ndim == 0 or q.shape[-1] != 4:
        raise ValueError(f"{what} must have 4 components (x, y, z, w), got shape {q.shape}")


# ------------------------------------------------------------------------------------ angles


def wrap_angle(angle: ArrayLike) -> float | Array:
    """Angle(s) [rad] wrapped into ``[-pi, pi)``; a Python/numpy scalar gives a ``float``, an
    array an array. NaN stays NaN."""
    if isinstance(angle, (int, float)) and not isinstance(angle, bool):
        return (float(angle) + math.pi) % (2.0 * math.pi) - math.pi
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


# ------------------------------------------------------------------------------- quaternions


def quat_normalize(q: ArrayLike) -> Array:
    """``q`` (``(..., 4)``, xyzw) scaled to unit norm: the validating entry point.

    Raises:
        ValueError: not 4 components, a non-finite component, or a (near) zero norm.
    """
    q = np.asarray(q, dtype=float)
    _check_shape(q)
    if not np.all(np.isfinite(q)):
        raise ValueError("quaternion has non-finite components")
    # scaled by the largest component first, so a huge but finite quaternion (1e154) does not
    # overflow its squared norm into inf (and the result into zeros)
    m = np.max(np.abs(q), axis=-1, keepdims=True)
    if np.any(m < 1e-9):
        raise ValueError("quaternion has zero norm")
    qs = q / m
    n = np.linalg.norm(qs, axis=-1, keepdims=True)
    if np.any(n * m < 1e-9):
        raise ValueError("quaternion has zero norm")
    return qs / n


def quat_to_matrix(q: ArrayLike, check: bool = False) -> Array:
    """Rotation matrix ``(..., 3, 3)`` of quaternion(s) ``q`` (``(..., 4)``, xyzw; normalized here).

    Args:
        q: quaternion(s), xyzw.
        check: raise ``ValueError`` (as :func:`quat_normalize`) for a non-finite or zero quaternion
            instead of returning a NaN matrix.
    """
    if check:
        q = quat_normalize(q)
    if _single(q):
        x, y, z, w = (float(v) for v in q)
        n2 = x * x + y * y + z * z + w * w
        if not (n2 > 0.0 and math.isfinite(n2)):
            return np.array(_NAN_MATRIX)
        s = 2.0 / n2
        return np.array([
            [1.0 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
            [s * (x * y + z * w), 1.0 - s * (x * x + z * z), s * (y * z - x * w)],
            [s * (x * z - y * w), s * (y * z + x * w), 1.0 - s * (x * x + y * y)],
        ])
    q = np.asarray(q, dtype=float)
    _check_shape(q)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        n2 = x * x + y * y + z * z + w * w
        s = np.where(n2 > 0.0, 2.0 / np.where(n2 > 0.0, n2, 1.0), np.nan)
    out = np.empty(q.shape[:-1] + (3, 3))
    out[..., 0, 0] = 1 - s * (y * y + z * z)
    out[..., 0, 1] = s * (x * y - z * w)
    out[..., 0, 2] = s * (x * z + y * w)
    out[..., 1, 0] = s * (x * y + z * w)
    out[..., 1, 1] = 1 - s * (x * x + z * z)
    out[..., 1, 2] = s * (y * z - x * w)
    out[..., 2, 0] = s * (x * z - y * w)
    out[..., 2, 1] = s * (y * z + x * w)
    out[..., 2, 2] = 1 - s * (x * x + y * y)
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
    """Hamilton product ``q1 * q2`` (xyzw): the rotation ``q2`` followed, in the parent, by ``q1``.
    Not normalized (the product of unit quaternions is unit)."""
    if _single(q1) and _single(q2):
        ax, ay, az, aw = (float(v) for v in q1)
        bx, by, bz, bw = (float(v) for v in q2)
        return np.array([
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ])
    a = np.asarray(q1, dtype=float)
    b = np.asarray(q2, dtype=float)
    _check_shape(a)
    _check_shape(b)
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
    if _single(q):
        x, y, z, w = (float(v) for v in q)
        return np.array([-x, -y, -z, w])
    q = np.asarray(q, dtype=float)
    _check_shape(q)
    return np.concatenate([-q[..., :3], q[..., 3:]], axis=-1)


def quat_from_yaw(yaw: ArrayLike) -> Array:
    """Quaternion(s) (xyzw) of a rotation by ``yaw`` [rad] about z."""
    if isinstance(yaw, (int, float)) and not isinstance(yaw, bool):
        h = 0.5 * float(yaw)
        return np.array([0.0, 0.0, math.sin(h), math.cos(h)])
    h = 0.5 * np.asarray(yaw, dtype=float)
    z = np.zeros_like(h)
    return np.stack([z, z, np.sin(h), np.cos(h)], axis=-1)


def quat_from_rpy(roll: float, pitch: float, yaw: float) -> Array:
    """Quaternion (xyzw) of fixed-axis X-Y-Z ``roll``, ``pitch``, ``yaw`` [rad] (scalars; see
    :func:`rpy_to_quat` for arrays)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy])


def quat_from_rotvec(v: ArrayLike) -> Array:
    """Quaternion (xyzw) of one rotation vector ``v`` (3,) [rad] (axis times angle)."""
    v = np.asarray(v, dtype=float)
    angle = float(np.linalg.norm(v))
    if angle < 1e-12:
        return np.array([0.5 * v[0], 0.5 * v[1], 0.5 * v[2], 1.0]) / math.sqrt(1 + 0.25 * angle * angle)
    axis = v / angle
    s = math.sin(0.5 * angle)
    return np.array([axis[0] * s, axis[1] * s, axis[2] * s, math.cos(0.5 * angle)])


def quat_between(u: ArrayLike, v: ArrayLike) -> Array:
    """Shortest rotation (xyzw) taking direction ``u`` (3,) onto direction ``v`` (3,)."""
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


def yaw_of(q: ArrayLike) -> float | Array:
    """Heading [rad] of quaternion(s) ``q`` (xyzw): the body x axis projected on the horizontal
    plane, ``atan2(R[1, 0], R[0, 0])``. A single quaternion gives a ``float``. Scale-free (a
    non-unit quaternion gives its rotation's yaw); NaN in, NaN out."""
    if _single(q):
        x, y, z, w = (float(v) for v in q)
        return math.atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z)
    q = np.asarray(q, dtype=float)
    _check_shape(q)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.arctan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z)


# ------------------------------------------------------------------------------ roll-pitch-yaw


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
    return np.stack([
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    ], axis=-1)


def quat_to_rpy(q: ArrayLike) -> Array:
    """Roll, pitch, yaw [rad] of quaternion(s) ``q`` (xyzw)."""
    return matrix_to_rpy(quat_to_matrix(q))


# ------------------------------------------------------------------------------------- SE(3)


def _unit_positive_w(q: Array) -> Array:
    with np.errstate(divide="ignore", invalid="ignore"):
        q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return q * np.where(q[..., 3:4] < 0.0, -1.0, 1.0)


def compose(t1: ArrayLike, q1: ArrayLike, t2: ArrayLike, q2: ArrayLike) -> tuple[Array, Array]:
    """Compose transforms: ``(t1, q1)`` of B in A with ``(t2, q2)`` of C in B -> C in A.

    Args:
        t1, t2: translations [m], ``(..., 3)``.
        q1, q2: rotations, quaternions xyzw ``(..., 4)`` (normalized here).

    Returns:
        ``(t, q)`` with ``t = t1 + R(q1) t2`` [m] and ``q = q1 * q2`` (unit, ``w >= 0``).
    """
    r1 = quat_to_matrix(q1)
    t1 = np.asarray(t1, dtype=float)
    t2 = np.asarray(t2, dtype=float)
    if r1.ndim == 2 and t2.ndim == 1:
        t = t1 + r1 @ t2
    else:
        t = t1 + np.einsum("...ij,...j->...i", r1, t2)
    return t, _unit_positive_w(quat_multiply(q1, q2))


def invert(t: ArrayLike, q: ArrayLike) -> tuple[Array, Array]:
    """Inverse of transform ``(t [m], q xyzw)``: returns ``(-R^T t, conj(q))`` (``q`` unit)."""
    r = quat_to_matrix(q)
    t = np.asarray(t, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        qn = np.asarray(q, dtype=float) / np.linalg.norm(np.asarray(q, dtype=float), axis=-1, keepdims=True)
    if r.ndim == 2 and t.ndim == 1:
        return -(r.T @ t), quat_conjugate(qn)
    return -np.einsum("...ji,...j->...i", r, t), quat_conjugate(qn)


def transform_points(t: ArrayLike, q: ArrayLike, points: ArrayLike) -> Array:
    """Map ``points`` (``(..., 3)`` [m], child frame) to the parent frame: ``t + R(q) p``.

    With one transform and ``(N, 3)`` points every point is mapped by that transform."""
    r = quat_to_matrix(q)
    p = np.asarray(points, dtype=float)
    if r.ndim == 2:
        return p @ r.T + np.asarray(t, dtype=float)
    return np.asarray(t, dtype=float) + np.einsum("...ij,...j->...i", r, p)


#: :func:`transform_points` under the singular name the mission tools use.
transform_point = transform_points


# ------------------------------------------------------------------------------------- SE(2)


def se2_compose(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    """``a ∘ b`` of SE(2) poses ``(x [m], y [m], yaw [rad])``: ``b`` (given in ``a``'s frame) in
    ``a``'s parent. The yaw is the plain sum (not wrapped), as a planner's heading chain needs."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])


def se2_invert(a: Sequence[float]) -> tuple[float, float, float]:
    """Inverse of an SE(2) pose ``(x, y, yaw)``: the parent's origin in the child's frame."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (-(c * a[0] + s * a[1]), s * a[0] - c * a[1], -a[2])


def se2_transform_point(a: Sequence[float], x: float, y: float) -> tuple[float, float]:
    """Point ``(x, y)`` [m] in the child frame of SE(2) pose ``a`` -> the parent frame."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * x - s * y, a[1] + s * x + c * y)
