"""marsupial_ros on its own (what `colcon test` runs for that package): the message adapters and
diagnostics build real rclpy messages from the core's types, without rclpy.init()."""

from __future__ import annotations

import math

import numpy as np

from marsupial_core.tether import TetherReading
from marsupial_ros import diagnostics, messages


def test_tether_state_round_trip_through_a_joint_state() -> None:
    from builtin_interfaces.msg import Time

    reading = TetherReading(length=2.5, elevation=0.4, azimuth=-0.2, tension=1.25)
    msg = messages.tether_state_msg(reading, Time(sec=3, nanosec=5))
    assert msg.header.frame_id == "reel" and msg.header.stamp.sec == 3
    back = messages.tether_reading_of(msg)
    assert back.as_tuple() == reading.as_tuple()

    no_tension = messages.tether_reading_of(messages.tether_state_msg(TetherReading(1.0, 0.1, 0.2), Time()))
    assert math.isnan(no_tension.tension)


def test_pose_stamped_and_back() -> None:
    from builtin_interfaces.msg import Time

    msg = messages.pose_stamped((1.0, -2.0, 0.5), "odom", Time(), orientation=(0.0, 0.0, 1.0, 0.0))
    np.testing.assert_array_equal(messages.xyz_of(msg.pose.position), [1.0, -2.0, 0.5])
    np.testing.assert_array_equal(messages.xyzw_of(msg.pose.orientation), [0.0, 0.0, 1.0, 0.0])


def test_diagnostics_carry_level_and_values() -> None:
    from builtin_interfaces.msg import Time

    st = diagnostics.status("node: part", diagnostics.WARN, "something", {"count": 3}, hardware_id="hw")
    arr = diagnostics.diagnostic_array(Time(sec=1), st)
    assert diagnostics.level_of(arr.status[0]) == diagnostics.WARN
    assert {kv.key: kv.value for kv in arr.status[0].values} == {"count": "3"}
