"""``marsupial bench distributed``: speed-up of Dask over the serial run, for the planner benchmark
and the paper grid, with a check that both runs gave the same answers (issue 14).

Each workload runs serially, then on ``--workers N`` (an embedded ``LocalCluster``, its start-up
included in the time) and/or on ``--scheduler ADDRESS`` (an existing cluster). Wall times; the load
average of the machine is reported beside them, since a shared machine's other work changes both.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path
from typing import Any, Callable


def planner_workload(queries: int = 4, random_worlds: int = 4, seed: int = 1, time_budget: float = 1.0):
    """``(problems, config)``: the default planners, both modes, on cluttered queries and random worlds."""
    from tether_planner.benchmark import BenchmarkConfig
    from tether_planner.problems import make_problems
    from tether_planner.world import load_world

    problems = make_problems([load_world("cluttered")], queries, random_worlds, seed)
    return problems, BenchmarkConfig(time_budget=time_budget, plots=False, seed=seed)


def paper_grid_workload(seed: int = 0, points: int = 3):
    """A short UGV-setup paper grid: three methods (``points`` targets each) and five sweep
    tensions (two targets each): eight flights."""
    from marsupial.paper_experiment.experiment import ExperimentConfig
    from marsupial.paper_experiment.runner import TrialSettings

    return ExperimentConfig(setup="ugv", tension_n=0.5, sweep_tensions_n=(0.2, 0.5, 1.0, 2.0, 3.0), points=int(points),
                            sweep_points=2, seed=seed,
                            trial=TrialSettings(hover_s=1.0, settle_min_s=1.0, settle_max_s=3.0))


def _spin(iterations: int) -> float:
    """CPU-bound pure-Python work; its own wall time [s]."""
    t0 = time.perf_counter()
    x = 0
    for i in range(iterations):
        x += i * i
    return time.perf_counter() - t0


def parallel_ceiling(processes: int = 2, iterations: int = 20_000_000) -> dict[str, float]:
    """What ``processes`` CPU-bound processes gain on this machine, with no Dask at all.

    One process runs a fixed pure-Python loop alone, then ``processes`` processes each run the
    same loop at once. ``ceiling = processes * alone / together``: the speed-up perfectly parallel
    work can reach here (``processes`` on dedicated cores; less on a VM whose virtual CPUs share a
    host, or when other work runs). Returns ``{"processes", "alone_s", "together_s", "ceiling"}``.
    """
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    with ctx.Pool(processes) as pool:
        pool.map(_spin, [1000] * processes)                 # processes started before timing
        alone = pool.apply(_spin, (iterations,))
        t0 = time.perf_counter()
        pool.map(_spin, [iterations] * processes, chunksize=1)
        together = time.perf_counter() - t0
    return {"processes": processes, "alone_s": alone, "together_s": together,
            "ceiling": processes * alone / together}


def _timed(fn: Callable[[], Any]) -> tuple[Any, float, list[float]]:
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    value = fn()
    return value, time.perf_counter() - t0, [load0, os.getloadavg()[0]]


def run_distributed_bench(workers: int | None = 2, scheduler: str | None = None,
                          parts: tuple[str, ...] = ("planners", "paper-grid"), queries: int = 4,
                          random_worlds: int = 4, progress: Callable[[str], None] | None = None,
                          points: int = 3) -> dict:
    """Serial against Dask for each part; ``{part: {"serial_s", "<where>_s", "speedup_<where>",
    "same_answers_<where>", "load_avg"...}}``, and ``machine``: :func:`parallel_ceiling`, the
    speed-up the machine itself gives perfectly parallel work."""
    from dataclasses import replace

    say = progress or (lambda line: None)
    targets = ([("workers", {"workers": workers})] if workers else []) + \
              ([("scheduler", {"scheduler": scheduler})] if scheduler else [])
    out: dict[str, Any] = {"cpu_count": os.cpu_count()}
    say("machine: how much do parallel processes gain without Dask ...")
    out["machine"] = parallel_ceiling(int(workers or 2))
    if "planners" in parts:
        from tether_planner.benchmark import comparable_database, run_benchmark

        problems, cfg = planner_workload(queries, random_worlds)
        entry: dict[str, Any] = {"tasks": len(problems) * len(cfg.planners) * len(cfg.modes) * cfg.runs,
                                 "problems": len(problems), "planners": list(cfg.planners)}
        with tempfile.TemporaryDirectory(prefix="bench-distributed-") as tmp:
            say(f"planners: {entry['tasks']} tasks serially ...")
            ser, t_ser, load = _timed(lambda: run_benchmark(problems, replace(cfg, out_dir=Path(tmp) / "serial")))
            entry.update(serial_s=t_ser, load_serial=load)
            ref = comparable_database(ser.database)
            for name, kw in targets:
                say(f"planners: on {name} ...")
                res, t, load = _timed(lambda: run_benchmark(problems, replace(cfg, out_dir=Path(tmp) / name), **kw))
                entry.update({f"{name}_s": t, f"load_{name}": load, f"speedup_{name}": t_ser / t,
                              f"where_{name}": res.where,
                              f"same_answers_{name}": _same_answers(ref, comparable_database(res.database))})
        out["planners"] = entry
    if "paper-grid" in parts:
        from marsupial.paper_experiment.cli import _c_stdout_to_stderr
        from marsupial.paper_experiment.experiment import flight_specs
        from marsupial.paper_experiment.sim_adapter import run_paper_grid

        config = paper_grid_workload(points=points)
        entry = {"flights": len(flight_specs(config))}
        with _c_stdout_to_stderr():
            say(f"paper-grid: {entry['flights']} flights serially ...")
            ser, t_ser, load = _timed(lambda: run_paper_grid(config))
            entry.update(serial_s=t_ser, load_serial=load)
            for name, kw in targets:
                say(f"paper-grid: on {name} ...")
                res, t, load = _timed(lambda: run_paper_grid(config, **kw))
                entry.update({f"{name}_s": t, f"load_{name}": load, f"speedup_{name}": t_ser / t,
                              f"same_answers_{name}": _strip(res) == _strip(ser)})
        out["paper-grid"] = entry
    return out


def _strip(result: dict) -> dict:
    d = dict(result)
    d.pop("wall_time_s", None)
    return d


def _same_answers(a: dict, b: dict) -> bool | str:
    """Equal databases, or which ``runs`` columns differ (PRM* grows its roadmap in a second thread)."""
    if a == b:
        return True
    cols = a.get("runs.columns", [])
    differ = sorted({cols[i] for ra, rb in zip(a.get("runs", []), b.get("runs", [])) for i, (x, y)
                     in enumerate(zip(ra, rb)) if x != y})
    return "differ in runs." + ",".join(differ) if differ else "differ"


def format_distributed(result: dict) -> str:
    lines = [f"cpu count {result.get('cpu_count')}"]
    m = result.get("machine")
    if m:
        lines.append(f"machine    {m['processes']} CPU-bound processes without Dask: x{m['ceiling']:.2f} "
                     f"(one alone {m['alone_s']:.2f} s, {m['processes']} together {m['together_s']:.2f} s)")
    for part in ("planners", "paper-grid"):
        e = result.get(part)
        if not e:
            continue
        line = f"{part:<10} serial {e['serial_s']:.1f} s (load {e['load_serial'][0]:.1f})"
        for name in ("workers", "scheduler"):
            if f"{name}_s" in e:
                line += (f" | {name} {e[f'{name}_s']:.1f} s (load {e[f'load_{name}'][0]:.1f}): "
                         f"x{e[f'speedup_{name}']:.2f}, same answers: {e[f'same_answers_{name}']}")
        lines.append(line)
    return "\n".join(lines)
