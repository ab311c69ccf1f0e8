"""The mission recorder node: every topic on the domain into a rosbag2/MCAP folder, plus ``/tf``.

Messages are recorded as the CDR bytes DDS delivered (``raw=True`` subscriptions), stamped with
the receive time on the node's clock (sim time under ``use_sim_time``). Topics are discovered from
the ROS graph every ``discovery_period`` wall seconds, with a QoS that matches their publishers
(best effort if any publisher is; transient local if all are, e.g. the latched reel mount).

``tf2`` has no wheel, so the node also writes the transform tree into the bag as
``tf2_msgs/msg/TFMessage`` (built with the ``rosbags`` type store; not published on DDS):

- ``/tf_static``: ``base_link -> reel`` from ``/ugv/reel_mount``;
- ``/tf``: ``odom -> base_link`` from ``/ugv/odom``; ``map -> odom`` = ground truth of the
  carrier (``/sim/ground_truth/ugv``) composed with the inverse odometry at the same stamp (what a
  perfect global localizer would publish); ``reel -> uav`` from the estimate ``/uav/pose_reel``.

Parameters: ``output`` (bag folder, must not exist), ``topics`` (string list; empty = all),
``exclude`` (string list), ``discovery_period`` [s] (0.5), ``flush_period`` [s] (1.0),
``tf_pair_tolerance`` [s] (0.005: odometry and ground truth are paired by stamp for ``map -> odom``).
On SIGINT/SIGTERM the bag is closed properly (the signal only sets a flag; no write is cut short); per-topic counts go into ``metadata.yaml``
``custom_data``.
"""

from __future__ import annotations

import importlib
import json
import sys

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from marsupial_core import frames
from marsupial_ros import diagnostics
from marsupial_ros.node_main import run_node

from marsupial.recording import BagWriter, Transform, deserialize, np_quat, np_vec, serialize_tf, stamp_ns
from marsupial.tf_pairing import MapOdomPairing

_DEFAULT_EXCLUDE = ("/parameter_events",)


def _msg_class(msgtype: str):
    pkg, kind, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)


