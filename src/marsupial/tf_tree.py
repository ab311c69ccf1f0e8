"""The transform tree of a run, derived from its topics (pure: decoded messages in, transforms out).

``tf2`` has no wheel, so the nodes publish poses as messages and whoever needs the tree (the
recorder's ``/tf`` in the bag, the Foxglove live view) derives it the same way, here:

- ``/tf_static``: ``base_link -> reel`` from ``/ugv/reel_mount`` (latched PoseStamped in base_link);
- ``/tf``: ``odom -> base_link`` from ``/ugv/odom`` (nav_msgs/Odometry); ``map -> odom`` = the
  carrier's ground truth (``/sim/ground_truth/ugv``) composed with the inverse odometry at the same
  stamp (what a perfect global localizer would publish, :class:`marsupial.tf_pairing.MapOdomPairing`);
  ``reel -> uav`` from the localizer's estimate ``/uav/pose_reel``.

Messages are any objects with the ROS field names (``rosbags`` or rclpy messages).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from marsupial_core import frames

from marsupial.recording import Transform
from marsupial.tf_pairing import MapOdomPairing

__all__ = ["TfTree", "TF", "TF_STATIC"]

TF, TF_STATIC = "/tf", "/tf_static"


def _vec(v: Any) -> tuple[float, float, float]:
    return (float(v.x), float(v.y), float(v.z))


def _quat(q: Any) -> tuple[float, float, float, float]:
    return (float(q.x), float(q.y), float(q.z), float(q.w))


def _stamp(header: Any) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


class TfTree:
    """Turns the run's pose topics into ``(topic, Transform)`` pairs (``topic``: ``/tf`` or ``/tf_static``).

    Args:
        pair_tolerance_ns: largest stamp difference of an odometry / ground-truth pair [ns].
    """

    #: the message types :meth:`update` can take transforms from (others give none: skip decoding them)
    INPUT_TYPES = frozenset({"nav_msgs/msg/Odometry", "geometry_msgs/msg/PoseStamped",
                             "geometry_msgs/msg/PoseWithCovarianceStamped"})

    def __init__(self, pair_tolerance_ns: int = 5_000_000) -> None:
        self.pairing = MapOdomPairing(int(pair_tolerance_ns))
        #: the latest transform per child frame (a live view sends them to late joiners)
        self.latest: dict[str, tuple[str, Transform]] = {}

    def update(self, topic: str, msgtype: str, msg: Any) -> list[tuple[str, Transform]]:
        """The transforms that ``msg`` (of ``msgtype``, received on ``topic``) gives; often none."""
        out: list[tuple[str, Transform]] = []
        pair = None
        if msgtype == "nav_msgs/msg/Odometry" and topic.endswith("odom"):
            t = _stamp(msg.header)
            p, q = _vec(msg.pose.pose.position), _quat(msg.pose.pose.orientation)
            parent = msg.header.frame_id or frames.ODOM
            out.append((TF, Transform(parent, msg.child_frame_id or frames.BASE_LINK, t, p, q)))
            pair = self.pairing.add_odom(t, p, q, parent)
        elif topic == "/sim/ground_truth/ugv" and msgtype == "geometry_msgs/msg/PoseStamped":
            pair = self.pairing.add_ground_truth(_stamp(msg.header), _vec(msg.pose.position),
                                                 _quat(msg.pose.orientation))
        elif topic.endswith("reel_mount") and msgtype == "geometry_msgs/msg/PoseStamped":
            out.append((TF_STATIC, Transform(msg.header.frame_id or frames.BASE_LINK, frames.REEL,
                                             _stamp(msg.header), _vec(msg.pose.position),
                                             _quat(msg.pose.orientation))))
        elif topic.endswith("pose_reel") and msgtype == "geometry_msgs/msg/PoseWithCovarianceStamped":
            out.append((TF, Transform(msg.header.frame_id or frames.REEL, frames.UAV, _stamp(msg.header),
                                      _vec(msg.pose.pose.position), _quat(msg.pose.pose.orientation))))
        if pair is not None:
            t, parent, mp, mq = pair
            out.append((TF, Transform(frames.MAP, parent, t, tuple(float(x) for x in np.asarray(mp)),
                                      tuple(float(x) for x in np.asarray(mq)))))
        for item in out:
            self.latest[item[1].child] = item
        return out
