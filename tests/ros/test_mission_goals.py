"""Planned goals in mission files (schema) and the executor's goal bookkeeping (no ROS)."""

from __future__ import annotations

import copy

import pytest

from marsupial.mission_executor import GoalTracker, setpoint_rate_limiter
from marsupial.mission import MissionError, load_mission, parse_mission

PLANNED = {
    "name": "p",
    "world": "cluttered",
    "duration": 20.0,
    "uav": {"targets": [{"t": 0.0, "position": [0.8, 0.0, 1.0]}],
            "goals": [{"t": 2.0, "position": [-1.0, 0.5, 1.4], "frame": "map"}]},
    "planner": {"time_budget": 0.5, "max_tether_length": 4.0},
}


def _with(path: list, value) -> dict:
    data = copy.deepcopy(PLANNED)
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return data


def test_planned_mission_parses_and_turns_the_loop_closed() -> None:
    m = parse_mission(copy.deepcopy(PLANNED), "p.yaml")
    assert m.planned and m.uses_navigation and m.closed_loop
    assert m.goals[0].frame == "map" and m.planner.max_tether_length == 4.0
    assert m.schedule() == [(0.0, "target", 0), (2.0, "goal", 0)]
    plain = load_mission("short_hover")
    assert not plain.planned and not plain.uses_navigation and plain.goals == ()


@pytest.mark.parametrize("path, value, message", [
    (["uav", "goals", 0, "t"], 0.0, "uav.goals[0].t: expected a number > 0"),
    (["uav", "goals", 0, "t"], 25.0, "uav.goals[0].t: 25.0 s is not before"),
    (["uav", "goals", 0, "position", 1], "y", "uav.goals[0].position[1]: expected a finite number"),
    (["uav", "goals", 0, "position"], [9.0, 0.0, 1.0], "uav.goals[0].position: [9.0, 0.0, 1.0] is outside world"),
    (["uav", "goals", 0, "frame"], "base", "uav.goals[0].frame: expected one of"),
    (["uav", "goals", 0, "speed"], 1.0, "uav.goals[0]: unknown field(s) ['speed']"),
    (["uav", "goals"], {"t": 1}, "uav.goals: expected a list"),
    (["uav", "closed_loop"], "yes", "uav.closed_loop: expected true or false"),
    (["uav", "max_speed"], 0, "uav.max_speed: expected a number > 0"),
    (["planner", "kind"], "boat", "planner.kind: expected one of"),
    (["planner", "retries"], -1, "planner.retries: expected a non-negative integer"),
    (["planner", "time_budget"], float("nan"), "planner.time_budget: expected a finite number"),
    (["planner", "budget"], 1.0, "planner: unknown field(s) ['budget']"),
    (["navigation", "cruise_speed"], 0.0, "navigation.cruise_speed: expected a number > 0"),
    (["ugv"], {"route": [{"x": -1.0, "y": 0.0}]}, "ugv.route: cannot be combined with uav.goals when planner.kind"),
])
def test_goal_errors_name_the_field(path, value, message) -> None:
    data = _with(path, value) if path[0] != "navigation" else {**copy.deepcopy(PLANNED), "navigation": {path[1]: value}}
    with pytest.raises(MissionError) as info:
        parse_mission(data, "p.yaml")
    assert str(info.value).startswith("p.yaml") and message in str(info.value)


def test_goal_and_target_cannot_start_together() -> None:
    data = copy.deepcopy(PLANNED)
    data["uav"]["targets"].append({"t": 2.0, "position": [0.5, 0.0, 1.0]})
    with pytest.raises(MissionError, match=r"uav.goals\[0\].t: 2.0 s is also a target's t"):
        parse_mission(data, "p.yaml")


def test_goal_tracker_retries_then_fails_with_the_reason() -> None:
    tr = GoalTracker(retries=1, answer_timeout=5.0, retry_delay=1.0)
    assert tr.due(0.0)
    tr.sent(0.0)
    assert not tr.due(0.1) and tr.state == "waiting"
    tr.answer(0.5, False, "goal invalid: tether in collision with 'divider_north'")
    assert tr.state == "pending" and not tr.due(1.0) and tr.due(1.6)
    tr.sent(1.6)
    tr.answer(2.0, False, "no solution within 1 s")
    assert tr.state == "failed" and "2 time(s): no solution within 1 s" in tr.reason


def test_goal_tracker_times_out_without_an_answer_and_succeeds_on_ok() -> None:
    tr = GoalTracker(retries=2, answer_timeout=3.0)
    tr.sent(10.0)
    tr.check_timeout(12.9)
    assert tr.state == "waiting"
    tr.check_timeout(13.1)
    assert tr.state == "failed" and "no answer from the planner within 3 s" in tr.reason
    ok = GoalTracker(retries=0, answer_timeout=3.0)
    ok.sent(0.0)
    ok.answer(0.2, True, "solved by RRTConnect in 0.01 s")
    ok.check_timeout(100.0)
    assert ok.state == "planned"


def test_executor_set_point_never_jumps() -> None:
    lim = setpoint_rate_limiter(0.3)
    import numpy as np

    a, b = np.array([0.0, 0.0, 1.0]), np.array([3.0, 0.0, 1.0])
    assert np.allclose(lim.update(0.0, a, a).setpoint, a)       # the first target is taken as it is
    prev = a
    for k in range(1, 260):
        sp = lim.update(k * 0.05, b, b).setpoint
        assert np.linalg.norm(sp - prev) <= 0.3 * 0.05 + 1e-9
        prev = sp
    assert np.allclose(prev, b)


def test_route_with_goals_only_when_the_ugv_parks_for_them() -> None:
    data = copy.deepcopy(PLANNED)
    data["ugv"] = {"route": [{"x": -1.0, "y": 0.0}]}
    data["planner"]["kind"] = "uav"
    m = parse_mission(data, "p.yaml")
    assert m.ugv.route and m.planned and m.planner.kind == "uav"
