"""The mission tools' rigid-transform helpers: :mod:`marsupial_core.transforms`, re-exported.

Quaternions are xyzw; a transform ``(t, q)`` maps child-frame points into the parent frame:
``p_parent = R(q) p + t``. New code imports :mod:`marsupial_core.transforms` directly.
"""

from marsupial_core.transforms import (compose, invert, quat_conjugate, quat_from_rpy, quat_from_yaw,
                                       quat_multiply, quat_to_matrix, transform_point, yaw_of)

__all__ = ["compose", "invert", "quat_conjugate", "quat_from_rpy", "quat_from_yaw", "quat_multiply",
           "quat_to_matrix", "transform_point", "yaw_of"]
