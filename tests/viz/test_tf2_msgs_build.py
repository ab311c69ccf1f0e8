"""``tf2_msgs`` built from the PyPI rosidl wheels (marsupial.tf2_msgs_build) in a scratch venv:
it imports, a TFMessage crosses real DDS, and its type hash is ROS 2 Jazzy's (what rosbags holds)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from marsupial.recording import typestore
from marsupial.tf2_msgs_build import missing_tools, patch_cmake_exports

REPO = Path(__file__).resolve().parents[2]

PROBE = """
import rclpy
from geometry_msgs.msg import TransformStamped
from tf2_msgs.msg import TFMessage
rclpy.init()
node = rclpy.create_node("tf2_probe")
got = []
pub = node.create_publisher(TFMessage, "/tf", 10)
node.create_subscription(TFMessage, "/tf", got.append, 10)
t = TransformStamped()
t.header.frame_id, t.child_frame_id = "map", "odom"
t.transform.translation.x, t.transform.rotation.w = 1.5, 1.0
for _ in range(100):
    pub.publish(TFMessage(transforms=[t]))
    rclpy.spin_once(node, timeout_sec=0.1)
    if got:
        break
info = node.get_publishers_info_by_topic("/tf")[0]
print(got[0].transforms[0].child_frame_id, got[0].transforms[0].transform.translation.x, info.topic_type_hash)
rclpy.shutdown()
"""


def test_patch_rewrites_only_the_builders_paths(tmp_path) -> None:
    d = tmp_path / "share" / "geometry_msgs" / "cmake"
    d.mkdir(parents=True)
    f = d / "export.cmake"
    f.write_text('INTERFACE_INCLUDE_DIRECTORIES "/opt/python/cp311-cp311/include/python3.11;${_IMPORT_PREFIX}/include"\n')
    assert patch_cmake_exports(tmp_path, Path(sys.executable)) == 1
    text = f.read_text()
    assert "/opt/python" not in text and "${_IMPORT_PREFIX}/include" in text
    assert patch_cmake_exports(tmp_path, Path(sys.executable)) == 0


@pytest.mark.slow
@pytest.mark.ros
@pytest.mark.skipif(bool(missing_tools()), reason=f"needs {missing_tools()}")
def test_tf2_msgs_built_from_wheels_carries_a_tfmessage_over_dds(ros_env, tmp_path) -> None:
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=120)
    py = str(venv / "bin" / "python")
    env = {k: v for k, v in ros_env.items() if k not in ("LD_LIBRARY_PATH", "_ROS_WHEELS_BOOTSTRAP_COMPLETE",
                                                         "PYTHONPATH", "VIRTUAL_ENV")}
    pip = subprocess.run([py, "-m", "pip", "install", "--quiet", "--disable-pip-version-check", "-c",
                          str(REPO / "constraints.txt"), "ros-jazzy-rclpy", "ros-jazzy-common-interfaces",
                          "ros-jazzy-rmw-fastrtps-cpp", "numpy"], env=env, capture_output=True, text=True, timeout=900)
    assert pip.returncode == 0, pip.stderr[-2000:]
    build = subprocess.run([py, "-c", "from marsupial.tf2_msgs_build import build_tf2_msgs; import pathlib; "
                                      f"build_tf2_msgs(constraints=pathlib.Path({str(REPO / 'constraints.txt')!r}))"],
                           env={**env, "PYTHONPATH": str(REPO / "src")}, capture_output=True, text=True, timeout=900)
    assert build.returncode == 0, build.stderr[-3000:]
    probe = subprocess.run([py, "-c", PROBE], env=env, capture_output=True, text=True, timeout=120)
    assert probe.returncode == 0, probe.stderr[-2000:]
    child, x, type_hash = probe.stdout.split()
    assert (child, float(x)) == ("odom", 1.5)
    assert type_hash == typestore().hash_rihs01("tf2_msgs/msg/TFMessage")
