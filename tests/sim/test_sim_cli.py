"""The sim's CLI: ``marsupial bench sim --json`` prints exactly one JSON object with its
figures (hover, driving, reel moving, 1-2 teams, catenary); ``marsupial sim run`` runs headless and reports bad worlds with exit code 2."""

from __future__ import annotations

import json
import subprocess
import sys


def _marsupial(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "marsupial.cli", *args], capture_output=True, text=True,
                          timeout=120)


def test_bench_json_is_one_object_with_its_figures():
    out = _marsupial("bench", "sim", "--json", "--seconds", "1", "--teams", "2")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert set(data) == {"rtf_hover", "rtf_driving", "rtf_reel_moving", "reel_moving_length_error_m",
                         "reel_moving_uav_error_m", "rtf_teams", "shape_error_pct", "tangent_error_deg"}
    assert all(isinstance(data[k], float) and data[k] > 0
               for k in ("rtf_hover", "rtf_driving", "rtf_reel_moving", "shape_error_pct", "tangent_error_deg"))
    assert set(data["rtf_teams"]) == {"1", "2"} and all(v > 0 for v in data["rtf_teams"].values())
    assert data["rtf_teams"]["1"] == data["rtf_hover"]
    assert data["shape_error_pct"] <= 0.25 and data["tangent_error_deg"] <= 0.5
    # paying out and reeling in: the chain always has the reel's length, the UAV stays put
    assert 0.0 <= data["reel_moving_length_error_m"] <= 0.0011
    assert data["reel_moving_uav_error_m"] < 0.15


def test_sim_run_headless_and_bad_world():
    out = _marsupial("sim", "run", "--duration", "1", "--drive")
    assert out.returncode == 0, out.stderr
    lines = [ln for ln in out.stdout.splitlines() if ln.startswith("t=")]
    assert len(lines) == 1 and "L=" in lines[0]
    bad = _marsupial("sim", "run", "--world", "/no/such/world.yaml")
    assert bad.returncode == 2
    assert "cannot read" in bad.stdout


def test_sim_run_ground_station_and_its_refusal_to_drive():
    out = _marsupial("sim", "run", "--ground-station", "--duration", "1")
    assert out.returncode == 0, out.stderr
    lines = [ln for ln in out.stdout.splitlines() if ln.startswith("t=")]
    assert len(lines) == 1 and "ugv=(+0.00,+0.00)" in lines[0]
    bad = _marsupial("sim", "run", "--ground-station", "--drive")
    assert bad.returncode == 2 and "needs a UGV" in bad.stdout
