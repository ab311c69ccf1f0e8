"""Mission recordings: rosbag2 folders with MCAP storage, written with ``rosbags``.

No rclpy here: messages arrive as CDR bytes (what DDS delivered, recorded unchanged) and the
``/tf`` messages are built and serialized with the ``rosbags`` type store (``tf2_msgs`` has no
Python wheel, but ``rosbags`` knows every Jazzy message type).

A recording is a folder ``<out>/bag/`` holding ``metadata.yaml`` and ``bag.mcap``, which
``ros2 bag info``, Foxglove, ``mcap`` and ``rosbags`` open. The writer closes a chunk and flushes
it to disk every ``flush_period`` seconds, so a recorder that is killed outright still leaves its
messages up to then on disk; :func:`recover_bag` turns such a file into a complete recording.
"""

from __future__ import annotations

import logging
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


def deserialize(data: bytes, msgtype: str) -> Any:
    """Decode CDR ``data`` of ``msgtype`` into a ``rosbags`` message object."""
    return typestore().deserialize_cdr(data, msgtype)


class BagWriter:
    """Incremental rosbag2/MCAP writer.

    Args:
        path: the bag folder to create (must not exist).
        flush_period: wall seconds between forced chunk flushes (0 = only 1 MiB chunks).
    """

    def __init__(self, path: Path | str, flush_period: float = 1.0) -> None:
        from rosbags.rosbag2 import StoragePlugin, Writer

        self.path = Path(path)
        self._writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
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
        except (McapError, EOFError, ValueError, OSError) as exc:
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
