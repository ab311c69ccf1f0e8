"""``marsupial mission batch`` (issue 14): missions as Dask tasks, each on its own reserved ROS domain,
one outcome table, each run's folder kept."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from marsupial.mission_batch import parse_seeds, plan_runs


def test_parse_seeds() -> None:
    assert parse_seeds(None) is None
    assert parse_seeds("0..3") == [0, 1, 2, 3]
    assert parse_seeds("5") == [5]
    assert parse_seeds("1,4") == [1, 4]
    for bad in ("3..1", "a..b", "-1", "1..", ""):
        with pytest.raises(ValueError, match="--seeds"):
            parse_seeds(bad)


def test_plan_runs_sets_each_seed(tmp_path) -> None:
    import yaml

    runs = plan_runs(["short_hover"], [3, 4], tmp_path, speed=1.0)
    assert [r.seed for r in runs] == [3, 4]
    assert [yaml.safe_load(r.text)["seed"] for r in runs] == [3, 4]
    assert [r.out_dir for r in runs] == [str((tmp_path / f"short_hover-seed{s}").resolve()) for s in (3, 4)]
    with pytest.raises(ValueError, match="given twice"):
        plan_runs(["short_hover", "short_hover"], [1], tmp_path, speed=1.0)


def test_bad_mission_is_one_line(tmp_path) -> None:
    proc = subprocess.run([sys.executable, "-m", "marsupial.cli", "mission", "batch", "no_such_mission",
                           "--out", str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "unknown mission" in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.ros
@pytest.mark.slow
def test_batch_on_two_workers(tmp_path) -> None:
    out = tmp_path / "batch"
    proc = subprocess.run([sys.executable, "-m", "marsupial.cli", "mission", "batch", "short_hover", "--seeds", "0..1",
                           "--workers", "2", "--out", str(out), "--json"], capture_output=True, text=True, timeout=400)
    assert proc.returncode == 0, proc.stderr[-3000:]
    rows = json.loads(proc.stdout)
    assert [(r["mission"], r["seed"], r["status"]) for r in rows] == [("short_hover", 0, "ok"), ("short_hover", 1, "ok")]
    # each run on its own reserved domain, its folder kept with its recording and summary
    assert len({r["ros_domain_id"] for r in rows}) == 2
    for r in rows:
        folder = out / f"short_hover-seed{r['seed']}"
        assert (folder / "bag" / "metadata.yaml").exists() and (folder / "summary.json").exists()
        assert r["in_loop_mean_m"] is not None and r["in_loop_mean_m"] < 0.5
    assert json.loads((out / "batch.json").read_text()) == rows
    assert (out / "batch.csv").read_text().count("\n") == 3
    # the two runs used different sensor-noise seeds: their errors differ
    assert rows[0]["in_loop_mean_m"] != rows[1]["in_loop_mean_m"]
