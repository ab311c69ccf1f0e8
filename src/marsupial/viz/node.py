"""The live view node: a Foxglove WebSocket server (``foxglove-sdk``) for a run, headless.

Run it alone next to any marsupial system (same ``ROS_DOMAIN_ID``)::

    marsupial viz --world cluttered --port 8765          # or: marsupial-viz --ros-args -p port:=8765 ...

and open ``ws://localhost:8765`` in Foxglove (app or web: "Open connection" -> Foxglove WebSocket).

What it serves, each channel with its ``ros2msg`` schema (the full .msg text with dependencies)
and ``cdr`` messages exactly as DDS delivered them:

- every topic of the domain (discovered every ``discovery_period`` [s] like the recorder; QoS
  matched to the publishers), minus ``exclude``;
- ``/tf`` and ``/tf_static`` (``tf2_msgs/msg/TFMessage``): ``map -> odom -> base_link -> reel -> uav``
  derived live by :class:`marsupial.tf_tree.TfTree`. ``tf2_msgs`` has no wheel: these go to
  Foxglove, and onto DDS too (``/tf`` reliable, ``/tf_static`` reliable transient-local, as tf2
  does) once ``marsupial setup tf2-msgs`` has built the package into the venv
  (:mod:`marsupial.tf2_msgs_build`); the node logs which;
- ``/viz/world`` and ``/viz/scene`` (``visualization_msgs/msg/MarkerArray``, :mod:`marsupial.viz.scene`):
  the world's walls and debris; the UGV, the UAV, the true tether chain (``/sim/tether``), the
  catenary the localizer believes in (``/uav/pose_reel`` + the paid-out length) and the planned
  paths. These two are also *published on DDS* (``/viz/world`` reliable transient-local, once;
  ``/viz/scene`` reliable, every ``scene_period`` [s]) so a recording holds the scene too.

Parameters: ``port`` (8765; 0 = any free port, logged), ``host`` (127.0.0.1), ``world`` (built-in
name or path; empty = no world markers), ``scene_period`` [s] (0.2), ``discovery_period`` [s]
(0.5), ``exclude`` (topics not bridged; default ``/parameter_events``, ``/rosout``).
"""

from __future__ import annotations

import importlib
import sys
from typing import Any

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message

from marsupial_core import frames
from marsupial_ros.node_main import run_node

from marsupial.recording import deserialize, known_type, serialize_tf, typestore
from marsupial.tf_tree import TF, TF_STATIC, TfTree
from marsupial.viz import scene

WORLD_TOPIC, SCENE_TOPIC = "/viz/world", "/viz/scene"
_DEFAULT_EXCLUDE = ("/parameter_events", "/rosout")
#: topics whose messages the scene is drawn from
_SCENE_INPUTS = ("/sim/tether", "/uav/pose_reel", "/tether/state", "/uav/path", "/ugv/path")


def _msg_class(msgtype: str):
    pkg, kind, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)


def ros2msg_schema(msgtype: str):
    """The Foxglove schema of ``msgtype``: its ``ros2msg`` text with every dependency."""
    import foxglove

    text, _ = typestore().generate_msgdef(msgtype, ros_version=2)
    return foxglove.Schema(name=msgtype, encoding="ros2msg", data=text.encode("utf-8"))


def to_marker_array(markers: list[scene.Marker], stamp) -> Any:
    """``visualization_msgs/MarkerArray`` of scene markers, stamped ``stamp`` (builtin Time)."""
    from geometry_msgs.msg import Point
    from visualization_msgs.msg import Marker, MarkerArray

    out = MarkerArray()
    for m in markers:
        msg = Marker()
        msg.header.frame_id = m.frame_id
        msg.header.stamp = stamp
        msg.ns, msg.id, msg.type, msg.action = m.ns, int(m.id), int(m.kind), Marker.ADD
        (msg.pose.position.x, msg.pose.position.y, msg.pose.position.z) = m.position
        (msg.pose.orientation.x, msg.pose.orientation.y, msg.pose.orientation.z,
         msg.pose.orientation.w) = m.orientation
        msg.scale.x, msg.scale.y, msg.scale.z = m.scale
        msg.color.r, msg.color.g, msg.color.b, msg.color.a = m.color
        msg.points = [Point(x=p[0], y=p[1], z=p[2]) for p in m.points]
        msg.text = m.text
        msg.frame_locked = True
        out.markers.append(msg)
    return out


