"""Frame names and point conventions: the one place that says which point is "the UAV", where
``odom`` starts in ``map`` and where the reel sits on the carrier (REP-103 / REP-105).

Frames: ``map`` (the world) -> ``odom`` -> ``base_link`` (the carrier, on the ground under its
centre) -> ``reel`` (the tether exit point, fixed on the carrier); ``uav`` (the UAV body).

- **The UAV point** that estimates, plans and set points mean is the **tether attachment point**:
  what the tether localizer estimates (``/uav/pose``, ``/uav/pose_reel``) and what
  ``/sim/ground_truth/tether_end`` reports. It sits at :data:`UAV_TETHER_ATTACHMENT` in the UAV
  body frame, 5 cm below the centre of mass, which is what the sim's position controller flies
  (``/uav/cmd``). Convert with :func:`centre_from_attachment` / :func:`attachment_from_centre`.
- **odom in map**: the carrier's odometry starts at zero at its start pose, so ``odom`` is the
  world's ``ugv_start`` pose in ``map`` (:func:`odom_in_map`); measured at one instant from the
  odometry and the carrier's true pose, it is :func:`odom_in_map_from`.
- **Reel mount**: ``base_link -> reel``, :data:`DEFAULT_REEL_MOUNT_XYZ` / ``_RPY`` unless the
  mission says otherwise; the carrier publishes the one in use on ``/ugv/reel_mount`` (latched).
  The floor is ``z = 0`` in ``base_link``, so in the reel frame it is at
  :func:`floor_z_in_reel` (negative: the reel is above the floor).
- **Frame prefix** (several teams in one world): a node's ``frame_prefix`` parameter (as
  robot_state_publisher has) prefixes every frame id it stamps: ``team1/`` gives ``team1/odom``,
  ``team1/base_link``, ``team1/reel``, ``team1/uav``; ``map`` is shared and never prefixed. An empty
  prefix gives today's names. :func:`prefixed` stamps, :func:`unprefixed` reads a received frame id
  back (None when it belongs to another prefix).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from marsupial_core import transforms as tf

__all__ = ["MAP", "ODOM", "BASE_LINK", "REEL", "UAV", "UAV_TETHER_ATTACHMENT", "DEFAULT_REEL_MOUNT_XYZ",
           "DEFAULT_REEL_MOUNT_RPY", "odom_in_map", "odom_in_map_from", "reel_mount", "reel_in_odom", "centre_from_attachment",
           "attachment_from_centre", "floor_z_in_reel", "SHARED_FRAMES", "normalize_prefix", "prefixed",
           "unprefixed", "canonical", "team_topic", "GLOBAL_TOPICS"]

Array = NDArray[np.float64]

MAP = "map"
ODOM = "odom"
BASE_LINK = "base_link"
REEL = "reel"
UAV = "uav"

#: frames every team shares: never prefixed
SHARED_FRAMES: frozenset[str] = frozenset({MAP})

#: the UAV's tether attachment point in its body frame [m] (the point estimates and plans mean)
UAV_TETHER_ATTACHMENT: tuple[float, float, float] = (0.0, 0.0, -0.05)
#: default ``base_link -> reel`` translation [m]: 0.45 m above the ground over the carrier's centre
DEFAULT_REEL_MOUNT_XYZ: tuple[float, float, float] = (0.0, 0.0, 0.45)
#: default ``base_link -> reel`` roll, pitch, yaw [rad]
DEFAULT_REEL_MOUNT_RPY: tuple[float, float, float] = (0.0, 0.0, 0.0)


def odom_in_map(ugv_start: Sequence[float] | object) -> tuple[Array, Array]:
    """``odom`` in ``map`` (``(t [m], q xyzw)``): the carrier's start pose, where its odometry
    starts at zero. ``ugv_start`` is a world's :class:`~marsupial_core.world.Pose2D` or
    ``(x, y, yaw)``."""
    x, y, yaw = ugv_start.as_tuple() if hasattr(ugv_start, "as_tuple") else tuple(ugv_start)  # type: ignore[union-attr]
    return np.array([float(x), float(y), 0.0]), tf.quat_from_yaw(float(yaw))


def odom_in_map_from(odom: tuple[ArrayLike, ArrayLike], truth: tuple[ArrayLike, ArrayLike]
                     ) -> tuple[Array, Array]:
    """``odom`` in ``map`` from one odometry pose (``base_link`` in ``odom``) and the carrier's pose
    in ``map`` at the same instant (ground truth, or a global localizer): ``truth ∘ odom⁻¹``."""
    return tf.compose(*truth, *tf.invert(*odom))


def reel_mount(xyz: Sequence[float] = DEFAULT_REEL_MOUNT_XYZ,
               rpy: Sequence[float] = DEFAULT_REEL_MOUNT_RPY) -> tuple[Array, Array]:
    """``base_link -> reel`` as ``(t [m], q xyzw)`` from ``xyz`` [m] and ``rpy`` [rad]."""
    return np.asarray(xyz, dtype=float), tf.quat_from_rpy(*(float(a) for a in rpy))


def reel_in_odom(base_in_odom: tuple[ArrayLike, ArrayLike], mount: tuple[ArrayLike, ArrayLike]
                 ) -> tuple[Array, Array]:
    """``odom -> reel`` = ``odom -> base_link`` (odometry) ∘ ``base_link -> reel`` (mount)."""
    return tf.compose(*base_in_odom, *mount)


def centre_from_attachment(p_attachment: ArrayLike, q_uav: ArrayLike | None = None) -> Array:
    """UAV centre [m] from its tether attachment point (any frame; ``q_uav`` the UAV's attitude in
    that frame, None = level)."""
    offset = np.asarray(UAV_TETHER_ATTACHMENT) if q_uav is None else tf.quat_to_matrix(q_uav) @ np.asarray(
        UAV_TETHER_ATTACHMENT)
    return np.asarray(p_attachment, dtype=float) - offset


def attachment_from_centre(p_centre: ArrayLike, q_uav: ArrayLike | None = None) -> Array:
    """UAV tether attachment point [m] from its centre (inverse of :func:`centre_from_attachment`)."""
    offset = np.asarray(UAV_TETHER_ATTACHMENT) if q_uav is None else tf.quat_to_matrix(q_uav) @ np.asarray(
        UAV_TETHER_ATTACHMENT)
    return np.asarray(p_centre, dtype=float) + offset


def floor_z_in_reel(mount_xyz: Sequence[float] = DEFAULT_REEL_MOUNT_XYZ) -> float:
    """Height of the floor in the reel frame [m]: ``-(reel height above base_link)``, with
    ``base_link`` on the ground (negative when the reel is above the floor)."""
    return -float(mount_xyz[2])


def normalize_prefix(prefix: str) -> str:
    """A frame prefix in its one form: ``""`` (none) or ``"name/"`` (``"team1"`` and ``"team1/"``
    both give ``"team1/"``; leading slashes are dropped, as tf2 frame ids have none).

    Raises:
        ValueError: the prefix is not a string or holds whitespace.
    """
    if not isinstance(prefix, str):
        raise ValueError(f"frame_prefix: expected a string, got {prefix!r}")
    p = prefix.strip("/")
    if any(c.isspace() for c in p):
        raise ValueError(f"frame_prefix: no whitespace allowed, got {prefix!r}")
    return f"{p}/" if p else ""


def prefixed(frame: str, prefix: str = "") -> str:
    """The frame id a node with ``frame_prefix`` = ``prefix`` stamps for ``frame``: ``prefix +
    frame``, except for the shared frames (``map``) and an empty prefix (``frame`` unchanged)."""
    p = normalize_prefix(prefix)
    if not p or frame in SHARED_FRAMES or not frame or frame.startswith(p):
        return frame
    return p + frame


def unprefixed(frame: str, prefix: str = "") -> str | None:
    """The canonical name (``odom``, ``reel``, ...) of a received frame id, for a node whose
    ``frame_prefix`` is ``prefix``: ``team1/odom`` -> ``odom`` under ``team1/``; a bare name
    (``odom``) is taken as this node's own frame (it arrived on this team's topics); shared frames
    stay as they are. Returns None for a frame of another prefix (``team2/odom`` under ``team1/``)."""
    p = normalize_prefix(prefix)
    if frame in SHARED_FRAMES:
        return frame
    if p and frame.startswith(p):
        return frame[len(p):]
    if "/" in frame.strip("/"):
        return None
    return frame


def canonical(frame: str) -> str:
    """A frame id without any prefix (``team1/odom`` -> ``odom``; ``odom`` and ``map`` unchanged)."""
    return frame.strip("/").rsplit("/", 1)[-1]


#: topics every team shares (absolute, never namespaced)
GLOBAL_TOPICS: frozenset[str] = frozenset({"/clock", "/diagnostics", "/tf", "/tf_static", "/parameter_events",
                                           "/rosout"})


def team_topic(topic: str, namespace: str = "/") -> str:
    """The full name of ``topic`` (given in the root namespace, ``/uav/pose``) for the team in
    ``namespace`` (``/team1`` -> ``/team1/uav/pose``); the shared topics (``/clock``,
    ``/diagnostics``) stay as they are, and the root namespace changes nothing."""
    ns = "/" + (namespace or "").strip("/")
    if ns == "/" or topic in GLOBAL_TOPICS:
        return topic
    return ns + "/" + topic.lstrip("/")
