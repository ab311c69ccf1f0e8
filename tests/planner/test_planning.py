"""Analytic planning cases: a wall the tether would wrap, a goal beyond reach, a doorway."""

from __future__ import annotations

import numpy as np
import pytest

from tether_planner.world import load_world
from tether_planner.model import TeamChecker, TeamModel, TetherOptions
from tether_planner.planning import PlanRequest, densify, plan, path_valid
from tether_planner.revalidate import revalidate_path

PARKED = (0.0, 0.0, 0.0)


def _arrays(result):
    return (np.array([w.ugv for w in result.waypoints]), np.array([w.uav for w in result.waypoints]))


def _uav_request(start, goal, **kw) -> PlanRequest:
    return PlanRequest(uav_start=start, uav_goal=goal, ugv_start=PARKED, kind="uav", **kw)


def test_wall_the_tether_would_wrap(wall_world) -> None:
    """Start and goal are both valid, but the direct flight drags the tether across the wall."""
    start, goal = (3.0, -1.5, 1.5), (3.0, 1.5, 1.5)
    checker = TeamChecker(wall_world, TeamModel(), check_ugv=False)
    assert checker.valid(PARKED, start)[0] and checker.valid(PARKED, goal)[0]
    assert not checker.motion_valid(PARKED, start, PARKED, goal)

    aware = plan(wall_world, _uav_request(start, goal, planner="RRTConnect", time_budget=2.0))
    assert aware.status == "solved", aware.reason
    g, u = _arrays(aware)
    assert path_valid(checker, g, u)
    assert revalidate_path(checker, g, u).ok
    # to swing the tether round the wall the UAV must pass between the reel and the wall (x < 1.9)
    assert u[:, 0].min() < 1.9

    base = plan(wall_world, _uav_request(start, goal, planner="RRTConnect", time_budget=2.0, mode="baseline"))
    assert base.status == "tether_invalid"
    assert "wall" in base.reason
    assert not revalidate_path(checker, *_arrays(base)).ok


def test_goal_behind_the_wall_is_reported_with_the_reason(wall_world) -> None:
    r = plan(wall_world, _uav_request((-1.0, 0.0, 1.5), (3.0, 0.0, 1.5)))
    assert r.status == "invalid_goal"
    assert "tether in collision with 'wall'" in r.reason
    # the marsupial team drives the reel to a pose where the tether clears the wall
    m = plan(wall_world, PlanRequest(uav_start=(0.0, 0.0, 1.45), uav_goal=(3.0, 0.0, 1.5), ugv_start=PARKED,
                                     kind="marsupial", time_budget=2.0))
    assert m.status == "solved", m.reason
    assert revalidate_path(TeamChecker(wall_world), *_arrays(m)).ok


def test_goal_beyond_tether_reach(wall_world) -> None:
    model = TeamModel(tether=TetherOptions(max_length=3.0))
    r = plan(wall_world, _uav_request((-1.0, 0.0, 1.5), (-3.5, 3.5, 1.5)), model)
    assert r.status == "goal_out_of_reach"
    assert "max 3.00 m" in r.reason
    # with the UGV free to move the same goal is reachable, within the same maximum length
    m = plan(wall_world, PlanRequest(uav_start=(0.0, 0.0, 1.45), uav_goal=(-3.5, 3.5, 1.5), ugv_start=PARKED,
                                     kind="marsupial", time_budget=2.0), model)
    assert m.status == "solved", m.reason
    assert max(w.tether_length for w in m.waypoints) <= 3.0


def test_doorway_the_tether_must_pass_through() -> None:
    """UGV parked in room A of the cluttered world, UAV goal in room B: the tether goes through the door."""
    world = load_world("cluttered")
    ugv = (-2.5, 0.0, 0.0)
    req = PlanRequest(uav_start=(-2.5, 0.0, 1.45), uav_goal=(2.0, 0.3, 1.2), ugv_start=ugv, kind="uav",
                      time_budget=2.0)
    r = plan(world, req)
    assert r.status == "solved", r.reason
    checker = TeamChecker(world, TeamModel(), check_ugv=False)
    dense = densify(checker, r.waypoints, 0.1)
    reel = checker.reel_positions(np.array([w.ugv for w in dense]))
    shapes = checker.tether_shapes(reel, np.array([w.uav for w in dense]), resolution=0.01)
    crossed = 0
    for pts in shapes.points:
        if pts[-1, 0] > 0.1:  # UAV in room B: the tether crosses the divider plane x = 0
            i = int(np.argmin(np.abs(pts[:, 0])))
            assert abs(pts[i, 1]) < 0.6 and pts[i, 2] < 2.1, pts[i]
            crossed += 1
    assert crossed > 0
    # a goal in room B whose tether would have to pass through the divider is refused
    bad = plan(world, PlanRequest(uav_start=(-2.5, 0.0, 1.45), uav_goal=(2.0, 1.8, 1.5), ugv_start=ugv, kind="uav"))
    assert bad.status == "invalid_goal" and "divider" in bad.reason


def test_no_solution_within_budget(bar_world) -> None:
    """The bar spans the room: the tether cannot get from above it to below it."""
    r = plan(bar_world, _uav_request((3.0, 0.0, 2.5), (3.0, 0.0, 0.6), planner="RRTConnect", time_budget=0.3))
    assert r.status == "no_solution"
    assert "0.3 s budget" in r.reason


@pytest.mark.parametrize("planner", ["RRTstar", "BITstar", "PRMstar", "InformedRRTstar"])
def test_every_planner_by_name_in_the_marsupial_space(planner) -> None:
    world = load_world("cluttered")
    r = plan(world, PlanRequest(uav_start=(-2.5, 0.0, 1.45), uav_goal=(-1.0, 1.0, 1.5), ugv_start=(-2.5, 0.0, 0.0),
                                planner=planner, time_budget=2.0))
    assert r.status == "solved", r.reason
    assert r.waypoints[0].uav == pytest.approx((-2.5, 0.0, 1.45))
    assert r.waypoints[-1].uav == pytest.approx((-1.0, 1.0, 1.5))
    assert revalidate_path(TeamChecker(world), *_arrays(r)).ok


def test_bad_requests_are_reported_not_raised(wall_world) -> None:
    assert plan(wall_world, _uav_request((0, 0, np.nan), (1, 1, 1))).status == "error"
    r = plan(wall_world, _uav_request((0, 0, 1.5), (1, 1, 1), planner="Dijkstra"))
    assert r.status == "error" and "unknown" in r.reason
    r = plan(wall_world, _uav_request((2.0, 0.0, 1.5), (1, 1, 1)))
    assert r.status == "invalid_start" and "wall" in r.reason
    assert plan(wall_world, _uav_request((0, 0, 1.5), (1, 1, 1), time_budget=-1.0)).status == "error"
