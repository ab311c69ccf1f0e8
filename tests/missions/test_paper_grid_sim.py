"""A short headless paper-grid run on the real PyBullet sim, through the CLI: the UGV setup
(``--setup ugv``, constant-tension reel 0.45 m above the floor). The ground-station setup's short
run is in ``test_paper_ground_station.py``."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

import pybullet  # noqa: F401  (a dependency: must import)
import marsupial_sim.simulation  # noqa: F401  (a dependency: must import)
import tether_localizer  # noqa: F401  (a dependency: must import)


@pytest.mark.slow
def test_short_paper_grid_run(tmp_path):
    out = tmp_path / "pg"
    cmd = [sys.executable, "-m", "marsupial.cli", "experiment", "paper-grid", "--setup", "ugv", "--points", "3",
           "--hover", "1", "--settle-min", "2", "--settle-max", "5", "--tension", "0.5",
           "--tensions", "0.5", "2", "--sweep-points", "2", "--out", str(out), "--json", "--quiet"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=400)
    assert proc.returncode == 0, proc.stderr[-3000:]
    data = json.loads(proc.stdout)          # stdout is clean JSON (PyBullet's banner went to stderr)
    methods = data["methods"]
    assert data["setup"]["name"] == "ugv" and data["setup"]["reel_mode"] == "tension"
    assert data["setup"]["floor_z_m"] == pytest.approx(-0.45)
    assert set(methods) == {"straight", "paper", "catenary"}
    for m in ("straight", "catenary"):
        s = methods[m]
        assert s["n_trials"] == 3
        for key in ("loc_err_mean_m", "loc_err_max_m", "hover_err_mean_m", "hover_err_max_m", "tracking_err_mean_m"):
            assert s[key] is not None and math.isfinite(s[key]), (m, key)
    # the sagging tether: catenary beats straight in the loop and on the same recorded data
    assert methods["catenary"]["loc_err_mean_m"] < methods["straight"]["loc_err_mean_m"]
    assert methods["catenary"]["hover_err_mean_m"] < methods["straight"]["hover_err_mean_m"]
    assert data["offline"]["catenary"]["loc_err_mean_m"] < data["offline"]["straight"]["loc_err_mean_m"]
    assert [e["tension_n"] for e in data["sweep"]] == [0.5, 2.0]
    # a failed paper trial is reported with its reason, not dropped
    assert methods["paper"]["n_trials"] == 3
    # files
    results = json.loads((out / "results.json").read_text())
    assert len(results["trials"]) == 9 + 4
    failed = [t for t in results["trials"] if t["failed"]]
    assert all(t["reason"] for t in failed)
    for png in ("fig7_error_vs_length.png", "grid_plane.png", "tension_sweep.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    md = (out / "report.md").read_text()
    assert "Table I" in md and "0.5335" in md and "tension sweep" in md.lower()
    assert (out / "trials.csv").read_text().count("\n") == 1 + 13