class VizNode(Node):
    """Foxglove live view of the domain (see the module docstring)."""

    def __init__(self, **kwargs) -> None:
        super().__init__("viz", **kwargs)
        import foxglove

        port = int(self.declare_parameter("port", 8765).value)
        host = str(self.declare_parameter("host", "127.0.0.1").value)
        world_name = str(self.declare_parameter("world", "").value)
        scene_period = float(self.declare_parameter("scene_period", 0.2).value)
        discovery_period = float(self.declare_parameter("discovery_period", 0.5).value)
        self.exclude = set(self.declare_parameter("exclude", list(_DEFAULT_EXCLUDE)).value or [])
        if not 0 <= port <= 65535:
            raise ValueError(f"parameter port: expected 0-65535, got {port}")
        if scene_period <= 0 or discovery_period <= 0:
            raise ValueError("parameters scene_period and discovery_period: expected > 0 s")
        self.world_markers: list[scene.Marker] = []
        if world_name:
            from marsupial_core.world import WorldFileError, load_world

            try:
                self.world_markers = scene.world_markers(load_world(world_name))
            except (WorldFileError, FileNotFoundError, ValueError) as exc:
                raise ValueError(f"parameter world: {exc}") from None

        self.context_fg = foxglove.Context()
        self.channels: dict[str, Any] = {}
        self.subs: dict[str, Any] = {}
        self.tf = TfTree()
        self.latest: dict[str, Any] = {}
        # The node's own channels exist before the server listens, so every client gets them in
        # the advertisement it is sent on connecting. foxglove-sdk (0.30.3, and its main branch)
        # sends a *new* channel's advertisement before it records the channel for each client,
        # so a client that subscribes at once may be refused ("Unknown channel ID"): 5-32 in 300
        # tries in a tight loop, and once the cause of a CI run whose client got no /tf at all.
        # Channels bridged later (discovered topics) can still meet it (README, "Live view").
        for topic, msgtype in ((TF, "tf2_msgs/msg/TFMessage"), (TF_STATIC, "tf2_msgs/msg/TFMessage"),
                               (WORLD_TOPIC, "visualization_msgs/msg/MarkerArray"),
                               (SCENE_TOPIC, "visualization_msgs/msg/MarkerArray")):
            self._channel(topic, msgtype)
        try:
            self.server = foxglove.start_server(name="marsupial", host=host, port=port, context=self.context_fg)
        except Exception as exc:  # noqa: BLE001 - the SDK raises its own error types
            raise ValueError(f"cannot serve on {host}:{port}: {exc}") from None
        self.get_logger().info(f"Foxglove WebSocket server on ws://{host}:{self.server.port}")

        from visualization_msgs.msg import MarkerArray

        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.pub_world = self.create_publisher(MarkerArray, WORLD_TOPIC, latched)
        self.pub_scene = self.create_publisher(MarkerArray, SCENE_TOPIC, 10)
        self.pub_tf = self.pub_tf_static = None
        try:
            from tf2_msgs.msg import TFMessage
        except ImportError:
            self.get_logger().info("tf2_msgs not built (marsupial setup tf2-msgs): /tf to Foxglove only")
        else:
            self.pub_tf = self.create_publisher(TFMessage, TF, 100)
            self.pub_tf_static = self.create_publisher(TFMessage, TF_STATIC, latched)
            self.get_logger().info("publishing /tf and /tf_static on DDS")
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._world_msg = None
        self.create_timer(discovery_period, self.discover, clock=self.steady)
        self.create_timer(scene_period, self.publish_scene, clock=self.steady)
        # the world again every few seconds on the Foxglove channel, for clients that join late
        self.create_timer(3.0, self.publish_world, clock=self.steady)
        self.publish_world()
        self.discover()

    # ------------------------------------------------------------------ channels
    def _channel(self, topic: str, msgtype: str):
        import foxglove

        ch = self.channels.get(topic)
        if ch is None:
            ch = foxglove.Channel(topic, schema=ros2msg_schema(msgtype), message_encoding="cdr",
                                  context=self.context_fg,
                                  metadata={"topic_type_hash": typestore().hash_rihs01(msgtype)})
            self.channels[topic] = ch
        return ch

    def _now(self) -> int:
        return int(self.get_clock().now().nanoseconds)

    def discover(self) -> None:
        """Bridge every new topic of the graph (its first type) to a Foxglove channel."""
        own = {TF, TF_STATIC, WORLD_TOPIC, SCENE_TOPIC}
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subs or topic in self.exclude or topic in own:
                continue
            msgtype = types[0]
            infos = self.get_publishers_info_by_topic(topic)
            if not infos:
                continue
            if not known_type(msgtype):
                self.get_logger().warning(f"not bridging {topic}: type {msgtype} unknown to rosbags")
                self.subs[topic] = None
                continue
            try:
                cls = _msg_class(msgtype)
            except (ImportError, AttributeError, ValueError):
                self.get_logger().warning(f"not bridging {topic}: cannot import {msgtype}")
                self.subs[topic] = None
                continue
            best_effort = any(i.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT for i in infos)
            latched = all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
            qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1 if latched else 10,
                             reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)
            self._channel(topic, msgtype)
            self.subs[topic] = self.create_subscription(
                cls, topic, lambda raw, t=topic, m=msgtype: self.on_message(t, m, raw), qos, raw=True)
            self.get_logger().info(f"bridging {topic} [{msgtype}]")

    def on_message(self, topic: str, msgtype: str, raw: bytes) -> None:
        now = self._now()
        self.channels[topic].log(bytes(raw), log_time=now)
        if topic not in _SCENE_INPUTS and msgtype not in TfTree.INPUT_TYPES:
            return  # bridged as is; only the scene's and the tree's inputs are decoded
        try:
            msg = deserialize(raw, msgtype)
            if topic in _SCENE_INPUTS:
                self.latest[topic] = msg
            for tf_topic, tr in self.tf.update(topic, msgtype, msg):
                data = serialize_tf([tr])
                self.channels[tf_topic].log(data, log_time=now)
                pub = self.pub_tf if tf_topic == TF else self.pub_tf_static
                if pub is not None:
                    pub.publish(data)  # the same CDR bytes (rclpy publishes serialized bytes as is)
        except Exception as exc:  # noqa: BLE001 - one bad message must not stop the view
            self.get_logger().warning(f"{topic}: {exc}", throttle_duration_sec=5.0)

    # ------------------------------------------------------------------ scene
    def publish_world(self) -> None:
        if self._world_msg is None:
            self._world_msg = to_marker_array(self.world_markers, self.get_clock().now().to_msg())
            self.pub_world.publish(self._world_msg)
        self.channels[WORLD_TOPIC].log(serialize_message(self._world_msg), log_time=self._now())
        # the static transform again too, for clients that connected after it was sent
        for tf_topic, tr in list(self.tf.latest.values()):
            if tf_topic == TF_STATIC:
                self.channels[TF_STATIC].log(serialize_tf([tr]), log_time=self._now())

    def scene_markers(self) -> list[scene.Marker]:
        """The moving part of the scene from the latest messages."""
        out = [scene.ugv_marker(), scene.uav_marker()]
        chain = self.latest.get("/sim/tether")
        if chain is not None:
            m = scene.polyline_marker("tether/true", [(p.pose.position.x, p.pose.position.y, p.pose.position.z)
                                                      for p in chain.poses], chain.header.frame_id or frames.MAP,
                                      (0.9, 0.2, 0.2, 1.0), width=0.02)
            out += [m] if m else []
        est, state = self.latest.get("/uav/pose_reel"), self.latest.get("/tether/state")
        if est is not None and state is not None:
            from marsupial_core.tether import TetherStateError, decode_tether_state

            try:
                reading = decode_tether_state(list(state.name), list(state.position), list(state.effort))
                p = est.pose.pose.position
                m = scene.believed_tether((p.x, p.y, p.z), reading.length)
                out += [m] if m else []
            except TetherStateError:
                pass
        for topic, ns, color in (("/uav/path", "path/uav", (0.2, 0.5, 1.0, 1.0)),
                                 ("/ugv/path", "path/ugv", (1.0, 0.7, 0.1, 1.0))):
            path = self.latest.get(topic)
            if path is not None:
                m = scene.polyline_marker(ns, [(q.pose.position.x, q.pose.position.y, q.pose.position.z)
                                               for q in path.poses], path.header.frame_id or frames.MAP, color, 0.03)
                out += [m] if m else []
        return out

    def publish_scene(self) -> None:
        msg = to_marker_array(self.scene_markers(), self.get_clock().now().to_msg())
        self.pub_scene.publish(msg)
        self.channels[SCENE_TOPIC].log(serialize_message(msg), log_time=self._now())

    def close(self) -> None:
        """Stop the WebSocket server."""
        self.server.stop()


def main(args: list[str] | None = None) -> int:
    """Console entry point ``marsupial-viz`` (``python -m marsupial.viz.node --ros-args -p port:=8765``)."""
    return run_node(VizNode, args, prog="viz")


if __name__ == "__main__":
    sys.exit(main())
