"""The executor's mission timeline as a pure class (no ROS): on_*() inputs, step() outputs."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from marsupial.mission import load_mission, parse_mission
from marsupial.mission_executor import EXIT_PLAN_FAILED, MissionExecutor
from marsupial_core.world import load_world

PLANNED = {
    "name": "p", "world": "cluttered", "duration": 20.0,
    "uav": {"targets": [{"t": 0.0, "position": [0.8, 0.0, 1.0]}],
            "goals": [{"t": 2.0, "position": [-1.0, 0.5, 1.4], "frame": "map"}]},
    "planner": {"time_budget": 0.5, "max_tether_length": 4.0, "retries": 1, "answer_timeout": 5.0},
}


def test_open_loop_route_set_point_and_end() -> None:
    m = load_mission("short_hover")
    ex = MissionExecutor(m, load_world(m.world))
    assert ex.step(0.0).cmd_vel is None            # no clock yet: nothing
    ex.on_odom([0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0])
    out = ex.step(0.5)
    assert out.cmd_vel[0] > 0.0 and out.tension_cmd == pytest.approx(0.5)
    # reel-frame target 0.6 m ahead, 1.0 m above the reel (0.45 m above base_link)
    np.testing.assert_allclose(out.uav_cmd, [0.6, 0.0, 1.45], atol=1e-9)
    assert out.hold is None and out.goal is None and ex.exit_code() is None
    ex.on_odom([0.4, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0])
    assert "waypoint 0 reached" in " ".join(ex.step(1.0).info)
    end = ex.step(m.duration)
    assert end.cmd_vel == (0.0, 0.0) and ex.done and ex.exit_code() == 0
    assert ex.status(m.duration)[:2] == (0, "done")


def test_planned_goal_retried_then_failed() -> None:
    m = parse_mission(copy.deepcopy(PLANNED), "p.yaml")
    ex = MissionExecutor(m, load_world(m.world))
    ex.on_odom([0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0])
    ex.on_uav_pose([0.8, 0.0, 1.4])
    out = ex.step(1.0)
    assert out.hold is not None and out.uav_cmd is None        # closed loop: target for navigation
    out = ex.step(2.0)
    assert out.goal is not None and out.goal[1] == "map"
    np.testing.assert_allclose(out.goal[0], [-1.0, 0.5, 1.4])
    assert ex.on_planner_status(2.1, False, "goal invalid") == "goal 0: planner: goal invalid"
    assert ex.step(2.5).goal is None                           # retry after 1 s
    assert ex.step(3.2).goal is not None
    ex.on_planner_status(3.3, False, "goal invalid")
    out = ex.step(3.4)
    assert out.failed and "planner failed 2 time(s): goal invalid" in ex.failure
    assert ex.exit_code() == EXIT_PLAN_FAILED and ex.status(3.4)[0] == 2


def test_estimate_is_the_attachment_point() -> None:
    m = parse_mission(copy.deepcopy(PLANNED), "p.yaml")
    ex = MissionExecutor(m, load_world(m.world))
    ex.on_uav_pose([1.0, 0.0, 1.0])
    np.testing.assert_allclose(ex.estimate, [1.0, 0.0, 1.05])   # the centre is 5 cm above


def test_reel_mount_from_the_carrier_moves_reel_targets() -> None:
    m = load_mission("short_hover")
    ex = MissionExecutor(m, load_world(m.world))
    ex.on_odom([0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0])
    ex.on_reel_mount([0.1, 0.0, 0.5], [0.0, 0.0, 0.0, 1.0])
    np.testing.assert_allclose(ex.step(0.5).uav_cmd, [0.7, 0.0, 1.5], atol=1e-9)


def test_planned_goal_waits_for_the_poses_the_planner_plans_from() -> None:
    """A goal due before the first /uav/pose and /ugv/odom is held (said once), not sent to fail
    an attempt with "no /uav/pose received yet"; it goes out when both are there."""
    m = parse_mission(copy.deepcopy(PLANNED), "p.yaml")
    ex = MissionExecutor(m, load_world(m.world))
    out = ex.step(2.0)
    assert out.goal is None and out.info == ["goal 0 held at t = 2.00 s until /uav/pose or /ugv/odom arrives"]
    ex.on_odom([0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0])
    out = ex.step(2.5)
    assert out.goal is None and out.info == []
    ex.on_uav_pose([0.8, 0.0, 1.4])
    out = ex.step(3.0)
    assert out.goal is not None and "goal 0 sent to the planner (attempt 1) at t = 3.00 s" in out.info
    assert ex.goal_trackers[0].attempts == 1
