"""Mission files with ``teams:`` (issue #11): parsing, errors that name the team and the field,
the launcher's command lines (namespace, frame prefix, one bridge with the team list), the
watchdog's rules and the combined verdict. Pure: nothing is started."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from marsupial.launcher import (RunOptions, node_commands, node_full_name, split_process, stop_order,
                                teams_file_data, watch_rules)
from marsupial.mission import MissionError, load_mission, parse_mission, read_mission_text
from marsupial.verdict import Check, Verdict, combine

TWO = yaml.safe_load(read_mission_text("two_teams"))


def _parse(data):
    return parse_mission(data, "t.yaml")


def test_two_teams_builtin_is_two_views_with_their_own_starts() -> None:
    m = load_mission("two_teams")
    assert [v.team for v in m.team_views()] == ["team1", "team2"]
    t1, t2 = m.team_views()
    assert t1.namespace == "/team1" and t2.frame_prefix == "team2/"
    assert t1.ugv_start() == (-3.2, 0.2, 0.0) and t2.ugv_start()[0] == 3.2
    assert m.team_view("team2") is t2
    with pytest.raises(MissionError, match="no team 'team3'"):
        m.team_view("team3")


def test_single_team_file_unchanged() -> None:
    m = load_mission("demo")
    assert m.teams == () and m.team == "" and m.team_views() == [m] and m.namespace == "/"
    assert m.ugv_start() == (-2.5, 0.0, 0.0)   # the world's


def test_ugv_start_only_in_a_team() -> None:
    data = {"name": "m", "world": "cluttered", "duration": 10.0, "ugv": {"start": [1.0, 0.0, 0.0]},
            "uav": {"targets": [{"t": 0.0, "position": [0.5, 0.0, 1.0]}]}}
    with pytest.raises(MissionError, match="ugv.start: only a team of a `teams:` file"):
        _parse(data)
    one = {"name": "m", "world": "cluttered", "duration": 10.0,
           "teams": [{"name": "solo", "ugv": {"start": [1.0, 0.0, 0.0]}, "uav": data["uav"]}]}
    assert _parse(one).team_view("solo").ugv_start() == (1.0, 0.0, 0.0)


@pytest.mark.parametrize("edit, words", [
    (lambda d: d["teams"][1].update(name="team1"), r"teams\[1\].name: 'team1' is used"),
    (lambda d: d["teams"][0].update(name="team 1"), r"teams\[0\].name: expected a ROS name"),
    (lambda d: d["teams"][1]["ugv"].pop("start"), r"team 'team2': ugv.start: required"),
    (lambda d: d["teams"][1]["ugv"].update(start=[-3.0, 0.5, 0.0]), r"team 'team2': ugv.start: .* from team 'team1'"),
    (lambda d: d["teams"][1]["uav"]["targets"][2]["position"].__setitem__(2, "x"),
     r"team 'team2': uav.targets\[2\].position\[2\]"),
    (lambda d: d["teams"][0]["ugv"].update(start=[40.0, 0.0, 0.0]), r"team 'team1': ugv.start: .* outside world"),
    (lambda d: d["teams"][0].update(colour="red"), r"teams\[0\]"),
    (lambda d: d.update(ugv={"max_speed": 0.1}), r"ugv: with teams, each team has its own ugv"),
    (lambda d: d.update(teams=[]), r"teams: expected a non-empty list"),
])
def test_team_errors_name_the_team_and_the_field(edit, words) -> None:
    data = copy.deepcopy(TWO)
    edit(data)
    with pytest.raises(MissionError, match=words):
        _parse(data)


def test_shared_sections_reach_every_team() -> None:
    data = copy.deepcopy(TWO)
    data["noise"] = {"angle": 0.01}
    data["expect"] = {"max_error_mean": 0.8}
    m = _parse(data)
    assert all(v.noise.angle == 0.01 and v.expect.max_error_mean == 0.8 for v in m.team_views())


def test_commands_put_each_team_in_its_namespace(tmp_path: Path) -> None:
    m = load_mission("two_teams")
    cmds = node_commands(m, tmp_path / "mission.yaml", RunOptions(out_dir=tmp_path), tmp_path / "teams.yaml")
    assert list(cmds) == ["recorder", "team1.localizer", "team1.carrier", "team1.executor",
                          "team2.localizer", "team2.carrier", "team2.executor", "sim"]
    for team in ("team1", "team2"):
        for base in ("localizer", "carrier", "executor"):
            argv = cmds[f"{team}.{base}"]
            assert f"__ns:=/{team}" in argv and f"frame_prefix:={team}/" in argv
        assert f"team:={team}" in cmds[f"{team}.executor"]
    assert f"teams_file:={tmp_path / 'teams.yaml'}" in cmds["sim"]
    assert not any(a.startswith("__ns") for a in cmds["sim"] + cmds["recorder"])
    assert node_full_name("team2.localizer") == "/team2/tether_localizer" and node_full_name("sim") == "/sim_bridge"
    assert split_process("team1.executor") == ("team1", "executor")
    order = stop_order(cmds)
    assert order[:2] == ["team1.executor", "team2.executor"] and order[-1] == "recorder"
    assert order.index("sim") < order.index("team1.localizer")


def test_single_team_commands_as_before(tmp_path: Path) -> None:
    cmds = node_commands(load_mission("patrol"), tmp_path / "m.yaml", RunOptions(out_dir=tmp_path))
    assert list(cmds) == ["recorder", "localizer", "carrier", "planner", "navigation", "executor", "sim"]
    assert not any("__ns" in a or "frame_prefix" in a or "teams_file" in a for argv in cmds.values() for a in argv)
    assert "uav/goal:=navigation/hold" in cmds["navigation"]


def test_teams_file_has_every_team_start_and_the_bridge_reads_it() -> None:
    from marsupial_sim.bridge_loop import parse_bridge_teams

    data = teams_file_data(load_mission("two_teams"))
    teams = parse_bridge_teams(yaml.safe_load(yaml.safe_dump(data)))
    assert [t.name for t in teams] == ["team1", "team2"]
    assert teams[1].start == (3.2, -0.2, 3.14159) and teams[0].tether_initial_length > 1.0
    assert teams[0].reel_tension_gain == 0.6


def test_watch_rules_per_team() -> None:
    rules = watch_rules(load_mission("two_teams"), speed=1.0)
    outputs = {(r.node, r.output, r.input) for r in rules}
    assert ("team2.localizer", "/team2/uav/pose_reel", "/team2/tether/state") in outputs
    assert ("team1.carrier", "/team1/ugv/odom", "/team1/ugv/wheel_states") in outputs
    assert ("team1.executor", "diag:team1/mission_executor", None) in outputs
    assert ("sim", "/clock", None) in outputs


def test_combined_verdict_is_the_worst_team_and_names_it() -> None:
    a, b = Verdict(), Verdict()
    a.add(Check("x", True, 1, 2, "failed", "fine"))
    b.add(Check("pose_reel_error_mean_m", False, 0.7, 0.5, "degraded", "error too big"))
    v = combine({"team1": a, "team2": b})
    assert v.status == "degraded" and v.reasons == ["team2: error too big"]
    assert [c.name for c in v.checks] == ["team1: x", "team2: pose_reel_error_mean_m"]
