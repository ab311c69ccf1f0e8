"""Mission recordings: rosbag2 folders with MCAP storage, written with ``rosbags``.

No rclpy here: messages arrive as CDR bytes (what DDS delivered, recorded unchanged) and the
``/tf`` messages are built and serialized with the ``rosbags`` type store (``tf2_msgs`` has no
Python wheel, but ``rosbags`` knows every Jazzy message type).

A recording is a folder ``<out>/bag/`` holding ``metadata.yaml`` and ``bag.mcap``, which
``ros2 bag info``, Foxglove, ``mcap`` and ``rosbags`` open. As rosbag2 (Jazzy) writes them: every
channel carries ``offered_qos_profiles`` and ``topic_type_hash`` (the type's RIHS01 hash, also
``type_description_hash`` in ``metadata.yaml``), chunks are zstd-compressed (MCAP chunk
compression: rosbag2's ``storage`` compression mode, transparent to every reader). The world can
be recorded as a ``visualization_msgs/MarkerArray`` on ``/viz/world`` (:meth:`BagWriter.add_world`;
the same markers as the live view's), its name and file in ``custom_data``.

Log times are the node clock's (sim time in a mission, so they start near 0 and tools show 1970):
they equal the header stamps and ``/clock``, which the offline evaluation and Foxglove's
transform lookups pair with; shifting only the log times onto the epoch would break that pairing
and shifting the stamps too would make the recording disagree with what ran on DDS. The writer closes a chunk and flushes
it to disk every ``flush_period`` seconds, so a recorder that is killed outright still leaves its
messages up to then on disk; :func:`recover_bag` turns such a file into a complete recording.
"""

from __future__ import annotations

import logging
import struct
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

log = logging.getLogger(__name__)

_TYPESTORE = None


def typestore():
    """The ``rosbags`` type store of ROS 2 Jazzy (created once)."""
    global _TYPESTORE
    if _TYPESTORE is None:
        from rosbags.typesys import Stores, get_typestore

        _TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
    return _TYPESTORE


def known_type(msgtype: str) -> bool:
    """Whether ``msgtype`` (``pkg/msg/Name``) can be recorded (is in the Jazzy type store)."""
    return msgtype in typestore().types


@dataclass(frozen=True)
class Transform:
    """One ``geometry_msgs/TransformStamped``: ``parent`` -> ``child`` at ``stamp_ns``.

    ``translation`` [m] (3,), ``rotation`` quaternion xyzw (4,).
    """

    parent: str
    child: str
    stamp_ns: int
    translation: tuple[float, float, float]
    rotation: tuple[float, float, float, float]


def serialize_tf(transforms: list[Transform]) -> bytes:
    """CDR bytes of a ``tf2_msgs/msg/TFMessage`` holding ``transforms``."""
    ts = typestore()
    tf_msg = ts.types["tf2_msgs/msg/TFMessage"]
    stamped = ts.types["geometry_msgs/msg/TransformStamped"]
    header = ts.types["std_msgs/msg/Header"]
    time_t = ts.types["builtin_interfaces/msg/Time"]
    tfm = ts.types["geometry_msgs/msg/Transform"]
    vec = ts.types["geometry_msgs/msg/Vector3"]
    quat = ts.types["geometry_msgs/msg/Quaternion"]
    items = []
    for tr in transforms:
        sec, nsec = divmod(int(tr.stamp_ns), 1_000_000_000)
        items.append(stamped(
            header=header(stamp=time_t(sec=sec, nanosec=nsec), frame_id=tr.parent),
            child_frame_id=tr.child,
            transform=tfm(translation=vec(x=float(tr.translation[0]), y=float(tr.translation[1]),
                                          z=float(tr.translation[2])),
                          rotation=quat(x=float(tr.rotation[0]), y=float(tr.rotation[1]),
                                        z=float(tr.rotation[2]), w=float(tr.rotation[3]))),
        ))
    return bytes(ts.serialize_cdr(tf_msg(transforms=items), "tf2_msgs/msg/TFMessage"))


