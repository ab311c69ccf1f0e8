"""A 3-D pose with a 6x6 covariance, the content of ``geometry_msgs/PoseWithCovariance``."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ugv_carrier.transforms import quat_normalize, quat_to_matrix, quat_to_rpy

__all__ = ["Pose3D"]


@dataclass(frozen=True)
class Pose3D:
    """Pose of a child frame in a parent frame, with uncertainty.

    Attributes:
        position: ``(3,)`` translation of the child origin in the parent frame [m].
        quaternion: ``(4,)`` orientation, xyzw, unit norm (normalized on construction).
        covariance: ``(6, 6)`` covariance of ``(x, y, z, roll, pitch, yaw)`` [m^2, m*rad, rad^2],
            the ``geometry_msgs/PoseWithCovariance`` order (REP-103); roll-pitch-yaw are fixed-axis
            X-Y-Z angles, perturbed additively around the mean.
    """

    position: NDArray[np.float64]
    quaternion: NDArray[np.float64]
    covariance: NDArray[np.float64] = field(default_factory=lambda: np.zeros((6, 6)))

    def __post_init__(self) -> None:
        p = np.asarray(self.position, dtype=float).reshape(-1)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise ValueError(f"Pose3D.position must be 3 finite numbers, got {self.position!r}")
        q = quat_normalize(np.asarray(self.quaternion, dtype=float).reshape(-1))
        c = np.asarray(self.covariance, dtype=float)
        if c.size == 36:
            c = c.reshape(6, 6)
        if c.shape != (6, 6) or not np.all(np.isfinite(c)):
            raise ValueError("Pose3D.covariance must be a finite 6x6 matrix (36 numbers, row-major)")
        object.__setattr__(self, "position", p)
        object.__setattr__(self, "quaternion", q)
        object.__setattr__(self, "covariance", 0.5 * (c + c.T))

    @classmethod
    def from_arrays(cls, position: ArrayLike, quaternion: ArrayLike,
                    covariance: ArrayLike | None = None) -> "Pose3D":
        """Build from message-like fields; ``covariance`` may be the flat 36-element ROS array."""
        cov = np.zeros((6, 6)) if covariance is None else np.asarray(covariance, dtype=float)
        return cls(np.asarray(position, dtype=float), np.asarray(quaternion, dtype=float), cov)

    @property
    def rotation_matrix(self) -> NDArray[np.float64]:
        """``(3, 3)`` rotation of the child frame in the parent frame."""
        return quat_to_matrix(self.quaternion)

    @property
    def rpy(self) -> NDArray[np.float64]:
        """``(3,)`` roll, pitch, yaw [rad]."""
        return quat_to_rpy(self.quaternion)

    def covariance_flat(self) -> list[float]:
        """The covariance as the row-major list of 36 floats a ROS message wants."""
        return [float(v) for v in self.covariance.reshape(-1)]
