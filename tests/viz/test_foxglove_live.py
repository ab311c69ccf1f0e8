"""The live view during a real mission: a real WebSocket client (``websockets``, subprotocol
``foxglove.sdk.v1``) subscribes to the viz node's channels while ``marsupial mission run short_hover``
runs on the same private ROS domain, and receives poses, the transform tree and the scene.

The viz node is started alone (``python -m marsupial.viz.node``), as a team would run it next to
its system; the mission's recorder records the node's ``/viz/*`` MarkerArray topics too.
"""

from __future__ import annotations

import asyncio
import json
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import time
from collections import defaultdict
from pathlib import Path

import pytest

from marsupial.recording import bag_path, deserialize, read_messages, topic_counts

pytestmark = [pytest.mark.ros, pytest.mark.slow]

WANT = ("/tf", "/tf_static", "/uav/pose", "/uav/pose_reel", "/viz/scene", "/viz/world", "/tether/state")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_port(port: int, proc: subprocess.Popen, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, f"viz node exited with {proc.returncode}"
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.5):
                return
        except OSError:
            time.sleep(0.1)
    raise AssertionError(f"viz node never listened on {port}")


async def _client(port: int, timeout: float, mission: subprocess.Popen) -> tuple[dict, dict]:
    """Subscribe to WANT as they are advertised; collect decoded messages until everything came."""
    import websockets

    channels: dict[int, dict] = {}
    subs: dict[int, dict] = {}
    got: dict[str, list] = defaultdict(list)
    deadline = time.monotonic() + timeout
    async with websockets.connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"],
                                  max_size=None) as ws:
        assert ws.subprotocol == "foxglove.sdk.v1"
        while time.monotonic() < deadline:
            try:
                frame = await asyncio.wait_for(ws.recv(), timeout=1.0)
            except TimeoutError:
                continue
            if mission.poll() is not None:  # the run is over: what came, came
                break
            if isinstance(frame, str):
                op = json.loads(frame)
                refused = _refused_channel(op)
                if op["op"] == "advertise" or refused in channels:
                    new = []
                    for ch in op["channels"] if op["op"] == "advertise" else [channels[refused]]:
                        channels[ch["id"]] = ch
                        if ch["topic"] in WANT:
                            sid = len(subs) + 1
                            subs[sid] = ch
                            new.append({"id": sid, "channelId": ch["id"]})
                    if new:
                        if refused is not None:
                            await asyncio.sleep(0.05)
                        await ws.send(json.dumps({"op": "subscribe", "subscriptions": new}))
                continue
            assert frame[0] == 0x01, f"unexpected binary opcode {frame[0]}"
            sid, log_time = struct.unpack_from("<IQ", frame, 1)
            ch = subs[sid]
            got[ch["topic"]].append((log_time, deserialize(bytes(frame[13:]), ch["schemaName"])))
            if _complete(got):
                break
    return got, {ch["topic"]: ch for ch in channels.values()}


def _refused_channel(op: dict) -> int | None:
    """The channel id of a refused subscription, else None.

    foxglove-sdk (0.30.3 and its main branch of August 2026, ``ConnectedClient::advertise_channels``)
    sends a new channel's advertisement to a client *before* it records the channel for that
    client, so a client that subscribes at once can be refused with "Unknown channel ID: N". A
    client that subscribes again a moment later gets the channel; this one does, as the viz
    docs tell users to (reconnect, in the Foxglove app).
    """
    if op.get("op") != "status":
        return None
    m = re.search(r"Unknown channel ID: (\d+)", op.get("message", ""))
    return int(m.group(1)) if m else None


def _frames(got: dict, topic: str) -> set[tuple[str, str]]:
    return {(t.header.frame_id, t.child_frame_id) for _, m in got.get(topic, []) for t in m.transforms}


def _complete(got: dict) -> bool:
    tree = _frames(got, "/tf") | _frames(got, "/tf_static")
    return ({("map", "odom"), ("odom", "base_link"), ("base_link", "reel"), ("reel", "uav")} <= tree
            and len(got.get("/uav/pose", [])) >= 20 and bool(got.get("/viz/world"))
            and any(any(mk.ns == "tether/believed" for mk in m.markers) for _, m in got.get("/viz/scene", [])))


