"""The carrier's SE(3) and quaternion helpers: :mod:`marsupial_core.transforms`, re-exported.

Conventions (REP-103) are the core's: quaternions ``[x, y, z, w]``; roll-pitch-yaw fixed-axis
X-Y-Z (``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``); a transform ``(t, R)`` of ``child`` in ``parent``
maps ``p_parent = t + R @ p_child`` [m]. Every function accepts leading batch dimensions.

The carrier validates at its boundary: :func:`quat_to_matrix` here is the core's with
``check=True`` (``ValueError`` for a non-finite or zero quaternion instead of a NaN matrix).
"""

from __future__ import annotations

from numpy.typing import ArrayLike

from marsupial_core import transforms as _core
from marsupial_core.transforms import *  # noqa: F401,F403  (the carrier's helpers are the core's)
from marsupial_core.transforms import Array

__all__ = list(_core.__all__)


def quat_to_matrix(q: ArrayLike) -> Array:
    """Rotation matrix ``(..., 3, 3)`` of quaternion(s) ``q`` (xyzw; normalized).

    Raises:
        ValueError: a non-finite or zero-norm quaternion, or not 4 components.
    """
    return _core.quat_to_matrix(q, check=True)
