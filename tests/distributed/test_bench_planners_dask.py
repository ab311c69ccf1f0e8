"""``bench planners`` on a real Dask ``LocalCluster`` (issue 14) and its Planner Arena database (issue 12).

The serial run and the Dask run execute the same seeded tasks, so their databases are equal apart
from the columns that measure time or memory; a worker killed in the middle costs its task a retry,
not the run; a task that raises is reported with its inputs and the others go on.
"""

from __future__ import annotations

import os
import signal
from dataclasses import replace

import psutil
import pytest

from tether_planner.benchmark import BenchmarkConfig, comparable_database, database_summary, run_benchmark
from tether_planner.problems import make_problems
from tether_planner.world import load_world

pytestmark = pytest.mark.slow

# single-threaded planners only: PRM and PRM* grow their roadmap in a second thread, so their counts
# vary from run to run even in one process. The budget is far above what these queries need, so no
# run ends on the clock.
PLANNERS = ("RRTConnect", "RRTstar")


@pytest.fixture(scope="module")
def problems():
    return make_problems([load_world("cluttered")], 2, 0, seed=2)


@pytest.fixture(scope="module")
def serial(problems, tmp_path_factory):
    cfg = BenchmarkConfig(planners=PLANNERS, runs=2, time_budget=10.0, plots=False, seed=5,
                          out_dir=tmp_path_factory.mktemp("serial"))
    return cfg, run_benchmark(problems, cfg)


def _worker_processes() -> list[psutil.Process]:
    """The LocalCluster's worker processes: this process's children started by multiprocessing's spawn."""
    return [p for p in psutil.Process().children(recursive=True)
            if any("spawn_main" in part for part in p.cmdline())]


def test_dask_run_equals_the_serial_run(problems, serial, tmp_path) -> None:
    cfg, ser = serial
    seen: list[str] = []
    dask = run_benchmark(problems, replace(cfg, out_dir=tmp_path), workers=2,
                         progress=lambda done, total, key: seen.append(key))
    assert dask.where.startswith("LocalCluster of 2")
    assert not ser.failures and not dask.failures
    assert len(seen) == len(set(seen)) == 2 * 2 * 2 * 2
    assert comparable_database(dask.database) == comparable_database(ser.database)
    assert [(r.problem, r.planner, r.mode, r.solved, r.path_length) for r in dask.records] == \
        [(r.problem, r.planner, r.mode, r.solved, r.path_length) for r in ser.records]
    assert all(r.solved for r in ser.records)
    # the logs have the same shape (one per problem and mode) and the same runs
    assert [p.name for p in dask.logs] == [p.name for p in ser.logs]


def test_killed_worker_costs_a_retry_not_the_run(problems, serial, tmp_path) -> None:
    cfg, ser = serial
    killed: list[int] = []

    def progress(done: int, total: int, key: str) -> None:
        if done == 2 and not killed:   # mid-run: both workers busy with queued tasks behind them
            workers = _worker_processes()
            assert len(workers) == 2
            os.kill(workers[0].pid, signal.SIGKILL)
            killed.append(workers[0].pid)

    res = run_benchmark(problems, replace(cfg, out_dir=tmp_path), workers=2, progress=progress)
    assert killed, "no worker was killed"
    assert not res.failures
    info = database_summary(res.database)
    assert info["runs"] == 2 * 2 * 2 * 2          # nothing lost, nothing counted twice
    assert comparable_database(res.database) == comparable_database(ser.database)
    pids = {p.pid for p in _worker_processes()}
    assert killed[0] not in pids


def test_failing_task_is_reported_with_its_inputs_and_the_rest_go_on(problems, tmp_path) -> None:
    # a planner name the task refuses (make_planner raises): those tasks fail, the others run
    cfg = BenchmarkConfig(planners=("RRTConnect", "NoSuchPlanner"), modes=("tether-aware",), runs=1,
                          time_budget=5.0, plots=False, out_dir=tmp_path)
    for workers in (None, 2):
        res = run_benchmark(problems, cfg, workers=workers)
        assert len(res.failures) == len(problems)
        for f in res.failures:
            assert f.inputs["planner"] == "NoSuchPlanner" and f.inputs["problem"] in {p.name for p in problems}
            assert "unknown planner" in f.error
        assert database_summary(res.database)["runs"] == len(problems)
        assert {r.planner for r in res.records} == {"RRTConnect"}


def test_planner_arena_sees_one_problem_with_mode_to_group_by(serial) -> None:
    """Opened with OMPL's own Planner Arena (``plannerarena`` from PyPI): one problem, whose
    parameters include the mode, and "all (separate)" on the mode sets tether-aware against baseline."""
    pa_db = pytest.importorskip("plannerarena.database")
    from plannerarena.widgets import PROBLEM_PARAMETERS_SEPARATE_TEXT, problem_parameter_filter, \
        problem_parameter_groups

    _, ser = serial
    data = pa_db.load_database(str(ser.database))
    assert data["problem_names"] == ["marsupial-benchmark"]
    assert {"mode", "problem", "kind", "world"} <= set(data["parameters"])
    choice = {"mode": PROBLEM_PARAMETERS_SEPARATE_TEXT}
    assert problem_parameter_groups(choice) == "mode"
    runs = problem_parameter_filter(data["runs"].filter(data["runs"]["experiment"] == "marsupial-benchmark"), choice)
    counts = {(row["planner"], row["mode"]): row["len"] for row in
              runs.group_by(["planner", "mode"]).len().iter_rows(named=True)}
    assert counts == {(p, m): 4 for p in PLANNERS for m in ("tether-aware", "baseline")}
    assert {"time", "solved", "revalidated", "max tether length"} <= set(data["attributes"])
    # one mode alone, as the parameter's drop-down picks it
    only = problem_parameter_filter(runs, {"mode": "baseline"})
    assert set(only["mode"].to_list()) == {"baseline"} and only.height == 8
