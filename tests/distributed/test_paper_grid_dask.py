"""``experiment paper-grid`` on a real Dask ``LocalCluster`` (issue 14): each flight (a method's pass
over the grid, a sweep tension) is a task; the result equals the serial run's for the same seed."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from marsupial.paper_experiment.experiment import ExperimentConfig, flight_specs
from marsupial.paper_experiment.runner import TrialSettings
from marsupial.paper_experiment.sim_adapter import run_paper_grid

pytestmark = pytest.mark.slow

SMALL = ExperimentConfig(setup="ugv", methods=("straight", "catenary"), tension_n=0.5, sweep_tensions_n=(0.5,),
                         points=2, sweep_points=1, seed=3,
                         trial=TrialSettings(hover_s=1.0, settle_min_s=1.0, settle_max_s=2.0))


def _without_clock(result: dict) -> dict:
    out = dict(result)
    out.pop("wall_time_s")
    return out


def test_flights_are_the_tasks() -> None:
    specs = flight_specs(SMALL)
    assert [(s.method, s.tension_n, s.sweep) for s in specs] == [("straight", 0.5, False), ("catenary", 0.5, False),
                                                                 ("truth", 0.5, True)]
    assert len({s.key for s in specs}) == len(specs)


def test_dask_paper_grid_equals_the_serial_one() -> None:
    serial = run_paper_grid(SMALL)
    lines: list[str] = []
    dask = run_paper_grid(SMALL, progress=lines.append, workers=2)
    assert _without_clock(dask) == _without_clock(serial)
    assert len(serial["trials"]) == 2 + 2 + 1
    assert any("LocalCluster of 2" in line for line in lines)
    assert sum("done" in line for line in lines) == 3


def test_cli_rejects_workers_with_scheduler(tmp_path) -> None:
    proc = subprocess.run([sys.executable, "-m", "marsupial.cli", "experiment", "paper-grid", "--workers", "2",
                           "--scheduler", "tcp://127.0.0.1:1", "--out", str(tmp_path)], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2 and "not allowed with" in proc.stderr
    proc = subprocess.run([sys.executable, "-m", "marsupial.cli", "experiment", "paper-grid", "--setup", "ugv",
                           "--points", "1", "--no-sweep", "--scheduler", "tcp://127.0.0.1:1", "--out", str(tmp_path),
                           "--json", "--quiet"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert "could not reach the Dask cluster" in proc.stderr and "Traceback" not in proc.stderr
    assert proc.stdout == ""
