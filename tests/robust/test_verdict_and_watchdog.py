"""The verdict (ok only when the mission's expectations hold) and the watchdog's rules, pure
(issue #13): the summaries are shaped like the evaluation's, the clocks are numbers."""

from __future__ import annotations

import copy
import math

import pytest
from marsupial.launcher import watch_rules
from marsupial.mission import parse_mission
from marsupial.supervisor import Watchdog, WatchRule
from marsupial.verdict import judge, outside_distance
from marsupial_core.world import load_world

BASE = {"name": "m", "world": "studio", "duration": 12.0,
        "uav": {"targets": [{"t": 0.0, "position": [0.5, 0.0, 1.0]}]}}
STUDIO = load_world("studio")
IN = [(0.0, 0.0, 1.0), (0.5, 0.2, 1.2)]


def _mission(**sections):
    data = copy.deepcopy(BASE)
    data.update(sections)
    return parse_mission(data, "m.yaml")


def _summary(poses=280, readings=300, mean=0.03, sim=12.1):
    il = {"method": "catenary", "pose_reel": {"n": poses, "mean": mean, "p95": 2 * mean},
          "pose_odom": {"n": poses, "mean": mean}, "readings_recorded": readings, "poses_reel_recorded": poses}
    return {"localization": {"in_loop": il, "settled": {"after_s": 2.0, "in_loop": il}}, "sim_time_s": sim}


def test_a_good_run_is_ok() -> None:
    v = judge(_summary(), _mission(), STUDIO, IN, IN)
    assert v.status == "ok" and v.reasons == [] and v.exit_code == 0
    assert {c.name for c in v.checks} >= {"sim_time_s", "uav_outside_world_m", "pose_fraction", "pose_reel_error_mean_m"}


def test_robots_outside_the_world_fail_the_run() -> None:
    """The issue's case: 1e6 m/s wind, robots 120 m outside a 2.5 m studio, and status ok."""
    v = judge(_summary(), _mission(), STUDIO, IN + [(121.0, 0.0, 1.0)], IN)
    assert v.status == "failed" and v.exit_code == 1
    assert "the UAV left world 'studio' by 119.50 m" in v.reasons[0]
    v = judge(_summary(), _mission(), STUDIO, IN, [(0.0, 0.0, 0.0), (math.nan, 0.0, 0.0)])
    assert v.status == "failed" and "UGV" in v.reasons[0]


def test_one_reading_and_a_huge_error_are_not_ok() -> None:
    """The issue's case: sim rates of 0.001 Hz gave one reading, a 303 m error and ok."""
    v = judge(_summary(poses=1, readings=1, mean=303.0), _mission(), STUDIO, IN, IN)
    assert v.status == "degraded" and v.exit_code == 3
    assert any("303.000 m above the expected 0.5 m" in r for r in v.reasons)
    assert any("sensor rate gives" in r for r in v.reasons)
    assert judge(_summary(poses=0), _mission(), STUDIO, IN, IN).status == "failed"


def test_a_short_simulation_fails() -> None:
    v = judge(_summary(sim=3.0), _mission(), STUDIO, IN, IN)
    assert v.status == "failed" and "stopped at 3.00 s of the mission's 12 s" in v.reasons[0]


def test_the_mission_file_sets_the_bounds() -> None:
    strict = _mission(expect={"max_error_mean": 0.01, "max_error_p95": 0.05})
    v = judge(_summary(mean=0.03), strict, STUDIO, IN, IN)
    assert v.status == "degraded" and len(v.reasons) == 2
    off = _mission(expect={"max_error_mean": None, "inside_world": False, "min_pose_fraction": 0.0})
    assert judge(_summary(mean=1e3, poses=10), off, STUDIO, IN + [(50.0, 0, 0)], IN).status == "ok"


def test_unreached_goals_and_evaluation_errors_fail() -> None:
    m = _mission(uav={"targets": [{"t": 0.0, "position": [0.5, 0.0, 1.0]}],
                      "goals": [{"t": 2.0, "position": [0.5, 0.5, 1.0], "frame": "map"}]})
    s = _summary()
    s["planning"] = {"goals": [{"reached": False}], "goals_reached": 0}
    v = judge(s, m, STUDIO, IN, IN)
    assert v.status == "failed" and "planned goal(s) [0] not reached" in v.reasons[0]
    assert judge({"evaluation_error": "KeyError: x"}, _mission(), STUDIO, IN, IN).status == "failed"


def test_outside_distance() -> None:
    assert outside_distance([(0, 0, 0)], (-1, -1, -1), (1, 1, 1)) == (0.0, None)
    d, p = outside_distance([(0, 0, 0), (4, 5, 0)], (-1, -1, -1), (1, 1, 1))
    assert d == pytest.approx(5.0) and p == [4.0, 5.0, 0.0]
    assert outside_distance([(math.inf, 0, 0)], (-1, -1, -1), (1, 1, 1))[0] == math.inf


# ----------------------------------------------------------------------------- watchdog rules

def test_watchdog_blames_the_node_whose_output_stops_while_its_input_flows() -> None:
    wd = Watchdog([WatchRule("localizer", "pose", "tether", stall_wall=5.0, stall_sim=3.0, what="poses")])
    wd.start(0.0, 100.0)
    for k in range(100):       # both flow for 10 s
        t = 0.1 * k
        wd.saw("tether", t, 100.0 + t)
        wd.saw("pose", t, 100.0 + t)
    assert wd.stalled(10.0, 110.0) == []
    for k in range(100, 200):  # poses stop
        t = 0.1 * k
        wd.saw("tether", t, 100.0 + t)
    (node, why), = wd.stalled(19.9, 119.9)
    assert node == "localizer" and "stopped producing poses: nothing for 10.0 s of sim time" in why
    # the sim is frozen: no sim time passes, nobody is blamed for it
    wd2 = Watchdog([WatchRule("localizer", "pose", "tether", 5.0, 3.0)])
    wd2.start(5.0, 100.0)
    wd2.saw("tether", 5.0, 109.0)
    assert wd2.stalled(5.0, 110.0) == []
    # no input flowing: the output is not expected
    wd3 = Watchdog([WatchRule("localizer", "pose", "tether", 5.0, None)])
    wd3.start(0.0, 100.0)
    assert wd3.stalled(0.0, 200.0) == []
    # not armed: silent
    assert Watchdog([WatchRule("sim", "/clock", None)]).stalled(1e9, 1e9) == []


def test_watch_rules_follow_the_mission() -> None:
    m = _mission()
    rules = {r.node: r for r in watch_rules(m, speed=1.0)}
    assert set(rules) == {"localizer", "carrier", "sim", "recorder", "executor"}
    assert rules["localizer"].stall_sim == 3.0 and rules["localizer"].stall_wall == 5.0
    assert {r.node: r for r in watch_rules(m, speed=0.1)}["localizer"].stall_wall == pytest.approx(45.0)
    assert watch_rules(_mission(limits={"stall_timeout": 0}), speed=1.0) == []
