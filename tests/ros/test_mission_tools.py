"""Pure parts of the mission tools (no ROS): frames, waypoint follower, error statistics, start state."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marsupial import frames
from marsupial.evaluation import error_stats
from marsupial.executor_node import follow_waypoint
from marsupial.launcher import initial_uav_state, node_commands, RunOptions
from marsupial.mission import load_mission


def test_compose_and_invert_round_trip() -> None:
    t, q = np.array([1.0, 2.0, 0.5]), frames.quat_from_rpy(0.1, -0.2, 1.3)
    ti, qi = frames.invert(t, q)
    t2, q2 = frames.compose(t, q, ti, qi)
    np.testing.assert_allclose(t2, 0.0, atol=1e-12)
    assert abs(abs(q2[3]) - 1.0) < 1e-12
    p = np.array([0.3, -0.4, 2.0])
    np.testing.assert_allclose(frames.transform_point(ti, qi, frames.transform_point(t, q, p)), p, atol=1e-12)
    assert frames.yaw_of(frames.quat_from_rpy(0, 0, 2.5)) == pytest.approx(2.5)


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
