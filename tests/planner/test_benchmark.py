"""A small benchmark run: OMPL logs, the Planner Arena database, plots and the JSON summary."""

from __future__ import annotations

import contextlib
import json
import sqlite3

import pytest

from marsupial.cli import main as marsupial_main
from tether_planner.world import load_world
from tether_planner.benchmark import BenchmarkConfig, database_summary, run_benchmark
from tether_planner.problems import make_problems, random_query, random_world


def test_random_problems_are_reproducible_and_valid() -> None:
    a = make_problems([load_world("cluttered")], 2, 2, seed=11)
    b = make_problems([load_world("cluttered")], 2, 2, seed=11)
    assert [p.uav_goal for p in a] == [p.uav_goal for p in b]
    assert [p.name for p in a] == ["cluttered-q0", "cluttered-q1", "random0", "random1"]
    w = random_world(4)
    assert len(w.obstacles) == 10
    assert sum(o.center[2] - o.size[2] / 2 < 1e-9 for o in w.obstacles) == 5  # ground boxes stand on the floor
    p = random_query(w, 4, kind="uav")
    assert p is not None and p.ugv_start == p.ugv_goal


def test_small_benchmark_database_holds_the_experiment(tmp_path) -> None:
    problems = make_problems([load_world("cluttered")], 1, 1, seed=2)
    cfg = BenchmarkConfig(planners=("RRTConnect", "PRMstar"), runs=2, time_budget=0.5, out_dir=tmp_path)
    result = run_benchmark(problems, cfg)
    assert len(result.logs) == 4 and all(p.exists() for p in result.logs)
    assert result.logs[0].read_text().startswith("OMPL version")
    info = database_summary(result.database)
    # one experiment (one name) whose parameters are the problem and the mode (issue 12: Planner Arena
    # groups by them)
    assert {e["name"] for e in info["experiments"]} == {"marsupial-benchmark"}
    assert [(e["problem"], e["mode"]) for e in info["experiments"]] == [
        (p.name, m) for p in problems for m in ("tether-aware", "baseline")]
    assert {e["mode"] for e in info["experiments"]} == {"tether-aware", "baseline"}
    assert info["planners"] == ["geometric_PRMstar", "geometric_RRTConnect"]
    assert info["runs"] == 2 * 2 * 4
    with contextlib.closing(sqlite3.connect(str(result.database))) as conn:
        cols = [r[1] for r in conn.execute("PRAGMA table_info(runs)")]
        for col in ("time", "solved", "status", "revalidated", "revalidation_failure", "max_tether_length",
                    "uav_path_length"):
            assert col in cols
        # ompl_benchmark_statistics also computed its views
        views = [r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type = 'view'")]
        assert "bestPlannerConfigs" in views
        # every tether-aware success passed the dense re-check
        bad = conn.execute("SELECT COUNT(*) FROM runs JOIN experiments ON runs.experimentid = experiments.id "
                           "WHERE experiments.mode = 'tether-aware' AND runs.solved = 1 "
                           "AND runs.revalidation_failure = 1").fetchone()[0]
        assert bad == 0
    s = result.summary()
    assert set(s) == {"RRTConnect", "PRMstar"}
    for planner in s.values():
        assert planner["tether-aware"]["revalidation_failures"] == 0
        assert planner["tether-aware"]["runs"] == 4
        assert 0.0 <= planner["baseline"]["success_rate"] <= planner["baseline"]["solved_rate"] <= 1.0
    assert {p.name for p in result.plots} == {"success_rate.png", "time_to_first_solution.png",
                                             "path_length.png", "tether_length.png"}
    assert all(p.stat().st_size > 1000 for p in result.plots)


def test_bench_cli_json(tmp_path, capsys) -> None:
    rc = marsupial_main(["bench", "planners", "--random", "1", "--seed", "3", "--planners", "RRTConnect",
                         "--time", "0.5", "--out", str(tmp_path), "--no-plots", "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    stats = out["planners"]["RRTConnect"]
    assert set(stats) == {"tether-aware", "baseline"}
    for mode in stats.values():
        assert {"success_rate", "median_time_s", "revalidation_failures", "solved_rate"} <= set(mode)
    assert (tmp_path / "benchmark.db").exists()


def test_plan_cli(capsys) -> None:
    rc = marsupial_main(["plan", "--world", "cluttered", "--start", "-2.5", "0", "1.45", "--goal", "2", "1.5", "1.5",
                         "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["status"] == "solved" and out["revalidation"]["ok"]
    assert out["waypoints"][-1]["uav"] == pytest.approx([2, 1.5, 1.5])
    assert all(w["tether_length"] > 0 for w in out["waypoints"])
    rc = marsupial_main(["plan", "--world", "cluttered", "--kind", "uav", "--start", "-2.5", "0", "1.45",
                         "--goal", "3.0", "-1.0", "1.5", "--max-length", "4"])
    text = capsys.readouterr().out
    assert rc == 1 and "goal_out_of_reach" in text
    assert marsupial_main(["plan", "--world", "nowhere", "--start", "0", "0", "1", "--goal", "1", "1", "1"]) == 2


def test_cli_short_vertical_tether_recheck_ok(capsys) -> None:
    # issue 15: this query used to print "dense re-check: FAILED" and exit 1 with every state valid
    rc = marsupial_main(["plan", "--world", "cluttered", "--kind", "uav", "--ugv-start", "-2.5", "0", "0",
               "--start", "-2.5", "0", "0.75", "--goal", "-2.5", "0", "0.85"])
    text = capsys.readouterr().out
    assert rc == 0 and "dense re-check: ok" in text