def serialize_markers(markers: list, stamp_ns: int) -> bytes:
    """CDR bytes of a ``visualization_msgs/msg/MarkerArray`` of :class:`marsupial.viz.scene.Marker`
    (every marker stamped ``stamp_ns``), built with the ``rosbags`` type store (no rclpy)."""
    ts = typestore()
    T = ts.types
    sec, nsec = divmod(int(stamp_ns), 1_000_000_000)
    zero = T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0)
    items = []
    for m in markers:
        items.append(T["visualization_msgs/msg/Marker"](
            header=T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec),
                                            frame_id=m.frame_id),
            ns=m.ns, id=int(m.id), type=int(m.kind), action=0,
            pose=T["geometry_msgs/msg/Pose"](
                position=T["geometry_msgs/msg/Point"](x=m.position[0], y=m.position[1], z=m.position[2]),
                orientation=T["geometry_msgs/msg/Quaternion"](x=m.orientation[0], y=m.orientation[1],
                                                              z=m.orientation[2], w=m.orientation[3])),
            scale=T["geometry_msgs/msg/Vector3"](x=m.scale[0], y=m.scale[1], z=m.scale[2]),
            color=T["std_msgs/msg/ColorRGBA"](r=m.color[0], g=m.color[1], b=m.color[2], a=m.color[3]),
            lifetime=zero, frame_locked=True,
            points=[T["geometry_msgs/msg/Point"](x=p[0], y=p[1], z=p[2]) for p in m.points],
            colors=[], texture_resource="",
            texture=T["sensor_msgs/msg/CompressedImage"](
                header=T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=0, nanosec=0),
                                                frame_id=""), format="", data=np.zeros(0, dtype=np.uint8)),
            uv_coordinates=[], text=m.text, mesh_resource="",
            mesh_file=T["visualization_msgs/msg/MeshFile"](filename="", data=np.zeros(0, dtype=np.uint8)),
            mesh_use_embedded_materials=False))
    msg = T["visualization_msgs/msg/MarkerArray"](markers=items)
    return bytes(ts.serialize_cdr(msg, "visualization_msgs/msg/MarkerArray"))


def deserialize(data: bytes, msgtype: str) -> Any:
    """Decode CDR ``data`` of ``msgtype`` into a ``rosbags`` message object."""
    return typestore().deserialize_cdr(data, msgtype)


def _writer_class():
    """``rosbags``' rosbag2 writer whose MCAP channels also carry ``topic_type_hash`` (rosbag2 does)."""
    from io import BytesIO

    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.rosbag2 import storage_mcap

    class _McapWriter(storage_mcap.McapWriter):
        def add_connection(self, connection, offered_qos_profiles: str) -> None:
            metadata = BytesIO()
            for key, value in (("offered_qos_profiles", offered_qos_profiles),
                               ("topic_type_hash", connection.digest)):
                storage_mcap.write_string(metadata, key)
                storage_mcap.write_string(metadata, value)
            self.channels.append(storage_mcap.Channel(connection.id, connection.msgtype, connection.topic,
                                                      connection.ext.serialization_format, metadata.getvalue()))
            self.channel_stats[connection.id] = 0
            storage_mcap.write_channel(self.chunk.bio, self.channels[-1], self.schemas)

    class _Writer(Writer):
        STORAGE_PLUGINS = {**Writer.STORAGE_PLUGINS, StoragePlugin.MCAP: _McapWriter}

    return _Writer