def test_foxglove_client_receives_poses_transforms_and_scene_during_a_mission(ros_env, tmp_path: Path) -> None:
    port = _free_port()
    viz = subprocess.Popen([sys.executable, "-m", "marsupial.viz.node", "--ros-args", "-p", f"port:={port}",
                            "-p", "world:=studio", "-p", "use_sim_time:=true"],
                           env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True)
    out = tmp_path / "run"
    mission = None
    try:
        _wait_port(port, viz, 60.0)
        mission = subprocess.Popen([sys.executable, "-m", "marsupial.cli", "mission", "run", "short_hover",
                                    "--out", str(out), "--speed", "2", "--no-progress",
                                    "--domain-id", ros_env["ROS_DOMAIN_ID"]],
                                   env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        got, channels = asyncio.run(_client(port, 200.0, mission))
        if not _complete(got):
            os.killpg(viz.pid, signal.SIGINT)
            viz_log = viz.communicate(timeout=20)[0].decode()[-4000:]
            raise AssertionError((mission.poll(), sorted((k, len(v)) for k, v in got.items()),
                                  _frames(got, "/tf") | _frames(got, "/tf_static"),
                                  {mk.ns for _, m in got.get("/viz/scene", []) for mk in m.markers},
                                  sorted(channels), viz_log))
        assert mission.wait(timeout=200) == 0, mission.stdout.read().decode()[-3000:]
    finally:
        if mission is not None and mission.poll() is None:
            mission.send_signal(signal.SIGINT)
            mission.wait(timeout=60)
        os.killpg(viz.pid, signal.SIGINT)
        try:
            viz.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(viz.pid, signal.SIGKILL)
            viz.wait(timeout=5)

    # every channel carries its ros2msg schema with the dependencies, cdr messages
    pose = channels["/uav/pose"]
    assert (pose["encoding"], pose["schemaName"], pose["schemaEncoding"]) == (
        "cdr", "geometry_msgs/msg/PoseWithCovarianceStamped", "ros2msg")
    assert "MSG: geometry_msgs/Pose" in pose["schema"]
    assert {"/tether/state", "/uav/imu", "/ugv/odom", "/clock", "/sim/tether"} <= set(channels)

    # the poses are the localizer's, in odom, on sim time
    stamps = [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for _, m in got["/uav/pose"]]
    assert all(m.header.frame_id == "odom" for _, m in got["/uav/pose"]) and stamps == sorted(stamps)
    # the believed tether ends where the localizer puts the UAV (in reel)
    estimates = [(m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z)
                 for _, m in got["/uav/pose_reel"]]
    ends = [(mk.points[-1].x, mk.points[-1].y, mk.points[-1].z) for _, m in got["/viz/scene"]
            for mk in m.markers if mk.ns == "tether/believed"]
    assert any(max(abs(a - b) for a, b in zip(end, est)) < 1e-9 for end in ends for est in estimates)
    assert all(mk.header.frame_id == "reel" for _, m in got["/viz/scene"] for mk in m.markers
               if mk.ns == "tether/believed")
    world = got["/viz/world"][-1][1]
    assert {mk.ns for mk in world.markers} == {"world/floor", "world/bounds"}  # the studio: no obstacles

    # the recording holds the scene too (the viz node publishes it on DDS)
    counts = topic_counts(bag_path(out))
    assert counts.get("/viz/world", 0) >= 1 and counts.get("/viz/scene", 0) > 10, counts
    (_, msgtype, _, recorded), *_ = read_messages(bag_path(out), ["/viz/world"])
    assert msgtype == "visualization_msgs/msg/MarkerArray" and len(recorded.markers) == len(world.markers)


def _tf2_msgs_built() -> bool:
    try:
        import tf2_msgs.msg  # noqa: F401
    except ImportError:
        return False
    return True


@pytest.mark.skipif(not _tf2_msgs_built(), reason="tf2_msgs not built (marsupial setup tf2-msgs)")
def test_viz_node_publishes_the_transform_tree_on_dds_once_tf2_msgs_is_built(ros_env) -> None:
    """Scripted odometry, carrier truth and reel mount in; /tf and /tf_static out on DDS, as a
    default (reliable) tf2 listener subscribes."""
    import rclpy
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from tf2_msgs.msg import TFMessage

    port = _free_port()
    viz = subprocess.Popen([sys.executable, "-m", "marsupial.viz.node", "--ros-args", "-p", f"port:={port}",
                            "-p", "discovery_period:=0.2"], env=ros_env, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, start_new_session=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("tf_probe", context=context)
        ex = SingleThreadedExecutor(context=context)
        ex.add_node(node)
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        pub_odom = node.create_publisher(Odometry, "/ugv/odom", 10)
        pub_gt = node.create_publisher(PoseStamped, "/sim/ground_truth/ugv", 10)
        pub_mount = node.create_publisher(PoseStamped, "/ugv/reel_mount", latched)
        got: dict[tuple[str, str], object] = {}

        def on_tf(msg) -> None:
            for t in msg.transforms:
                got[(t.header.frame_id, t.child_frame_id)] = t

        node.create_subscription(TFMessage, "/tf", on_tf, 100)
        node.create_subscription(TFMessage, "/tf_static", on_tf, latched)
        mount = PoseStamped()
        mount.header.frame_id, mount.pose.position.z, mount.pose.orientation.w = "base_link", 0.45, 1.0
        pub_mount.publish(mount)
        deadline = time.monotonic() + 60.0
        k = 0
        while time.monotonic() < deadline and not {("map", "odom"), ("odom", "base_link"), ("base_link", "reel")} <= set(got):
            assert viz.poll() is None, viz.stdout.read().decode()[-2000:]
            k += 1
            odom = Odometry()
            odom.header.frame_id, odom.child_frame_id = "odom", "base_link"
            odom.header.stamp.sec = k
            odom.pose.pose.position.x, odom.pose.pose.orientation.w = 1.0, 1.0
            gt = PoseStamped()
            gt.header.frame_id, gt.header.stamp.sec = "map", k
            gt.pose.position.x, gt.pose.position.y, gt.pose.orientation.w = 3.0, 1.0, 1.0
            pub_odom.publish(odom)
            pub_gt.publish(gt)
            ex.spin_once(timeout_sec=0.1)
        assert {("map", "odom"), ("odom", "base_link"), ("base_link", "reel")} <= set(got), sorted(got)
        map_odom = got[("map", "odom")].transform.translation
        assert (map_odom.x, map_odom.y) == pytest.approx((2.0, 1.0))
        assert got[("base_link", "reel")].transform.translation.z == pytest.approx(0.45)
        ex.shutdown()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
        os.killpg(viz.pid, signal.SIGINT)
        try:
            viz.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(viz.pid, signal.SIGKILL)
            viz.wait(timeout=5)