class RecorderNode(Node):
    """Records every topic of the domain into a rosbag2/MCAP folder (see the module docstring)."""

    def __init__(self, **kwargs) -> None:
        super().__init__("mission_recorder", **kwargs)
        output = self.declare_parameter("output", "").value
        if not output:
            raise ValueError("parameter 'output' (bag folder) is required")
        self.only = [t for t in list(self.declare_parameter("topics", [""]).value or []) if t]
        self.exclude = set(self.declare_parameter("exclude", list(_DEFAULT_EXCLUDE)).value or [])
        period = float(self.declare_parameter("discovery_period", 0.5).value)
        flush = float(self.declare_parameter("flush_period", 1.0).value)
        self.writer = BagWriter(output, flush_period=flush)
        self.writer.add_topic("/tf", "tf2_msgs/msg/TFMessage")
        self.writer.add_topic("/tf_static", "tf2_msgs/msg/TFMessage", transient_local=True)
        self.subs: dict[str, object] = {}
        self.pairing = MapOdomPairing(int(1e9 * float(self.declare_parameter("tf_pair_tolerance", 0.005).value)))
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(period, self.discover, clock=self.steady)
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_timer(1.0, self.publish_diagnostics, clock=self.steady)
        self.discover()

    # -------------------------------------------------------------------- discovery
    def discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subs or topic in self.exclude or topic in ("/tf", "/tf_static"):
                continue
            if self.only and topic not in self.only:
                continue
            msgtype = types[0]
            infos = self.get_publishers_info_by_topic(topic)
            if not infos:
                continue
            best_effort = any(i.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT for i in infos)
            latched = all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
            if not self.writer.add_topic(topic, msgtype, reliable=not best_effort, transient_local=latched):
                self.subs[topic] = None
                continue
            try:
                cls = _msg_class(msgtype)
            except (ImportError, AttributeError, ValueError):
                self.get_logger().warning(f"not recording {topic}: cannot import {msgtype}")
                self.subs[topic] = None
                continue
            qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1 if latched else 200,
                             reliability=ReliabilityPolicy.BEST_EFFORT if best_effort
                             else ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                             else DurabilityPolicy.VOLATILE)
            self.subs[topic] = self.create_subscription(
                cls, topic, lambda raw, t=topic, m=msgtype: self.on_message(t, m, raw), qos, raw=True)
            self.get_logger().info(f"recording {topic} [{msgtype}]")

    # -------------------------------------------------------------------- recording
    def on_message(self, topic: str, msgtype: str, raw: bytes) -> None:
        now = self.get_clock().now().nanoseconds
        self.writer.write(topic, now, raw)
        try:
            self.derive_tf(topic, msgtype, raw, now)
        except Exception as exc:  # noqa: BLE001 - a bad message must not stop the recording
            self.get_logger().warning(f"/tf from {topic}: {exc}", throttle_duration_sec=5.0)

    def _write_tf(self, topic: str, now: int, parent: str, child: str, stamp: int, p, q) -> None:
        self.writer.write(topic, now, serialize_tf([Transform(parent, child, stamp, tuple(p), tuple(q))]))

    def derive_tf(self, topic: str, msgtype: str, raw: bytes, now: int) -> None:
        pair = None
        if msgtype == "nav_msgs/msg/Odometry" and topic.endswith("odom"):
            msg = deserialize(raw, msgtype)
            t = stamp_ns(msg.header)
            p, q = np_vec(msg.pose.pose.position), np_quat(msg.pose.pose.orientation)
            parent, child = msg.header.frame_id or frames.ODOM, msg.child_frame_id or frames.BASE_LINK
            self._write_tf("/tf", now, parent, child, t, p, q)
            pair = self.pairing.add_odom(t, p, q, parent)
        elif topic == "/sim/ground_truth/ugv":
            msg = deserialize(raw, msgtype)
            pair = self.pairing.add_ground_truth(stamp_ns(msg.header), np_vec(msg.pose.position),
                                                 np_quat(msg.pose.orientation))
        elif topic.endswith("reel_mount") and msgtype == "geometry_msgs/msg/PoseStamped":
            msg = deserialize(raw, msgtype)
            self._write_tf("/tf_static", now, msg.header.frame_id or frames.BASE_LINK, frames.REEL,
                           stamp_ns(msg.header), np_vec(msg.pose.position), np_quat(msg.pose.orientation))
        elif topic.endswith("pose_reel") and msgtype == "geometry_msgs/msg/PoseWithCovarianceStamped":
            msg = deserialize(raw, msgtype)
            self._write_tf("/tf", now, msg.header.frame_id or frames.REEL, frames.UAV, stamp_ns(msg.header),
                           np_vec(msg.pose.pose.position), np_quat(msg.pose.pose.orientation))
        if pair is not None:
            t, parent, mp, mq = pair
            self._write_tf("/tf", now, frames.MAP, parent, t, mp, mq)

    def publish_diagnostics(self) -> None:
        n = sum(self.writer.counts.values())
        values = {"output": str(self.writer.path)}
        values.update({f"recorded.{t}": c for t, c in sorted(self.writer.counts.items())})
        st = diagnostics.status("mission_recorder: bag", diagnostics.OK,
                                f"{n} messages, {len(self.writer.counts)} topics", values, hardware_id="rosbag2")
        self.pub_diag.publish(diagnostics.diagnostic_array(self.get_clock().now().to_msg(), st))

    def close(self) -> None:
        try:
            self.writer.set_custom_data("marsupial.recorded_counts", json.dumps(self.writer.counts))
        finally:
            self.writer.close()


def main(args: list[str] | None = None) -> int:
    """Console entry point (``python -m marsupial.recorder_node --ros-args -p output:=DIR``).

    Signals only set a flag: an exception raised in the middle of a write could leave a message
    index entry without its record. The loop then closes the bag properly."""
    return run_node(RecorderNode, args, prog="mission_recorder", flag_signals=True)


if __name__ == "__main__":
    sys.exit(main())