class BagWriter:
    """Incremental rosbag2/MCAP writer (zstd chunks, ``topic_type_hash`` per channel).

    Args:
        path: the bag folder to create (must not exist).
        flush_period: wall seconds between forced chunk flushes (0 = only 1 MiB chunks).
        compress: zstd-compress the chunks (rosbag2's storage compression).
    """

    def __init__(self, path: Path | str, flush_period: float = 1.0, compress: bool = True) -> None:
        from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin

        self.path = Path(path)
        self._writer = _writer_class()(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        if compress:
            self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        self._writer.open()
        self._connections: dict[str, Any] = {}
        self.counts: dict[str, int] = {}
        self.flush_period = flush_period
        self._last_flush = time.monotonic()
        self.closed = False

    def add_topic(self, topic: str, msgtype: str, *, reliable: bool = True,
                  transient_local: bool = False) -> bool:
        """Register ``topic``; False (and a warning) when its type is not in the type store."""
        if topic in self._connections:
            return True
        if not known_type(msgtype):
            log.warning("not recording %s: type %s unknown to rosbags", topic, msgtype)
            return False
        from rosbags.interfaces import (
            Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime)

        never = QosTime(9223372036, 854775807)
        qos = Qos(QosHistory.KEEP_LAST, 10 if not transient_local else 1,
                  QosReliability.RELIABLE if reliable else QosReliability.BEST_EFFORT,
                  QosDurability.TRANSIENT_LOCAL if transient_local else QosDurability.VOLATILE,
                  never, never, QosLiveliness.AUTOMATIC, never, False)
        try:
            conn = self._writer.add_connection(topic, msgtype, typestore=typestore(),
                                               offered_qos_profiles=[qos])
        except Exception as exc:  # noqa: BLE001 - a QoS dump quirk must not lose the topic
            log.warning("recording %s without its QoS profile in the bag metadata: %s", topic, exc)
            conn = self._writer.add_connection(topic, msgtype, typestore=typestore())
        self._connections[topic] = conn
        self.counts[topic] = 0
        return True

    def write(self, topic: str, stamp_ns: int, data: bytes) -> None:
        """Append one serialized message (``stamp_ns``: log time [ns])."""
        conn = self._connections.get(topic)
        if conn is None or self.closed:
            return
        self._writer.write(conn, max(0, int(stamp_ns)), data)
        self.counts[topic] += 1
        if self.flush_period > 0 and time.monotonic() - self._last_flush >= self.flush_period:
            self.flush()

    def flush(self) -> None:
        """Close the pending chunk and push it to disk (survives a later crash of this process)."""
        self._last_flush = time.monotonic()
        storage = getattr(self._writer, "storage", None)
        if storage is None:
            return
        chunk = getattr(storage, "chunk", None)
        if chunk is not None and chunk.bio.tell() and hasattr(storage, "close_chunk"):
            storage.close_chunk()
        bio = getattr(storage, "bio", None)
        if bio is not None:
            bio.flush()

    def add_world(self, world: Any, stamp_ns: int = 0, topic: str = "/viz/world") -> bool:
        """Record ``world`` (a :class:`marsupial_core.world.World`) as one latched
        ``visualization_msgs/MarkerArray`` on ``topic`` (:func:`marsupial.viz.scene.world_markers`),
        its name and source file in ``custom_data`` (``marsupial.world``, ``marsupial.world_source``)."""
        from marsupial.viz.scene import world_markers

        if not self.add_topic(topic, "visualization_msgs/msg/MarkerArray", transient_local=True):
            return False
        self.write(topic, stamp_ns, serialize_markers(world_markers(world), stamp_ns))
        self.set_custom_data("marsupial.world", str(world.name))
        self.set_custom_data("marsupial.world_source", str(world.source))
        return True

    def set_custom_data(self, key: str, value: str) -> None:
        """Store a string in ``metadata.yaml`` ``custom_data``."""
        self._writer.set_custom_data(key, value)

    def close(self) -> None:
        """Write the MCAP summary and ``metadata.yaml``. Idempotent."""
        if not self.closed:
            self.closed = True
            self._writer.close()


def bag_path(out_dir: Path | str) -> Path:
    """The bag folder inside a mission output folder."""
    return Path(out_dir) / "bag"


def read_messages(path: Path | str, topics: list[str] | None = None) -> Iterator[tuple[str, str, int, Any]]:
    """Yield ``(topic, msgtype, log_time_ns, message)`` from a rosbag2 folder, in time order."""
    from rosbags.rosbag2 import Reader

    with Reader(Path(path)) as reader:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        for conn, timestamp, raw in reader.messages(connections=conns):
            yield conn.topic, conn.msgtype, timestamp, deserialize(raw, conn.msgtype)


def topic_counts(path: Path | str) -> dict[str, int]:
    """``{topic: message count}`` of a rosbag2 folder (from its index)."""
    from rosbags.rosbag2 import Reader

    with Reader(Path(path)) as reader:
        counts: dict[str, int] = {}
        for c in reader.connections:
            counts[c.topic] = counts.get(c.topic, 0) + c.msgcount
        return counts


def recover_bag(path: Path | str) -> Path:
    """Rebuild a complete recording from a bag folder whose writer died before closing it.

    Reads every complete record of the truncated ``.mcap`` (``mcap``'s stream reader) and writes
    them into ``<path>.recovered`` with a summary and ``metadata.yaml``. Returns the new folder.
    """
    from mcap.exceptions import McapError
    from mcap.stream_reader import StreamReader
    from mcap.records import Channel, Chunk, Message, Schema

    path = Path(path)
    mcaps = sorted(path.glob("*.mcap"))
    if not mcaps:
        raise FileNotFoundError(f"{path}: no .mcap file")
    out = path.with_name(path.name + ".recovered")
    writer = BagWriter(out, flush_period=0)
    schemas: dict[int, str] = {}
    channels: dict[int, tuple[str, str]] = {}
    with mcaps[0].open("rb") as f:
        reader = StreamReader(f, skip_magic=False, emit_chunks=False)
        try:
            for record in reader.records:
                if isinstance(record, Schema):
                    schemas[record.id] = record.name
                elif isinstance(record, Channel):
                    msgtype = schemas.get(record.schema_id, "")
                    channels[record.id] = (record.topic, msgtype)
                    writer.add_topic(record.topic, msgtype)
                elif isinstance(record, Message) and record.channel_id in channels:
                    writer.write(channels[record.channel_id][0], record.log_time, record.data)
                elif isinstance(record, Chunk):  # pragma: no cover - emit_chunks=False
                    pass
        except (McapError, EOFError, ValueError, OSError, struct.error) as exc:  # a record cut short
            log.info("%s: stopped at a truncated record (%s)", mcaps[0], exc)
    writer.close()
    return out


def np_quat(q: Any) -> np.ndarray:
    """xyzw array of a message quaternion."""
    return np.array([q.x, q.y, q.z, q.w], dtype=float)


def np_vec(v: Any) -> np.ndarray:
    """Array of a message point/vector."""
    return np.array([v.x, v.y, v.z], dtype=float)


def stamp_ns(header: Any) -> int:
    """Header stamp in nanoseconds."""
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)
