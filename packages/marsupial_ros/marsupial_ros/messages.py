"""The core's types on the wire: message <-> plain values, written once for every node."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from marsupial_core.tether import TETHER_FRAME, TetherReading, decode_tether_state, encode_tether_state

__all__ = ["tether_state_msg", "tether_reading_of", "pose_stamped", "xyz_of", "xyzw_of"]


def tether_state_msg(reading: TetherReading, stamp, frame_id: str = TETHER_FRAME) -> JointState:
    """``/tether/state`` JointState of ``reading`` (layout: :mod:`marsupial_core.tether`)."""
    msg = JointState()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.name, msg.position, msg.effort = encode_tether_state(reading)
    return msg


def tether_reading_of(msg) -> TetherReading:
    """The reading in a ``/tether/state`` JointState (joints by name).

    Raises:
        marsupial_core.tether.TetherStateError: a joint missing or without a position.
    """
    return decode_tether_state(list(msg.name), list(msg.position), list(msg.effort))


def pose_stamped(position: Sequence[float], frame_id: str, stamp,
                 orientation: Sequence[float] = (0.0, 0.0, 0.0, 1.0)) -> PoseStamped:
    """A PoseStamped at ``position`` [m] with quaternion ``orientation`` (xyzw)."""
    msg = PoseStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = (float(v) for v in position)
    (msg.pose.orientation.x, msg.pose.orientation.y, msg.pose.orientation.z,
     msg.pose.orientation.w) = (float(v) for v in orientation)
    return msg


def xyz_of(point) -> np.ndarray:
    """``(3,)`` array of a Point / Vector3."""
    return np.array([point.x, point.y, point.z], dtype=float)


def xyzw_of(q) -> np.ndarray:
    """``(4,)`` xyzw array of a Quaternion."""
    return np.array([q.x, q.y, q.z, q.w], dtype=float)
