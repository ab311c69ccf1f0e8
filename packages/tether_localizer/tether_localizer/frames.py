"""Mapping between the paper's y-up frame and this project's REP-103 reel frame (z up).

Paper (Eq. 1): ``x_p = L cos(theta) sin(phi)``, ``y_p = L sin(theta)`` (up),
``z_p = L cos(theta) cos(phi)``. REP-103: ``x = L cos(theta) cos(phi)``,
``y = L cos(theta) sin(phi)``, ``z = L sin(theta)``. So ``(x, y, z) = (z_p, x_p, y_p)``: a cyclic
permutation, a proper rotation (det +1), under which elevation and azimuth keep their values and
the paper's up axis ``[0, 1, 0]`` becomes ``[0, 0, 1]``.
"""

from __future__ import annotations

import numpy as np

#: Rotation matrix taking paper-frame coordinates to REP-103 reel coordinates.
PAPER_TO_REP103 = np.array([[0.0, 0.0, 1.0],
                            [1.0, 0.0, 0.0],
                            [0.0, 1.0, 0.0]])


def paper_to_rep103_point(p) -> np.ndarray:
    """Point(s) (..., 3) from the paper's frame to REP-103 [m]."""
    return np.asarray(p, dtype=float) @ PAPER_TO_REP103.T


def quat_to_matrix(q) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of unit quaternions (..., 4) in (x, y, z, w) order."""
    x, y, z, w = np.moveaxis(np.asarray(q, dtype=float), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def paper_to_rep103_quat(q) -> np.ndarray:
    """Attitude quaternion(s) (x, y, z, w) expressed in the paper's frame -> the same attitude
    expressed in REP-103 (``R' = M R M^T``); with M a cyclic permutation this permutes the
    vector part the same way: ``(x, y, z, w) -> (z, x, y, w)``."""
    q = np.asarray(q, dtype=float)
    return np.stack([q[..., 2], q[..., 0], q[..., 1], q[..., 3]], axis=-1)


def straight_paper_frame(length, elevation, azimuth) -> np.ndarray:
    """Eq. 1 literally, in the paper's y-up frame: (..., 3) [m]."""
    L, th, ph = (np.asarray(v, dtype=float) for v in (length, elevation, azimuth))
    return np.stack([L * np.cos(th) * np.sin(ph), L * np.sin(th), L * np.cos(th) * np.cos(ph)], -1)


def lean_angle_paper_frame(q) -> np.ndarray:
    """Eqs. 19-20 literally in the paper's frame: ``n = R(q) [0, 1, 0]``, ``beta = asin(n_y/|n|)``
    [rad]."""
    n = quat_to_matrix(q) @ np.array([0.0, 1.0, 0.0])
    return np.arcsin(n[..., 1] / np.linalg.norm(n, axis=-1))
