"""Small rigid-body helpers on numpy arrays (quaternions are (x, y, z, w)); no pybullet.

The quaternion and angle helpers are :mod:`marsupial_core.transforms`, re-exported here for the
sim's modules (one pure-math path per call for single quaternions, as the control loop needs);
only the tether's start shape (:func:`sag_polyline`) lives here.
"""

from __future__ import annotations

import numpy as np

from marsupial_core.transforms import (quat_between, quat_conjugate, quat_from_rotvec, quat_from_rpy,
                                       quat_multiply, quat_to_matrix, wrap_angle, yaw_of)

__all__ = ["quat_between", "quat_conjugate", "quat_from_rotvec", "quat_from_rpy", "quat_multiply",
           "quat_to_matrix", "wrap_angle", "yaw_of", "sag_polyline"]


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
