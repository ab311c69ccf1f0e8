"""Recordings as rosbag2 (Jazzy) writes them: topic_type_hash per channel, zstd chunks, the world
as a MarkerArray; opened with the mcap reader (and its ROS 2 decoder) and with rosbags."""

from __future__ import annotations

import yaml

from marsupial.recording import (BagWriter, Transform, read_messages, recover_bag, serialize_tf, topic_counts,
                                 typestore)
from marsupial_core.world import load_world


def _pose_cdr(sec: int) -> bytes:
    ts = typestore()
    T = ts.types
    msg = T["geometry_msgs/msg/PoseStamped"](
        header=T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=0), frame_id="map"),
        pose=T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=1.0, y=2.0, z=float(sec)),
                                         orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)))
    return bytes(ts.serialize_cdr(msg, "geometry_msgs/msg/PoseStamped"))


def _write(path, flush_period: float = 0.0) -> None:
    w = BagWriter(path, flush_period=flush_period)
    assert w.add_world(load_world("cluttered"))
    w.add_topic("/sim/ground_truth/uav", "geometry_msgs/msg/PoseStamped", reliable=False)
    w.add_topic("/tf", "tf2_msgs/msg/TFMessage")
    for i in range(50):
        w.write("/sim/ground_truth/uav", i * 100_000_000, _pose_cdr(i))
        w.write("/tf", i * 100_000_000, serialize_tf([Transform("map", "odom", i * 100_000_000, (0, 0, 0), (0, 0, 0, 1))]))
        if i % 10 == 9:
            w.flush()
    w.close()


def test_channels_carry_rihs01_hashes_and_chunks_are_zstd(tmp_path) -> None:
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    bag = tmp_path / "bag"
    _write(bag)
    ts = typestore()
    with open(next(bag.glob("*.mcap")), "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        channels = {c.topic: c for c in summary.channels.values()}
        for topic, msgtype in (("/sim/ground_truth/uav", "geometry_msgs/msg/PoseStamped"),
                               ("/tf", "tf2_msgs/msg/TFMessage"), ("/viz/world", "visualization_msgs/msg/MarkerArray")):
            meta = channels[topic].metadata
            assert meta["topic_type_hash"] == ts.hash_rihs01(msgtype) and meta["topic_type_hash"].startswith("RIHS01_")
            assert "offered_qos_profiles" in meta
        assert summary.chunk_indexes and {c.compression for c in summary.chunk_indexes} == {"zstd"}
        assert all(c.compressed_size < c.uncompressed_size for c in summary.chunk_indexes)
        decoded = {}
        for _, channel, _, msg in reader.iter_decoded_messages():
            decoded.setdefault(channel.topic, []).append(msg)
    assert len(decoded["/sim/ground_truth/uav"]) == 50 and decoded["/sim/ground_truth/uav"][7].pose.position.z == 7.0
    world = load_world("cluttered")
    (markers,) = decoded["/viz/world"]
    assert len(markers.markers) == len(world.obstacles) + 2  # + floor and bounds
    assert {m.text for m in markers.markers} >= {o.name for o in world.obstacles}

    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    hashes = {t["topic_metadata"]["name"]: t["topic_metadata"]["type_description_hash"]
              for t in meta["topics_with_message_count"]}
    assert hashes["/tf"] == ts.hash_rihs01("tf2_msgs/msg/TFMessage")
    assert meta["custom_data"]["marsupial.world"] == "cluttered"
    # rosbags reads it back too
    assert topic_counts(bag) == {"/viz/world": 1, "/sim/ground_truth/uav": 50, "/tf": 50}
    (_, msgtype, _, wmsg), = list(read_messages(bag, ["/viz/world"]))
    assert msgtype == "visualization_msgs/msg/MarkerArray" and wmsg.markers[0].header.frame_id == "map"


def test_a_truncated_compressed_recording_is_recovered(tmp_path) -> None:
    bag = tmp_path / "bag"
    _write(bag)
    from mcap.reader import make_reader

    mcap = next(bag.glob("*.mcap"))
    with open(mcap, "rb") as f:
        last = max(c.chunk_start_offset for c in make_reader(f).get_summary().chunk_indexes)
    data = mcap.read_bytes()
    mcap.write_bytes(data[: last + 20])  # cut inside the last chunk: it and the summary are gone
    (bag / "metadata.yaml").unlink()
    fixed = recover_bag(bag)
    counts = topic_counts(fixed)
    assert 30 <= counts["/sim/ground_truth/uav"] < 50 and counts["/viz/world"] == 1
