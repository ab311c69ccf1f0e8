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

Several teams (namespaces ``/team1``, ``/team2`` with frame prefixes ``team1/``, ``team2/``) in one
recording: every topic is recorded under its full name; the transforms above are derived per team
(``/team1/ugv/odom`` pairs with ``/team1/sim/ground_truth/ugv``), and the child frames take the prefix
of the parent frame the message carries (``team1/base_link -> team1/reel``, ``team1/reel ->
team1/uav``), so ``/tf`` holds one tree per team under the shared ``map``.

Parameters (descriptors, read-only): ``output`` (bag folder, must not exist), ``topics`` (string list;
empty = all), ``exclude`` (string list), ``discovery_period`` [s] (0.5), ``flush_period`` [s] (1.0),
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
from marsupial_ros import params as rp
from marsupial_ros.qos import RELIABLE
from marsupial_ros.node_main import run_node

from marsupial.recording import BagWriter, Transform, deserialize, np_quat, np_vec, serialize_tf, stamp_ns
from marsupial.tf_pairing import MapOdomPairing

_DEFAULT_EXCLUDE = ("/parameter_events",)
#: the node's parameters (read-only)
PARAMS: tuple[rp.Spec, ...] = (
    rp.Spec("output", "", "bag folder to create (must not exist; required)"),
    rp.Spec("world", "", "world (built-in name or file) recorded as the latched /viz/world MarkerArray, so a "
            "recording shows the scene in Foxglove's 3-D panel; empty = none"),
    rp.Spec("topics", [""], "topics to record (full names); empty = all", kind="strings"),
    rp.Spec("exclude", list(_DEFAULT_EXCLUDE), "topics not to record (full names)", kind="strings"),
    rp.Spec("discovery_period", 0.5, "period of the topic discovery [s, wall]", low=0.05, high=60.0),
    rp.Spec("flush_period", 1.0, "period of the bag flushes [s, wall]", low=0.05, high=600.0),
    rp.Spec("tf_pair_tolerance", 0.005, "largest stamp difference of odometry and ground truth for map -> odom [s]",
            low=0.0, high=10.0, low_open=True),
)
#: the carrier's ground truth, relative to a team's namespace
GT_UGV = "sim/ground_truth/ugv"


def team_of(topic: str, relative: str | None = None) -> str:
    """The namespace (``/`` or ``/team1/``) of ``topic``: what precedes ``relative`` when the topic
    ends with it, else what precedes the topic's last two name parts (``/team1/ugv/odom`` ->
    ``/team1/``)."""
    if relative and topic.endswith("/" + relative):
        return topic[: len(topic) - len(relative)]
    parts = topic.strip("/").split("/")
    return "/" + "".join(f"{p}/" for p in parts[:-2])


def sibling_frame(parent: str, canonical_parent: str, child: str) -> str:
    """``child`` with the prefix ``parent`` carries (``team1/base_link``, ``base_link``, ``team1/reel``
    -> ``team1/reel``); ``child`` alone when ``parent`` is not a prefixed ``canonical_parent``."""
    if parent.endswith(canonical_parent):
        return parent[: len(parent) - len(canonical_parent)] + child
    return child


def _msg_class(msgtype: str):
    pkg, kind, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)


class RecorderNode(Node):
    """Records every topic of the domain into a rosbag2/MCAP folder (see the module docstring)."""

    def __init__(self, **kwargs) -> None:
        super().__init__("mission_recorder", **kwargs)
        p = rp.declare(self, PARAMS)
        output = p["output"]
        if not output:
            raise ValueError("parameter 'output' (bag folder) is required")
        self.only = [t for t in p["topics"] if t]
        self.exclude = set(t for t in p["exclude"] if t)
        period, flush = p["discovery_period"], p["flush_period"]
        self.writer = BagWriter(output, flush_period=flush)
        self.writer.add_topic("/tf", "tf2_msgs/msg/TFMessage")
        self.writer.add_topic("/tf_static", "tf2_msgs/msg/TFMessage", transient_local=True)
        if p["world"]:
            from marsupial_core.world import load_world

            try:
                self.writer.add_world(load_world(p["world"]), 0)
            except (OSError, ValueError) as exc:   # the recording goes on without the scene
                self.get_logger().warning(f"world {p['world']!r} not recorded: {exc}")
        self.subs: dict[str, object] = {}
        self.pair_tolerance_ns = int(1e9 * p["tf_pair_tolerance"])
        self.pairings: dict[str, MapOdomPairing] = {}   # one per team namespace
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(period, self.discover, clock=self.steady)
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", RELIABLE)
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

    def pairing(self, team: str) -> MapOdomPairing:
        """The ``map -> odom`` pairing of one team namespace."""
        if team not in self.pairings:
            self.pairings[team] = MapOdomPairing(self.pair_tolerance_ns)
        return self.pairings[team]

    def derive_tf(self, topic: str, msgtype: str, raw: bytes, now: int) -> None:
        pair = None
        if msgtype == "nav_msgs/msg/Odometry" and topic.endswith("odom"):
            msg = deserialize(raw, msgtype)
            t = stamp_ns(msg.header)
            p, q = np_vec(msg.pose.pose.position), np_quat(msg.pose.pose.orientation)
            parent = msg.header.frame_id or frames.ODOM
            child = msg.child_frame_id or sibling_frame(parent, frames.ODOM, frames.BASE_LINK)
            self._write_tf("/tf", now, parent, child, t, p, q)
            pair = self.pairing(team_of(topic, "ugv/odom")).add_odom(t, p, q, parent)
        elif topic.endswith("/" + GT_UGV) and msgtype == "geometry_msgs/msg/PoseStamped":
            msg = deserialize(raw, msgtype)
            pair = self.pairing(team_of(topic, GT_UGV)).add_ground_truth(
                stamp_ns(msg.header), np_vec(msg.pose.position), np_quat(msg.pose.orientation))
        elif topic.endswith("reel_mount") and msgtype == "geometry_msgs/msg/PoseStamped":
            msg = deserialize(raw, msgtype)
            parent = msg.header.frame_id or frames.BASE_LINK
            self._write_tf("/tf_static", now, parent, sibling_frame(parent, frames.BASE_LINK, frames.REEL),
                           stamp_ns(msg.header), np_vec(msg.pose.position), np_quat(msg.pose.orientation))
        elif topic.endswith("pose_reel") and msgtype == "geometry_msgs/msg/PoseWithCovarianceStamped":
            msg = deserialize(raw, msgtype)
            parent = msg.header.frame_id or frames.REEL
            self._write_tf("/tf", now, parent, sibling_frame(parent, frames.REEL, frames.UAV), stamp_ns(msg.header),
                           np_vec(msg.pose.pose.position), np_quat(msg.pose.pose.orientation))
        if pair is not None:
            t, parent, mp, mq = pair
            self._write_tf("/tf", now, frames.MAP, parent, t, mp, mq)

    def publish_diagnostics(self) -> None:
        n = sum(self.writer.counts.values())
        values = {"output": str(self.writer.path)}
        values.update({f"recorded.{t}": c for t, c in sorted(self.writer.counts.items())})
        st = diagnostics.status(diagnostics.qualified("mission_recorder: bag", self.get_namespace()), diagnostics.OK,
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
