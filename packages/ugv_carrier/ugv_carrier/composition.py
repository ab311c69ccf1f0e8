"""The UAV's position in ``odom`` from odometry, the reel mount and a reel-frame estimate.

Chain of frames: ``odom`` --(odometry, uncertain)--> ``base_link`` --(mount, fixed)--> ``reel``
--(localizer, uncertain)--> UAV.

    p_odom = t + R(rpy) @ l,     l = m_t + M @ p_reel          (lever arm in base_link [m])

with ``(t, rpy)`` the odometry pose (6x6 covariance ``S`` over ``(x, y, z, roll, pitch, yaw)``),
``(m_t, M)`` the mount and ``p_reel`` the UAV in ``reel`` with 3x3 covariance ``C``. Odometry and the
reel-frame estimate are independent, so to first order

    cov(p_odom) = J S J^T + (R M) C (R M)^T,
    J = [ I_3 | dR/droll @ l, dR/dpitch @ l, dR/dyaw @ l ]          (3 x 6)

The second block of ``J`` is the rotation uncertainty of the carrier acting on the lever arm: a yaw
variance ``s^2`` alone adds ``s^2 * |l_xy|^2`` along the horizontal tangent ``e_z x (R l)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ugv_carrier.mount import ReelMount
from ugv_carrier.pose import Pose3D
from ugv_carrier.transforms import quat_to_rpy, rpy_matrix_derivatives, rpy_to_matrix

__all__ = ["compose_position", "compose_position_arrays"]

Array = NDArray[np.float64]


def compose_position_arrays(odom_position: ArrayLike, odom_rpy: ArrayLike, odom_covariance: ArrayLike,
                            mount_translation: ArrayLike, mount_rotation: ArrayLike,
                            p_reel: ArrayLike, cov_reel: ArrayLike) -> tuple[Array, Array]:
    """Array form of :func:`compose_position`; every input broadcasts over leading dimensions.

    Args:
        odom_position: ``(..., 3)`` base_link origin in odom [m].
        odom_rpy: ``(..., 3)`` base_link roll, pitch, yaw in odom [rad].
        odom_covariance: ``(..., 6, 6)`` covariance over (x, y, z, roll, pitch, yaw).
        mount_translation: ``(..., 3)`` reel origin in base_link [m].
        mount_rotation: ``(..., 3, 3)`` rotation of reel in base_link.
        p_reel: ``(..., 3)`` UAV position in reel [m].
        cov_reel: ``(..., 3, 3)`` its covariance [m^2].

    Returns:
        ``(p_odom (..., 3) [m], cov_odom (..., 3, 3) [m^2])``.
    """
    t = np.asarray(odom_position, dtype=float)
    rpy = np.asarray(odom_rpy, dtype=float)
    s = np.asarray(odom_covariance, dtype=float)
    mt = np.asarray(mount_translation, dtype=float)
    mr = np.asarray(mount_rotation, dtype=float)
    p = np.asarray(p_reel, dtype=float)
    c = np.asarray(cov_reel, dtype=float)
    for name, arr, tail in (("odom_position", t, (3,)), ("odom_rpy", rpy, (3,)),
                            ("odom_covariance", s, (6, 6)), ("mount_translation", mt, (3,)),
                            ("mount_rotation", mr, (3, 3)), ("p_reel", p, (3,)), ("cov_reel", c, (3, 3))):
        if arr.shape[arr.ndim - len(tail):] != tail:
            raise ValueError(f"{name} must end in shape {tail}, got {arr.shape}")

    r = rpy_to_matrix(rpy)                                     # (..., 3, 3)
    lever = mt + np.einsum("...ij,...j->...i", mr, p)          # (..., 3) in base_link
    p_odom = t + np.einsum("...ij,...j->...i", r, lever)

    d_r = rpy_matrix_derivatives(rpy)                          # (..., 3[k], 3, 3)
    j_rot = np.einsum("...kij,...j->...ik", d_r, lever)  # (..., 3, 3[k])
    eye = np.broadcast_to(np.eye(3), j_rot.shape)
    j = np.concatenate([eye, j_rot], axis=-1)                  # (..., 3, 6)
    rm = r @ mr                                                # reel -> odom rotation
    cov = j @ s @ np.swapaxes(j, -1, -2) + rm @ c @ np.swapaxes(rm, -1, -2)
    cov = 0.5 * (cov + np.swapaxes(cov, -1, -2))
    return p_odom, cov


def compose_position(odom: Pose3D, mount: ReelMount, p_reel: ArrayLike,
                     cov_reel: ArrayLike | None = None) -> tuple[Array, Array]:
    """UAV position in ``odom`` and its first-order covariance.

    Args:
        odom: pose of ``base_link`` in ``odom`` with its 6x6 covariance (e.g.
            ``OdomState.to_pose3d()`` or the content of a ``nav_msgs/Odometry``).
        mount: pose of ``reel`` in ``base_link`` (fixed, no uncertainty).
        p_reel: UAV position in ``reel`` [m], ``(3,)`` or ``(N, 3)`` for N readings.
        cov_reel: its covariance [m^2], ``(3, 3)`` or ``(N, 3, 3)``; default zero.

    Returns:
        ``(p_odom, cov_odom)``: ``(3,)``/``(N, 3)`` [m] and ``(3, 3)``/``(N, 3, 3)`` [m^2].

    Raises:
        ValueError: on wrong shapes or non-finite inputs (naming the argument).
    """
    p = np.asarray(p_reel, dtype=float)
    c = np.zeros(p.shape[:-1] + (3, 3)) if cov_reel is None else np.asarray(cov_reel, dtype=float)
    if not np.all(np.isfinite(p)):
        raise ValueError("p_reel has non-finite values")
    if not np.all(np.isfinite(c)):
        raise ValueError("cov_reel has non-finite values")
    return compose_position_arrays(odom.position, quat_to_rpy(odom.quaternion), odom.covariance,
                                   mount.translation, mount.rotation_matrix, p, c)
