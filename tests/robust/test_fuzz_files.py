"""Fuzz: generated mission files, world files and readings CSVs (hypothesis). Each gives a result
or one message naming the file -- never a traceback (issue #13)."""

from __future__ import annotations

import copy
import csv
import io
import math
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from marsupial.mission import SECTIONS, Mission, MissionError, load_mission, parse_mission
from marsupial_core.world import World, WorldFileError, load_world, parse_world

SETTINGS = settings(max_examples=200, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

GOOD = {"name": "m", "world": "studio", "duration": 10.0,
        "ugv": {"route": [{"x": 0.5, "y": 0.0}]},
        "uav": {"targets": [{"t": 0.0, "position": [0.5, 0.0, 1.0]}, {"t": 5.0, "position": [0.3, 0.2, 0.8]}]}}

scalars = st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70),
                    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
                    st.sampled_from([0, -1, 1e9, 1e-9, 2**32, 2**64, "5e-1", "NoSuchPlanner", "/etc", "../..",
                                     "", [], {}]))
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                       st.dictionaries(st.text(max_size=6), inner, max_size=3)),
                      max_leaves=8)
# the paths of a mission that a mutation may hit: top keys, section fields, list items
PATHS = ([(k,) for k in ("name", "world", "duration", "seed", "settle_time", "description", "bogus")]
         + [(sec, f) for sec, cls in SECTIONS.items() if sec != "uav" for f in cls.__dataclass_fields__]
         + [("uav", k) for k in ("closed_loop", "max_speed", "targets", "goals")]
         + [("uav", "targets", 0, k) for k in ("t", "position", "frame")]
         + [("uav", "targets", 1, "position", 2), ("ugv", "route", 0, "x"), ("ugv", "route")]
         + [("uav", "goals")])


def _mutate(data: dict, path: tuple, value) -> dict:
    data = copy.deepcopy(data)
    node = data
    for key in path[:-1]:
        if isinstance(key, str):
            if not isinstance(node, dict):
                return data          # an earlier mutation replaced the container: nothing to hit
            if not isinstance(node.get(key), (dict, list)):
                node[key] = {}
            node = node[key]
        else:
            if not isinstance(node, list) or key >= len(node):
                return data
            node = node[key]
    if isinstance(node, dict) or (isinstance(node, list) and isinstance(path[-1], int) and path[-1] < len(node)):
        node[path[-1]] = value
    return data


@SETTINGS
@given(st.lists(st.tuples(st.sampled_from(PATHS), values), min_size=1, max_size=4))
def test_mutated_missions_validate_or_name_the_field(mutations) -> None:
    data = GOOD
    for path, value in mutations:
        data = _mutate(data, path, value)
    try:
        m = parse_mission(data, "fuzz.yaml")
    except MissionError as exc:
        msg = str(exc)
        assert msg.startswith("fuzz.yaml") or "unknown world" in msg, msg
        return
    assert isinstance(m, Mission)
    # what validated can be run: the numbers are finite and inside their bounds
    assert 0 < m.duration <= 86400 and 0 <= m.seed < 2**32 and m.settle_time < m.duration
    assert all(math.isfinite(v) for t in m.targets for v in t.position)
    # ... and every process's command line builds from it (the start state included)
    from marsupial.launcher import RunOptions, initial_uav_state, node_commands

    cmds = node_commands(m, Path("/nonexistent/mission.yaml"), RunOptions(out_dir=Path("/nonexistent")))
    assert {"sim", "localizer", "executor"} <= set(cmds)
    start, length0 = initial_uav_state(m)
    assert 0.3 <= length0 <= 6.0 and all(math.isfinite(v) for v in start)


@SETTINGS
@given(st.binary(max_size=400))
def test_any_bytes_as_a_mission_or_world_file(tmp_path_factory, data: bytes) -> None:
    folder = tmp_path_factory.mktemp("fuzz")
    path = folder / "m.yaml"
    path.write_bytes(data)
    try:
        load_mission(path)
    except MissionError as exc:
        assert str(exc).startswith(str(path))
    try:
        load_world(path)
    except WorldFileError as exc:
        assert str(exc).startswith(str(path))


yaml_texts = st.recursive(
    st.one_of(st.integers(), st.floats(), st.text(max_size=5), st.booleans(), st.none()),
    lambda inner: st.one_of(st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=5), inner, max_size=3)),
    max_leaves=20).map(lambda obj: yaml.safe_dump({"name": "m", "world": "studio", "duration": 5, "uav": obj}))


@SETTINGS
@given(yaml_texts)
def test_generated_yaml_structures(tmp_path_factory, text: str) -> None:
    path = tmp_path_factory.mktemp("fuzz") / "m.yaml"
    path.write_text(text)
    try:
        load_mission(path)
    except MissionError as exc:
        assert str(exc).startswith(str(path))


@SETTINGS
@given(st.dictionaries(st.sampled_from(["name", "description", "bounds", "ground", "ugv_start", "obstacles", "x"]),
                       values, max_size=6))
def test_generated_worlds(data) -> None:
    try:
        w = parse_world(data, "w.yaml")
    except WorldFileError as exc:
        assert str(exc).startswith("w.yaml")
        return
    assert isinstance(w, World)
    assert all(lo < hi for lo, hi in zip(w.bounds_min, w.bounds_max))


# ----------------------------------------------------------------------------- readings CSV

HEADER = ["stamp", "length", "elevation", "azimuth", "qx", "qy", "qz", "qw", "tension"]
field_text = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr), st.text(max_size=6),
                       st.sampled_from(["", " ", "nan", "-inf", "1e400", "0x10", "1_0", '"', "a,b", "\x00"]))


@st.composite
def csv_files(draw) -> bytes:
    header = draw(st.one_of(st.just(HEADER), st.permutations(HEADER),
                            st.lists(st.sampled_from(HEADER + ["extra", ""]), max_size=10)))
    rows = draw(st.lists(st.lists(field_text, min_size=max(len(header) - 1, 0), max_size=len(header) + 1),
                         max_size=12))
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator=draw(st.sampled_from(["\n", "\r\n"])))
    w.writerow(header)
    for r in rows:
        w.writerow(r)
    data = buf.getvalue().encode("utf-8", "surrogatepass")
    if draw(st.booleans()):
        i = draw(st.integers(0, len(data)))
        data = data[:i] + draw(st.binary(max_size=8)) + data[i:]
    return data


@pytest.fixture(scope="module")
def cli_main():
    from marsupial.cli import main

    return main


@SETTINGS
@given(csv_files())
def test_any_csv_gives_estimates_or_one_message(tmp_path_factory, capsys, cli_main, data: bytes) -> None:
    folder = tmp_path_factory.mktemp("csv")
    src, out = folder / "in.csv", folder / "out.csv"
    src.write_bytes(data)
    capsys.readouterr()
    code = cli_main(["localize", str(src), "-o", str(out), "--method", "catenary"])
    err = capsys.readouterr().err
    assert code in (0, 1), err
    if code == 1:
        lines = [ln for ln in err.splitlines() if ln.strip() and "ignoring unknown columns" not in ln]
        assert len(lines) == 1 and lines[0].startswith("marsupial localize: error: "), err
        assert not out.exists() and not list(Path(folder).glob(".*partial"))
    else:
        with out.open(newline="") as fh:
            rows = list(csv.reader(fh))
        assert rows[0][0] == "stamp" and all(len(r) == 11 and r[-1] for r in rows[1:])
