"""Pure parts of the mission tools (no ROS): frames, waypoint follower, error statistics, start state."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marsupial_core import transforms as tf
from marsupial.evaluation import error_stats
from marsupial.mission_executor import follow_waypoint
from marsupial.launcher import initial_uav_state, node_commands, RunOptions
from marsupial.mission import load_mission


def test_compose_and_invert_round_trip() -> None:
    t, q = np.array([1.0, 2.0, 0.5]), tf.quat_from_rpy(0.1, -0.2, 1.3)
    ti, qi = tf.invert(t, q)
    t2, q2 = tf.compose(t, q, ti, qi)
    np.testing.assert_allclose(t2, 0.0, atol=1e-12)
    assert abs(abs(q2[3]) - 1.0) < 1e-12
    p = np.array([0.3, -0.4, 2.0])
    np.testing.assert_allclose(tf.transform_point(ti, qi, tf.transform_point(t, q, p)), p, atol=1e-12)
    assert tf.yaw_of(tf.quat_from_rpy(0, 0, 2.5)) == pytest.approx(2.5)


def test_follow_waypoint_turns_then_drives_and_stops() -> None:
    v, w, done = follow_waypoint(0, 0, 0, (1.0, 0.0), 0.2, 0.8)
    assert v == pytest.approx(0.2) and w == pytest.approx(0.0) and not done
    v, w, done = follow_waypoint(0, 0, 0, (0.0, 1.0), 0.2, 0.8)   # goal to the left: turn in place
    assert v == 0.0 and w == pytest.approx(0.8)
    assert follow_waypoint(1.0, 0.0, 0.0, (1.01, 0.0), 0.2, 0.8)[2]


def test_error_stats() -> None:
    s = error_stats(np.array([0.1, 0.2, np.nan, 0.3]), valid_fraction=0.75, nees=np.array([2.0, 4.0]))
    assert s["n"] == 3 and s["mean"] == pytest.approx(0.2) and s["max"] == pytest.approx(0.3)
    assert s["rmse"] == pytest.approx(math.sqrt((0.01 + 0.04 + 0.09) / 3)) and s["nees_mean"] == 3.0
    empty = error_stats(np.array([]))
    assert empty["n"] == 0 and empty["mean"] is None


def test_run_starts_in_hover_at_the_first_target(tmp_path) -> None:
    m = load_mission("short_hover")
    start, length = initial_uav_state(m)
    assert start == pytest.approx(m.targets[0].position)
    assert length >= np.linalg.norm(np.array(start) + [0, 0, -0.05])
    cmds = node_commands(m, tmp_path / "mission.yaml", RunOptions(out_dir=tmp_path))
    assert set(cmds) == {"recorder", "localizer", "carrier", "executor", "sim"}
    assert any("method:=catenary" in a for a in cmds["localizer"])
    assert any("start_paused:=true" in a for a in cmds["sim"])


def test_bag_writer_flushes_and_recover_bag_rebuilds_a_killed_recording(tmp_path) -> None:
    """A writer process killed outright leaves its flushed chunks; recover_bag makes them a bag."""
    import subprocess
    import sys
    import textwrap

    from marsupial.recording import read_messages, recover_bag, topic_counts

    script = textwrap.dedent(f"""
        import os
        from marsupial.recording import BagWriter, Transform, serialize_tf
        w = BagWriter({str(tmp_path / 'bag')!r}, flush_period=0)
        w.add_topic("/tf", "tf2_msgs/msg/TFMessage")
        for i in range(60):
            w.write("/tf", i * 10**7, serialize_tf([Transform("odom", "base_link", i * 10**7, (i, 0, 0), (0, 0, 0, 1))]))
            if i == 39:
                w.flush()
        os._exit(0)   # killed: no summary, no metadata.yaml
    """)
    subprocess.run([sys.executable, "-c", script], check=True, timeout=60)
    assert not (tmp_path / "bag" / "metadata.yaml").exists()
    fixed = recover_bag(tmp_path / "bag")
    assert topic_counts(fixed) == {"/tf": 40}
    xs = [m.transforms[0].transform.translation.x for _, _, _, m in read_messages(fixed)]
    assert xs == [float(i) for i in range(40)]


def test_localizer_core_straight_needs_no_imu() -> None:
    from tether_localizer import LocalizerParams, SensorNoise
    from tether_localizer.node import LocalizerCore, TetherReading
    from ugv_carrier.mount import ReelMount

    core = LocalizerCore("straight", 0.02, 0.5, LocalizerParams(), SensorNoise(), ReelMount())
    core.add_tether(TetherReading(1.0, 2.0, math.pi / 6, 0.0), now=1.0)
    out = core.process(now=1.0)
    assert len(out) == 1
    np.testing.assert_allclose(out[0]["position"], [2.0 * math.cos(math.pi / 6), 0.0, 1.0], atol=1e-12)
    assert out[0]["rot_var"] > 1e3   # attitude unknown without an IMU
