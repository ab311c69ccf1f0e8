"""ROS 2 works in the venv: two nodes in two OS processes exchange messages over real DDS."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

from marsupial.ros_env import isolated_ros_env, release_domain

pytestmark = pytest.mark.ros

TALKER = textwrap.dedent("""
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from std_msgs.msg import String
    rclpy.init()
    node = rclpy.create_node("smoke_talker")
    pub = node.create_publisher(String, "smoke", 10)
    count = 0
    def tick():
        global count
        count += 1
        pub.publish(String(data=f"hello {count}"))
    node.create_timer(0.05, tick)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
""")

LISTENER = textwrap.dedent("""
    import sys, time
    import rclpy
    from std_msgs.msg import String
    rclpy.init()
    node = rclpy.create_node("smoke_listener")
    got = []
    node.create_subscription(String, "smoke", lambda m: got.append(m.data), 10)
    deadline = time.monotonic() + 30.0
    while len(got) < 5 and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    print("\\n".join(got))
    node.destroy_node()
    rclpy.try_shutdown()
    sys.exit(0 if len(got) >= 5 else 1)
""")


def test_two_processes_exchange_messages(ros_env: dict[str, str]) -> None:
    talker = subprocess.Popen([sys.executable, "-c", TALKER], env=ros_env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        listener = subprocess.run([sys.executable, "-c", LISTENER], env=ros_env,
                                  capture_output=True, text=True, timeout=60)
    finally:
        talker.terminate()
        try:
            talker.wait(timeout=10)
        except subprocess.TimeoutExpired:
            talker.kill()
            talker.wait()
    assert listener.returncode == 0, listener.stderr
    lines = listener.stdout.split()
    assert lines.count("hello") >= 5


def test_domains_are_isolated(ros_env: dict[str, str]) -> None:
    """A talker on another domain is not heard."""
    other = isolated_ros_env()
    talker = subprocess.Popen([sys.executable, "-c", TALKER], env=other,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        listener = subprocess.run(
            [sys.executable, "-c", LISTENER.replace("30.0", "3.0")], env=ros_env,
            capture_output=True, text=True, timeout=60)
    finally:
        talker.terminate()
        talker.wait(timeout=10)
        release_domain(other["ROS_DOMAIN_ID"])
    assert listener.returncode == 1
