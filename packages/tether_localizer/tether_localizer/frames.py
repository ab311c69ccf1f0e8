"""Mapping between the paper's y-up frame and this project's REP-103 reel frame (z up).

Paper (Eq. 1): ``x_p = L cos(theta) sin(phi)``, ``y_p = L sin(theta)`` (up),
``z_p = L cos(theta) cos(phi)``. REP-103: ``x = L cos(theta) cos(phi)``,
``y = L cos(theta) sin(phi)``, ``z = L sin(theta)``. So ``(x, y, z) = (z_p, x_p, y_p)``: a cyclic
permutation, a proper rotation (det +1), under which elevation and azimuth keep their values and
the paper's up axis ``[0, 1, 0]`` becomes ``[0, 0, 1]``.
"""

from __future__ import annotations

import numpy as np
from marsupial_core.transforms import quat_multiply, quat_to_matrix

__all__ = ["PAPER_TO_REP103", "paper_to_rep103_point", "paper_to_rep103_quat", "quat_multiply",
           "quat_to_matrix", "straight_paper_frame", "lean_angle_paper_frame", "readings_to_level"]

#: Rotation matrix taking paper-frame coordinates to REP-103 reel coordinates.
PAPER_TO_REP103 = np.array([[0.0, 0.0, 1.0],
                            [1.0, 0.0, 0.0],
                            [0.0, 1.0, 0.0]])


def paper_to_rep103_point(p) -> np.ndarray:
    """Point(s) (..., 3) from the paper's frame to REP-103 [m]."""
    return np.asarray(p, dtype=float) @ PAPER_TO_REP103.T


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


def readings_to_level(elevation, azimuth, quat_xyzw, reel_attitude):
    """Tether angles and UAV attitude of a tilted reel re-expressed in a level frame.

    The catenary and the force balance live in a gravity-aligned frame. A reel mounted with roll or
    pitch, or on a carrier that pitches, measures in its own tilted frame; this rotates the
    readings into the level frame that shares the reel's origin.

    Args:
        elevation: tether elevation in the reel frame [rad], (N,).
        azimuth: tether azimuth in the reel frame [rad], (N,).
        quat_xyzw: UAV attitude relative to the reel frame, (N, 4), or None.
        reel_attitude: orientation of the reel frame in a gravity-aligned, z-up frame,
            quaternion (x, y, z, w), (4,) or (N, 4).

    Returns:
        ``(elevation_level, azimuth_level, quat_level, R)`` with ``R`` (N, 3, 3) the rotation
        taking reel-frame vectors to the level frame; angles in [rad].
    """
    R = np.broadcast_to(quat_to_matrix(reel_attitude), (np.shape(elevation)[0], 3, 3))
    c = np.cos(elevation)
    t = np.stack([c * np.cos(azimuth), c * np.sin(azimuth), np.sin(elevation)], axis=-1)
    tl = np.einsum("nij,nj->ni", R, t)
    el = np.arcsin(np.clip(tl[:, 2], -1.0, 1.0))
    az = np.arctan2(tl[:, 1], tl[:, 0])
    ql = None if quat_xyzw is None else quat_multiply(
        np.broadcast_to(np.asarray(reel_attitude, dtype=float), np.shape(quat_xyzw)), quat_xyzw)
    return el, az, ql, R
