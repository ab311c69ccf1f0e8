"""``marsupial bench scaling`` (issue 14): the curves are measured and drawn (small, quick settings)."""

from __future__ import annotations

import json

import pytest

from marsupial.cli import main as marsupial_main
from marsupial.scaling import ScalingOptions, run_scaling


def test_localizer_and_planner_curves(tmp_path) -> None:
    opts = ScalingOptions(parts=("localizer", "planner"), quick=True, max_batch=1000, planners=("RRTConnect",),
                          time_budget=1.0)
    res = run_scaling(opts, tmp_path)
    loc = res["localizer"]
    assert set(loc) == {"straight", "paper", "catenary"}
    assert [r["batch"] for r in loc["catenary"]] == [1, 10, 100, 1000]
    # batching pays: a 1000-reading call beats one-reading calls by far
    for rows in loc.values():
        assert rows[-1]["per_s"] > 10 * rows[0]["per_s"]
    pl = res["planner"]
    pts = pl["obstacles"]["RRTConnect"]
    assert [p["x"] for p in pts] == [0, 10, 40] and all(p["runs"] >= 1 for p in pts)
    assert pts[0]["success_rate"] == 1.0          # an empty room is always solved
    assert [p["x"] for p in pl["tether_limit"]["RRTConnect"]] == [3.0, 10.0]
    assert not pl["failures"]
    names = {p.split("/")[-1] for p in res["plots"]}
    assert names == {"localizer_throughput.png", "planner_obstacles.png", "planner_tether_limit.png"}
    for p in res["plots"]:
        assert open(p, "rb").read(8) == b"\x89PNG\r\n\x1a\n"
    assert json.loads((tmp_path / "scaling.json").read_text())["localizer"] == loc


def test_cli_rejects_bad_options(capsys) -> None:
    assert marsupial_main(["bench", "scaling", "--planners", "Nope"]) == 2
    assert "--planners" in capsys.readouterr().err
    assert marsupial_main(["bench", "scaling", "--max-batch", "1e9"]) == 2


@pytest.mark.slow
def test_sim_curves(tmp_path) -> None:
    res = run_scaling(ScalingOptions(parts=("sim",), quick=True), tmp_path)
    seg = res["sim"]["segments"]
    assert [r["segments"] for r in seg] == [5, 29]
    assert all(r["rtf_hover"] > 0 and r["rtf_driving"] > 0 for r in seg)
    reel = res["sim"]["reel"]
    assert [r["speed_m_s"] for r in reel] == [0.0, 0.2]
    assert reel[0]["rebuilds_per_s"] == 0 and reel[1]["rebuilds_per_s"] > 0   # a moving reel rebuilds the chain
