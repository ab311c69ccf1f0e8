"""Large generated worlds, the shortest ground path (the UGV's reference), the team objective and
the GroundGuided planner."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from marsupial.cli import main as marsupial_main
from tether_planner.checker import TeamChecker, TeamModel, TetherOptions
from tether_planner.ground_bound import shortest_ground_path
from tether_planner.large_worlds import LARGE_KINDS, large_world
from tether_planner.options import UgvModel
from tether_planner.planning import PlanRequest, plan
from tether_planner.problems import make_large_problems
from tether_planner.revalidate import revalidate_path
from tether_planner.world import Box

from planner_worlds import room


@pytest.mark.parametrize("kind", LARGE_KINDS)
def test_large_worlds_are_reproducible_and_inside_bounds(kind: str) -> None:
    a, b = large_world(kind, 7, size=150.0), large_world(kind, 7, size=150.0)
    assert a == b and len(a.obstacles) > 5
    assert a.bounds_max[0] - a.bounds_min[0] == 150.0
    c = np.array([o.center for o in a.obstacles])
    assert (np.abs(c[:, :2]) <= 75.0).all() and (c[:, 2] > 0).all()
    assert large_world(kind, 8, size=150.0) != a
    with pytest.raises(ValueError):
        large_world("nowhere", 1)


def test_maze_is_connected_for_the_ugv() -> None:
    w = large_world("maze", 3, size=100.0)
    c = TeamChecker(w)
    path = shortest_ground_path(c, (-45.0, -45.0), (45.0, 45.0))
    assert path is not None
    assert path.length > math.hypot(90, 90)          # the maze makes it longer than the diagonal


def test_ground_path_is_straight_in_an_empty_room_and_bends_round_a_wall() -> None:
    c = TeamChecker(room(name="empty"))
    p = shortest_ground_path(c, (-3.0, -2.0), (3.0, 2.0))
    assert p.length == pytest.approx(math.hypot(6, 4), rel=1e-9)
    # a wall across x = 0 from y = -4 to y = 1: the centre must pass y >= 1 + r (r = 0.4 m)
    wall = Box(name="w", center=(0.0, -1.5, 1.5), size=(0.2, 5.0, 3.0))
    c = TeamChecker(room(wall, name="wall"))
    p = shortest_ground_path(c, (-2.0, -2.0), (2.0, -2.0))
    r = 0.35 + 0.05
    corner = (0.1 + r * 0.0, 1.0 + r)                 # the detour passes round the wall's end
    taut = 2 * math.hypot(2.0, corner[1] + 2.0)
    assert taut * 0.97 < p.length < taut * 1.05      # within the grid's error of the taut path
    # a lower bound of what the planner finds with the real footprint
    res = plan(c.world, PlanRequest(uav_start=(-2.0, -2.0, 1.45), uav_goal=(2.0, -2.0, 1.45),
                                    ugv_start=(-2.0, -2.0, 0.0), ugv_goal=(2.0, -2.0, 0.0), time_budget=5.0,
                                    reference=True))
    assert res.ok and res.ugv_reference_length == pytest.approx(p.length)
    assert res.ugv_path_length >= p.length * 0.99


def test_team_objective_with_an_optimizing_planner() -> None:
    w = room(Box(name="w", center=(0.0, -1.5, 1.5), size=(0.2, 5.0, 3.0)), name="wall")
    req = dict(uav_start=(-2.0, -2.0, 1.45), uav_goal=(2.0, -2.0, 1.45), ugv_start=(-2.0, -2.0, 0.0),
               ugv_goal=(2.0, -2.0, 0.0), planner="RRTstar", objective="team", reference=True)
    res = plan(w, PlanRequest(time_budget=3.0, optimize=True, **req))
    assert res.ok and math.isfinite(res.cost) and res.cost > 0
    c = TeamChecker(w)
    g = np.array([x.ugv for x in res.waypoints])
    u = np.array([x.uav for x in res.waypoints])
    assert revalidate_path(c, g, u).ok
    assert plan(w, PlanRequest(time_budget=1.0, **{**req, "objective": "nope"})).status == "error"


def test_ground_guided_solves_a_large_maze_query_and_passes_the_recheck() -> None:
    model = TeamModel(ugv=UgvModel(reel_offset=(0.0, 0.0, 2.0)), tether=TetherOptions(max_length=50.0))
    probs = make_large_problems(2, seed=4, kinds=("maze", "serpentine"), size=60.0, model=model)
    assert len(probs) == 2
    for p in probs:
        res = plan(p.world, PlanRequest(uav_start=p.uav_start, uav_goal=p.uav_goal, ugv_start=p.ugv_start,
                                        ugv_goal=p.ugv_goal, planner="GroundGuided", time_budget=10.0,
                                        reference=True), model)
        assert res.ok, res.reason
        g = np.array([x.ugv for x in res.waypoints])
        u = np.array([x.uav for x in res.waypoints])
        assert revalidate_path(TeamChecker(p.world, model), g, u).ok
        assert 0.99 <= res.ugv_path_length / res.ugv_reference_length < 1.3


def test_bench_large_with_ground_guided(tmp_path, capsys) -> None:
    rc = marsupial_main(["bench", "planners", "--large", "1", "--large-size", "60", "--large-kinds", "columns",
                         "--planners", "GroundGuided", "RRTConnect", "--modes", "tether-aware", "--time", "5",
                         "--max-length", "30", "--reel-height", "2", "--reference", "--no-plots",
                         "--out", str(tmp_path), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["problems"] == 1
    gg = out["planners"]["GroundGuided"]["tether-aware"]
    assert gg["runs"] == 1 and gg["success_rate"] == 1.0 and gg["median_ugv_length_ratio"] >= 0.99
    assert {"p95_time_s", "median_recheck_time_s", "median_ugv_path_length_m"} <= set(gg)
    from tether_planner.benchmark import database_summary
    assert "geometric_GroundGuided" in database_summary(tmp_path / "benchmark.db")["planners"]


def test_reel_height_option_is_checked(capsys) -> None:
    assert marsupial_main(["plan", "--start", "-2.5", "0", "1.45", "--goal", "2", "1.5", "1.5",
                           "--reel-height", "-1"]) == 2
    assert "--reel-height" in capsys.readouterr().err
