"""The reel mount: the fixed pose of the ``reel`` frame (tether exit point) in ``base_link``."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from marsupial_core.frames import DEFAULT_REEL_MOUNT_XYZ
from ugv_carrier.transforms import matrix_to_rpy, quat_normalize, quat_to_matrix, rpy_to_quat

__all__ = ["ReelMount", "DEFAULT_REEL_TRANSLATION"]

#: Default reel exit point in ``base_link`` [m]: on the carrier's centre line, 0.45 m above
#: ``base_link`` (the sim Husky's deck is at about 0.26 m; the reel sits on top of it); the value
#: is :data:`marsupial_core.frames.DEFAULT_REEL_MOUNT_XYZ`.
DEFAULT_REEL_TRANSLATION: tuple[float, float, float] = DEFAULT_REEL_MOUNT_XYZ


@dataclass(frozen=True)
class ReelMount:
    """Pose of the ``reel`` frame in ``base_link`` (fixed, known by calibration).

    Attributes:
        translation: ``(3,)`` reel origin (the tether exit point) in ``base_link`` [m].
            Default ``(0.0, 0.0, 0.45)``.
        quaternion: ``(4,)`` orientation of ``reel`` in ``base_link``, xyzw. Default identity:
            reel x forward along the carrier heading, z up (the frame the tether sensor reports
            elevation/azimuth in).
    """

    translation: NDArray[np.float64] = field(
        default_factory=lambda: np.array(DEFAULT_REEL_TRANSLATION, dtype=float))
    quaternion: NDArray[np.float64] = field(default_factory=lambda: np.array([0.0, 0.0, 0.0, 1.0]))

    def __post_init__(self) -> None:
        t = np.asarray(self.translation, dtype=float).reshape(-1)
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise ValueError(f"ReelMount.translation must be 3 finite numbers [m], got {self.translation!r}")
        try:
            q = quat_normalize(np.asarray(self.quaternion, dtype=float).reshape(-1))
        except ValueError as exc:
            raise ValueError(f"ReelMount.quaternion: {exc}") from exc
        object.__setattr__(self, "translation", t)
        object.__setattr__(self, "quaternion", q)

    @classmethod
    def from_rpy(cls, translation: Sequence[float] = DEFAULT_REEL_TRANSLATION,
                 rpy: Sequence[float] = (0.0, 0.0, 0.0)) -> "ReelMount":
        """Build from a translation [m] and roll, pitch, yaw [rad] (fixed-axis X-Y-Z)."""
        r = np.asarray(rpy, dtype=float).reshape(-1)
        if r.shape != (3,) or not np.all(np.isfinite(r)):
            raise ValueError(f"ReelMount rpy must be 3 finite angles [rad], got {rpy!r}")
        return cls(np.asarray(translation, dtype=float), rpy_to_quat(r))

    @classmethod
    def from_list(cls, values: Sequence[float]) -> "ReelMount":
        """From a flat parameter list: ``[x, y, z]``, ``[x, y, z, roll, pitch, yaw]`` or
        ``[x, y, z, qx, qy, qz, qw]`` ([m], [rad]) -- the form ROS parameters take."""
        v = [float(a) for a in values]
        if not all(math.isfinite(a) for a in v):
            raise ValueError(f"reel mount values must be finite, got {values!r}")
        if len(v) == 3:
            return cls(np.array(v))
        if len(v) == 6:
            return cls.from_rpy(v[:3], v[3:])
        if len(v) == 7:
            return cls(np.array(v[:3]), np.array(v[3:]))
        raise ValueError(f"reel mount needs 3, 6 or 7 numbers (xyz, xyz+rpy, xyz+quat xyzw), got {len(v)}")

    @property
    def rotation_matrix(self) -> NDArray[np.float64]:
        """``(3, 3)`` rotation of ``reel`` in ``base_link``."""
        return quat_to_matrix(self.quaternion)

    @property
    def rpy(self) -> NDArray[np.float64]:
        """Roll, pitch, yaw [rad] of ``reel`` in ``base_link``."""
        return matrix_to_rpy(self.rotation_matrix)

    def to_base(self, p_reel: ArrayLike) -> NDArray[np.float64]:
        """Map point(s) ``(..., 3)`` from ``reel`` to ``base_link`` [m]: ``t + R p``."""
        p = np.asarray(p_reel, dtype=float)
        return self.translation + p @ self.rotation_matrix.T
