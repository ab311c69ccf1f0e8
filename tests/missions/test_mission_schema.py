"""The mission schema is its dataclasses: defaults and units written once, the docs table generated."""

from __future__ import annotations

import re
from dataclasses import MISSING, fields
from pathlib import Path

import pytest

from marsupial import mission as mission_mod
from marsupial.mission import SECTIONS, Mission, parse_mission, schema_markdown, schema_rows

README = Path(mission_mod.__file__).with_name("README_ros.md")


def test_readme_table_is_the_generated_one() -> None:
    text = README.read_text()
    m = re.search(r"<!-- mission-schema:begin[^\n]*-->\n(.*?)\n<!-- mission-schema:end -->", text, re.S)
    assert m, "README_ros.md has no generated mission schema table"
    assert m.group(1) == schema_markdown(), "regenerate the table: python -m marsupial.mission"


def test_every_field_is_documented_and_parsed_with_its_default() -> None:
    minimal = {"name": "m", "world": "studio", "duration": 10.0,
               "uav": {"targets": [{"t": 0.0, "position": [0.5, 0.0, 1.0]}]}}
    m = parse_mission(minimal, "m.yaml")
    for section, cls in SECTIONS.items():
        for f in fields(cls):
            assert f.metadata.get("doc"), f"{section}.{f.name} has no doc"
            if section == "uav":
                value = m.closed_loop if f.name == "closed_loop" else m.uav_max_speed
            else:
                value = getattr(getattr(m, section), f.name)
            assert value == f.default, f"{section}.{f.name}"
    keys = [r[0] for r in schema_rows()]
    assert len(keys) == len(set(keys)) and "tether.winch_gain" in keys and "uav.goals[].frame" in keys
    assert Mission.__dataclass_fields__["settle_time"].default == m.settle_time


@pytest.mark.parametrize("key,value,message", [
    ("sim", {"physics_rate": 0}, "sim.physics_rate: expected a number > 0"),
    ("limits", {"wall_timeout": -1}, "limits.wall_timeout: expected a number >= 0"),
    ("planner", {"planner": ""}, "planner.planner: expected a non-empty name"),
    ("wind", {"mean": [0, 0]}, "wind.mean: expected a list of 3 numbers"),
])
def test_constraints_come_from_the_metadata(key, value, message) -> None:
    data = {"name": "m", "world": "studio", "duration": 10.0,
            "uav": {"targets": [{"t": 0.0, "position": [0.5, 0.0, 1.0]}]}, key: value}
    with pytest.raises(mission_mod.MissionError, match=re.escape(message)):
        parse_mission(data, "m.yaml")


def test_required_fields_have_no_default() -> None:
    required = {f.name for f in fields(Mission) if f.default is MISSING and f.default_factory is MISSING}
    assert required == {"name", "world", "duration", "targets"}
