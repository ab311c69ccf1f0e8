"""Mission files are validated fully, with errors that name the file and the field."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from marsupial.mission import MissionError, builtin_mission_names, load_mission, parse_mission

GOOD = {
    "name": "t",
    "world": "studio",
    "duration": 5.0,
    "ugv": {"route": [{"x": 0.3, "y": 0.0}]},
    "uav": {"targets": [{"t": 0.0, "position": [0.5, 0.0, 1.0]}]},
}


@pytest.mark.parametrize("name", builtin_mission_names())
def test_builtin_missions_are_valid(name: str) -> None:
    m = load_mission(name)
    assert m.name == name and m.duration > 0 and m.targets


def test_short_hover_exists_and_is_ci_sized() -> None:
    m = load_mission("short_hover")
    assert m.duration <= 20 and m.ugv.route


def _broken(path: list, value) -> dict:
    data = copy.deepcopy(GOOD)
    node = data
    for key in path[:-1]:
        node = node[key]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


@pytest.mark.parametrize("path, value, message", [
    (["duration"], KeyError, "duration: required"),
    (["duration"], -1, "duration: expected a number > 0"),
    (["uav", "targets", 0, "position", 2], "x", "uav.targets[0].position[2]: expected a finite number"),
    (["uav", "targets", 0, "position"], [1, 2], "uav.targets[0].position: expected a list of 3"),
    (["uav", "targets", 0, "frame"], "base", "uav.targets[0].frame: expected one of"),
    (["uav", "targets", 0, "t"], 1.0, "uav.targets[0].t: the first target must start at t = 0"),
    (["uav", "targets"], [], "uav.targets: expected a non-empty list"),
    (["ugv", "route", 0, "x"], 9.0, "ugv.route[0]: (9.0, 0.0) is outside world"),
    (["ugv", "route", 0, "z"], 1.0, "ugv.route[0]: unknown field(s) ['z']"),
    (["world"], "atlantis", "world: unknown world 'atlantis'"),
    (["localizer"], {"method": "kalman"}, "localizer.method: expected one of"),
    (["sim"], {"sensor_rate": 50.0}, "sim.sensor_rate: 50.0 Hz must divide control_rate"),
    (["tether"], {"mode": "tension", "tension": 0}, "tether.tension: expected a number > 0"),
    (["colour"], "red", "unknown field(s) ['colour']"),
    (["noise"], {"angle": -0.1}, "noise.angle: expected a number >= 0"),
])
def test_errors_name_the_field(path, value, message) -> None:
    with pytest.raises(MissionError) as info:
        parse_mission(_broken(path, value), "m.yaml")
    assert message in str(info.value)
    assert str(info.value).startswith("m.yaml") or "unknown world" in str(info.value)


def test_targets_must_increase_and_end_before_duration() -> None:
    data = copy.deepcopy(GOOD)
    data["uav"]["targets"].append({"t": 0.0, "position": [0.1, 0.1, 1.0]})
    with pytest.raises(MissionError, match=r"targets\[1\]\.t: must be greater"):
        parse_mission(data, "m.yaml")
    data["uav"]["targets"][1]["t"] = 5.0
    with pytest.raises(MissionError, match=r"targets\[1\]\.t: 5.0 s is not before"):
        parse_mission(data, "m.yaml")


def test_file_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    with pytest.raises(MissionError, match="bad.yaml: not valid YAML"):
        load_mission(bad)
    with pytest.raises(MissionError, match="cannot read"):
        load_mission(tmp_path / "missing.yaml")
    with pytest.raises(MissionError, match="unknown mission"):
        load_mission("no_such_builtin")
    top = tmp_path / "list.yaml"
    top.write_text("- 1\n- 2\n")
    with pytest.raises(MissionError, match="top level must be a mapping"):
        load_mission(top)


def test_relative_world_path_is_resolved_against_the_mission(tmp_path: Path) -> None:
    world = {"name": "box", "bounds": {"min": [-2, -2, 0], "max": [2, 2, 3]}}
    (tmp_path / "box.yaml").write_text(yaml.safe_dump(world))
    data = copy.deepcopy(GOOD)
    data["world"] = "box.yaml"
    path = tmp_path / "mission.yaml"
    path.write_text(yaml.safe_dump(data))
    m = load_mission(path)
    assert Path(m.world) == tmp_path / "box.yaml"
    assert m.target_at(0.0).position == (0.5, 0.0, 1.0)
