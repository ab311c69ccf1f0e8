"""Mission and world files: every value the issue found accepted (or crashing) now gets one
message naming the field (issue #13). Pure parsing, no ROS."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml
from marsupial.launcher import default_out_dir
from marsupial.mission import MissionError, load_mission, parse_mission, safe_folder_name
from marsupial_core.world import WorldFileError, load_world

GOOD = {"name": "m", "world": "studio", "duration": 10.0,
        "uav": {"targets": [{"t": 0.0, "position": [0.5, 0.0, 1.0]}]}}


def _with(path: list, value) -> dict:
    data = copy.deepcopy(GOOD)
    node = data
    for key in path[:-1]:
        node = node.setdefault(key, {}) if isinstance(key, str) else node[key]
    node[path[-1]] = value
    return data


@pytest.mark.parametrize("path, value, message", [
    (["duration"], 1e9, "duration: expected a number <= 86400 s"),
    (["seed"], 2**64, "seed: expected a number <= 4294967295"),
    (["seed"], -1, "seed: expected a non-negative integer"),
    (["ugv", "max_speed"], 1e6, "ugv.max_speed: expected a number <= 5 m/s"),
    (["uav", "max_speed"], 1e6, "uav.max_speed: expected a number <= 10 m/s"),
    (["tether", "tension"], 1e-9, "tether.tension: expected a number >= 0.01 N"),
    (["wind", "mean"], [1e6, 0, 0], "wind.mean[0]: expected a number in [-30, 30] m/s"),
    (["sim"], {"physics_rate": 0.001, "control_rate": 0.001, "sensor_rate": 0.001},
     "sim.physics_rate: expected a number >= 1 Hz"),
    (["planner", "planner"], "NoSuchPlanner", "planner.planner: unknown planner 'NoSuchPlanner'; known: RRTConnect"),
    (["planner", "max_tether_length"], 35.0, "planner.max_tether_length: 35 m is more than the sim's spool"),
    (["uav", "targets", 0, "position"], [30.0, 0.0, 1.0], "uav.targets[0].position: out of tether reach: 30."),
    (["uav", "targets", 0, "position"], [3.0, 0.0, 1.0], "outside world 'studio'"),
    (["uav", "targets"], [{"t": 0.0, "position": [50.0, 0.0, 1.0], "frame": "map"}],
     "uav.targets[0].position: [50.0, 0.0, 1.0] is outside world"),
    (["uav", "targets", 0, "position"], [0.1, 0.0, 0.1], "the start needs 0.11 m of tether"),
    (["localizer", "noise_length"], 1e200, "localizer.noise_length: expected a number <= 10 m"),
    (["limits", "startup_timeout"], 1e9, "limits.startup_timeout: expected a number <= 3600"),
    (["name"], "x" * 500, "name: at most 200 characters"),
    (["description"], "x" * 20000, "description: at most 10000 characters"),
])
def test_out_of_bounds_values_name_the_field(path, value, message) -> None:
    with pytest.raises(MissionError) as info:
        parse_mission(_with(path, value), "m.yaml")
    assert message in str(info.value), str(info.value)
    assert str(info.value).startswith("m.yaml: ")


def test_length_mode_reach_counts_slack_and_extra() -> None:
    data = _with(["uav", "targets", 0, "position"], [0.5, 0.0, 1.0])
    data["tether"] = {"mode": "length", "extra": 6.0}
    with pytest.raises(MissionError, match=r"targets\[0\]\.position: out of tether reach: .* \(commanded length"):
        parse_mission(data, "m.yaml")


def test_reel_target_far_from_a_route_but_reachable_passes() -> None:
    data = copy.deepcopy(GOOD)
    data["ugv"] = {"route": [{"x": 0.5, "y": 0.5}]}
    data["uav"]["targets"].append({"t": 5.0, "position": [0.8, 0.8, 1.5], "frame": "map"})
    m = parse_mission(data, "m.yaml")
    assert len(m.targets) == 2


@pytest.mark.parametrize("text, message", [
    (b"name: m\nname: n\n", "line 2: duplicate key 'name' (first at line 1)"),
    (b"name: \xff\xfe\n", "line 1: not UTF-8 text"),
    (b"a: " + b"[" * 1000 + b"]" * 1000 + b"\n", "nested deeper than 32 levels"),
    (b"x: " + b"{a: " * 1000 + b"1" + b"}" * 1000, "nested deeper than 32 levels"),
    (b"- [unclosed\n", "not valid YAML: line 2, column 1"),
])
def test_file_level_errors_are_messages(tmp_path: Path, text: bytes, message: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_bytes(text)
    with pytest.raises(MissionError, match="bad.yaml") as info:
        load_mission(path)
    assert message in str(info.value) and "\n" not in str(info.value)
    (tmp_path / "w.yaml").write_bytes(text)
    with pytest.raises(WorldFileError) as winfo:
        load_world(tmp_path / "w.yaml")
    assert message in str(winfo.value)


def test_exponent_without_a_dot_is_a_number(tmp_path: Path) -> None:
    data = copy.deepcopy(GOOD)
    data["localizer"] = {"max_skew": "__5e-2__"}
    text = yaml.safe_dump(data).replace("__5e-2__", "5e-2")
    path = tmp_path / "m.yaml"
    path.write_text(text)
    assert load_mission(path).localizer.max_skew == 0.05


@pytest.mark.parametrize("name, expected", [
    ("/some/abs/path", "some_abs_path"), ("../..", "mission"), ("..", "mission"), ("a b\nc", "a_b_c"),
    ("ok-name_1.2", "ok-name_1.2"), ("-rf", "rf"), ("é" * 3, "mission"), ("x" * 300, "x" * 64),
])
def test_mission_names_become_safe_folders(name, expected) -> None:
    assert safe_folder_name(name) == expected
    m = parse_mission(_with(["name"], name[:200]), "m.yaml")
    out = default_out_dir(m, root="/tmp/root")
    assert out.parent == Path("/tmp/root") and "/" not in out.name and not out.name.startswith(".")


@pytest.mark.parametrize("patch, message", [
    ({"bounds": {"min": [0, 0, 0], "max": [1e9, 1, 1]}}, "bounds.max[0]: expected a finite number in [-10000, 10000] m"),
    ({"ugv_start": {"x": 5.0}}, "ugv_start.x: 5.0 m is outside the bounds"),
    ({"obstacles": [{"name": "a", "center": [0, 0, 0], "size": [1e6, 1, 1]}]}, "obstacles[0].size[0]"),
    ({"bounds": {"min": [0, 0, 0], "max": [1, 1, 1], "extra": 1}}, "bounds: unknown field(s) ['extra']"),
])
def test_world_bounds(tmp_path: Path, patch, message) -> None:
    world = {"name": "w", "bounds": {"min": [-2, -2, 0], "max": [2, 2, 3]}}
    world.update(patch)
    path = tmp_path / "w.yaml"
    path.write_text(yaml.safe_dump(world))
    with pytest.raises(WorldFileError) as info:
        load_world(path)
    assert message in str(info.value)
