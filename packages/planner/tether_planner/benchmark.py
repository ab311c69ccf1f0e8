"""Planner benchmarking with OMPL's own machinery: ``ompl.tools.Benchmark`` runs the planners,
logs are written in OMPL's benchmark-log format, and OMPL's ``ompl_benchmark_statistics`` code
(``ompl.tools.readBenchmarkLog`` / ``computeViews``, shipped in the wheel) turns them into the
SQLite database Planner Arena opens.

One OMPL experiment per (problem, mode). Each experiment's log carries the standard OMPL run
properties plus, per run, the results of the dense independent re-check
(:mod:`tether_planner.revalidate`) of the path the planner returned:

- ``revalidated BOOLEAN``: 1 when solved and the path passes the re-check, 0 otherwise;
- ``revalidation failure BOOLEAN``: 1 when the planner reported an exact solution that fails it;
- ``max tether length REAL`` [m] and ``uav path length REAL`` [m] of the returned path;
- ``ugv path length REAL`` [m], ``ugv reference length REAL`` [m] (the UGV's shortest ground path,
  with ``reference``) and ``recheck time REAL`` [s] (wall time of the dense re-check);
- experiment properties ``mode``, ``kind`` and ``world``.

Optimizing planners stop at their first solution (cost threshold infinity) unless ``optimize``,
so OMPL's ``time REAL`` is the time to first solution.
"""

from __future__ import annotations

import contextlib
import gc
import io
import logging
import math
import os
import sqlite3
import statistics
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tether_planner.checker import TeamChecker, TeamModel
from tether_planner.ground_bound import shortest_ground_path
from tether_planner.guided import ground_guided_path
from tether_planner.ompl_setup import (DEFAULT_PLANNERS, PYTHON_PLANNERS, TeamCostWeights, build_setup, make_objective,
                                     make_planner, path_states)
from tether_planner.planning import MODES
from tether_planner.problems import Problem
from tether_planner.revalidate import revalidate_path

LOG = logging.getLogger(__name__)

#: OMPL's status enum line, as ompl::tools::Benchmark writes it.
_STATUS_ENUM = ("status|Unknown status|Invalid start|Invalid goal|Unrecognized goal type|Timeout|"
                "Approximate solution|Exact solution|Crash|Abort|Infeasible")


#: OMPL renames k-nearest BIT* (its default) to "kBITstar"; results are reported under the name asked for.
_REQUESTED_NAME = {"kBITstar": "BITstar"}


@dataclass
class BenchmarkConfig:
    """What to run.

    Attributes:
        planners: OMPL planner names.
        modes: ``"tether-aware"`` and/or ``"baseline"``.
        runs: runs per planner per problem.
        time_budget: time limit per run [s].
        out_dir: where logs, ``benchmark.db`` and plots go.
        simplify: let OMPL's Benchmark simplify each solution (with the tether-aware motion validator
            in tether-aware mode).
        optimize: let optimizing planners use the whole budget instead of stopping at the first solution.
        model: robots and tether.
        plots: write PNG plots.
        objective: ``"length"`` or ``"team"`` (see :data:`~tether_planner.ompl_setup.OBJECTIVES`).
        weights: weights of the ``"team"`` objective (None: defaults).
        reference: compute each marsupial query's shortest UGV ground path and report UGV path lengths
            against it (:mod:`~tether_planner.ground_bound`).
    """

    planners: tuple[str, ...] = DEFAULT_PLANNERS
    modes: tuple[str, ...] = MODES
    runs: int = 1
    time_budget: float = 1.0
    out_dir: Path = Path("bench-planners")
    simplify: bool = True
    optimize: bool = False
    model: TeamModel = field(default_factory=TeamModel)
    plots: bool = True
    objective: str = "length"
    weights: TeamCostWeights | None = None
    reference: bool = False


@dataclass
class RunRecord:
    """One planner run: problem, planner, mode, and what came out."""

    problem: str
    planner: str
    mode: str
    solved: bool
    time: float
    revalidated: bool
    revalidation_failure: bool
    reason: str
    path_length: float
    max_tether_length: float
    ugv_path_length: float = float("nan")
    ugv_reference_length: float = float("nan")
    recheck_time: float = float("nan")
    budget: float = float("nan")


@dataclass
class BenchmarkResult:
    """Where the outputs are and the per-run records."""

    records: list[RunRecord]
    logs: list[Path]
    database: Path
    plots: list[Path]
    wall_time: float

    def summary(self) -> dict:
        """``{planner: {mode: stats}}`` with success rate (solved and re-validated / runs), solved
        rate, median time to first solution [s], re-validation failures, median path and tether
        length [m]."""
        out: dict = {}
        for rec in self.records:
            out.setdefault(rec.planner, {}).setdefault(rec.mode, []).append(rec)
        summary: dict = {}
        for planner, modes in out.items():
            summary[planner] = {}
            for mode, recs in modes.items():
                solved = [r for r in recs if r.solved]
                good = [r for r in solved if r.revalidated]
                times = [r.time for r in solved if math.isfinite(r.time)]
                summary[planner][mode] = {
                    "runs": len(recs),
                    "solved": len(solved),
                    "solved_rate": len(solved) / len(recs) if recs else 0.0,
                    "success_rate": len(good) / len(recs) if recs else 0.0,
                    "revalidation_failures": sum(r.revalidation_failure for r in recs),
                    "median_time_s": statistics.median(times) if times else None,
                    "median_path_length_m": _median([r.path_length for r in good]),
                    "median_max_tether_length_m": _median([r.max_tether_length for r in good]),
                    # added for issue 15 (the fields above keep their names)
                    "p95_time_s": _percentile([r.time if r.revalidated and math.isfinite(r.time) else r.budget
                                               for r in recs], 95),
                    "median_recheck_time_s": _median([r.recheck_time for r in solved]),
                    "max_recheck_time_s": max((r.recheck_time for r in solved if math.isfinite(r.recheck_time)),
                                              default=None),
                    "median_ugv_path_length_m": _median([r.ugv_path_length for r in good]),
                    "median_ugv_length_ratio": _median([r.ugv_path_length / r.ugv_reference_length for r in good
                                                        if r.ugv_reference_length > 0]),
                    "ugv_length_ratios": sorted(round(r.ugv_path_length / r.ugv_reference_length, 4) for r in good
                                                if r.ugv_reference_length > 0
                                                and math.isfinite(r.ugv_path_length / r.ugv_reference_length)),
                }
        return summary


def _median(values: list[float]) -> float | None:
    v = [x for x in values if math.isfinite(x)]
    return statistics.median(v) if v else None


def _percentile(values: list[float], q: float) -> float | None:
    """``q``-th percentile (nearest rank) of the finite values, None without any."""
    v = sorted(x for x in values if math.isfinite(x))
    if not v:
        return None
    return v[min(len(v) - 1, max(0, math.ceil(q / 100.0 * len(v)) - 1))]


def _fmt(v: float) -> str:
    return "" if not math.isfinite(v) else repr(float(v))


def run_benchmark(problems: list[Problem], config: BenchmarkConfig, progress=None) -> BenchmarkResult:
    """Benchmark ``config.planners`` in ``config.modes`` on ``problems``; write logs, DB and plots.

    Args:
        problems: queries (see :mod:`tether_planner.problems`).
        config: what to run and where to write.
        progress: optional callable ``(done, total, text)`` for progress reports.
    """
    import ompl.tools as ot

    out = Path(config.out_dir)
    (out / "logs").mkdir(parents=True, exist_ok=True)
    records: list[RunRecord] = []
    logs: list[Path] = []
    t_start = time.perf_counter()
    total = len(problems) * len(config.modes)
    done = 0
    references: dict = {}
    for pi, prob in enumerate(problems):
        for mode in config.modes:
            aware = mode == "tether-aware"
            planning_checker = TeamChecker(prob.world, config.model, tether_aware=aware,
                                           check_ugv=prob.kind == "marsupial")
            truth = TeamChecker(prob.world, config.model, tether_aware=True, check_ugv=prob.kind == "marsupial")
            bundle = build_setup(planning_checker, prob.kind, parked_ugv=prob.ugv_start)
            ss = bundle.ss
            ss.setStartAndGoalStates(bundle.alloc(np.array(prob.ugv_start), np.array(prob.uav_start)),
                                     bundle.alloc(np.array(prob.ugv_goal), np.array(prob.uav_goal)))
            bundle.objective = make_objective(config.objective, bundle, first_solution=not config.optimize,
                                              weights=config.weights)
            ss.setOptimizationObjective(bundle.objective)
            ref_len = float("nan")
            if config.reference and prob.kind == "marsupial":
                ref = references.get(prob.name)
                if prob.name not in references:
                    ref = references[prob.name] = shortest_ground_path(truth, prob.ugv_start, prob.ugv_goal)
                ref_len = ref.length if ref is not None else float("nan")
            name = f"{prob.name}/{prob.kind}/{mode}"  # one token: OMPL's parser keeps the last word
            bench = ot.Benchmark(ss, name)
            for planner in config.planners:
                if planner not in PYTHON_PLANNERS:
                    bench.addPlannerAllocator(lambda si, p=planner: make_planner(p, si))
            extras: dict[str, list[dict[str, str]]] = {}

            def record(pname: str, solved: bool, t: float, path, _bundle=bundle, _truth=truth, _prob=prob,
                       _mode=mode, _extras=extras, _ref=ref_len) -> None:
                rec_extra = {"revalidated BOOLEAN": "0", "revalidation failure BOOLEAN": "0",
                             "max tether length REAL": "", "uav path length REAL": "",
                             "ugv path length REAL": "", "ugv reference length REAL": _fmt(_ref),
                             "recheck time REAL": ""}
                reason = "not solved"
                plen = tlen = glen = rtime = float("nan")
                ok = False
                if solved:
                    g, u = path_states(_bundle, path)
                    t_rv = time.perf_counter()
                    rv = revalidate_path(_truth, g, u)
                    rtime = time.perf_counter() - t_rv
                    glen = float(np.hypot(*np.diff(g[:, :2], axis=0).T).sum())
                    ok, reason = rv.ok, rv.reason
                    plen = float(np.linalg.norm(np.diff(u, axis=0), axis=1).sum())
                    tlen = rv.max_tether_length
                    rec_extra.update({"revalidated BOOLEAN": "1" if ok else "0",
                                      "revalidation failure BOOLEAN": "0" if ok else "1",
                                      "max tether length REAL": _fmt(tlen), "uav path length REAL": _fmt(plen),
                                      "ugv path length REAL": _fmt(glen), "recheck time REAL": _fmt(rtime)})
                _extras.setdefault(pname, []).append(rec_extra)
                records.append(RunRecord(problem=_prob.name, planner=pname, mode=_mode, solved=solved, time=t,
                                         revalidated=ok, revalidation_failure=solved and not ok, reason=reason,
                                         path_length=plen, max_tether_length=tlen, ugv_path_length=glen,
                                         ugv_reference_length=_ref, recheck_time=rtime,
                                         budget=float(config.time_budget)))

            def post_run(planner, run, _bundle=bundle) -> None:
                pname = _REQUESTED_NAME.get(planner.getName(), planner.getName())
                solved = bool(_bundle.ss.haveExactSolutionPath())
                t = float(run["time REAL"]) if "time REAL" in run else float("nan")
                record(pname, solved, t, _bundle.ss.getSolutionPath() if solved else None)

            bench.setPostRunEvent(post_run)
            req = ot.Request(float(config.time_budget), 4096.0, int(config.runs), 0.05, False, False,
                             bool(config.simplify))
            ompl_planners = [p for p in config.planners if p not in PYTHON_PLANNERS]
            t_exp = time.perf_counter()
            data = None
            if ompl_planners:
                bench.benchmark(req)
                data = bench.getRecordedExperimentData()
            manual = [_run_python_planner(p, bundle, prob, config, record) for p in config.planners
                      if p in PYTHON_PLANNERS]
            data = _ExperimentView(data, manual, name, config, time.perf_counter() - t_exp)
            path = out / "logs" / f"{pi:03d}-{prob.name}-{mode}.log"
            write_ompl_log(path, data, extras, {"mode": ("TEXT", mode), "kind": ("TEXT", prob.kind),
                                                "world": ("TEXT", prob.world.name)})
            logs.append(path)
            del bench, data, ss, post_run
            bundle.release()
            gc.collect()  # free the OMPL objects of this experiment now (cycles through C++ callbacks)
            done += 1
            if progress is not None:
                progress(done, total, name)
    db = out / "benchmark.db"
    make_database(db, logs)
    result = BenchmarkResult(records=records, logs=logs, database=db, plots=[],
                             wall_time=time.perf_counter() - t_start)
    if config.plots:
        result.plots = write_plots(result, out)
    return result


class _Props:
    """A run's or planner's properties as OMPL's bindings hand them (``to_dict()``)."""

    def __init__(self, d: dict) -> None:
        self._d = d

    def to_dict(self) -> dict:
        return dict(self._d)


@dataclass
class _ManualPlanner:
    """A Python planner's results in the shape of ``CompleteExperiment.planners[i]``."""

    name: str
    common: _Props
    runs: list
    progressPropertyNames: list = field(default_factory=list)   # noqa: N815 (OMPL's name)
    runsProgressData: list = field(default_factory=list)        # noqa: N815


class _ExperimentView:
    """OMPL's recorded experiment (or, with only Python planners, a stand-in) plus the Python planners."""

    def __init__(self, data, manual: list, name: str, config: BenchmarkConfig, duration: float) -> None:
        import datetime
        import platform

        self._data = data
        self.planners = (list(data.planners) if data is not None else []) + manual
        if data is None:
            self.name, self.host, self.startTime = name, platform.node(), datetime.datetime.now()   # noqa: N815
            self.setupInfo, self.cpuInfo, self.seed = "", "", 0                                   # noqa: N815
            self.maxTime, self.maxMem = float(config.time_budget), 4096.0                          # noqa: N815
            self.runCount, self.totalDuration = int(config.runs), duration                         # noqa: N815

    def __getattr__(self, item: str):
        return getattr(self._data, item)


#: OMPL's ``status ENUM`` values (ompl::base::PlannerStatus::StatusType).
_STATUS_TIMEOUT, _STATUS_EXACT = 4, 6


def _run_python_planner(pname: str, bundle, prob: Problem, config: BenchmarkConfig, record) -> _ManualPlanner:
    """Run a planner of :data:`~tether_planner.ompl_setup.PYTHON_PLANNERS` ``config.runs`` times on
    ``bundle``'s problem, recording OMPL's standard run properties (time, status, solution and
    simplified solution length and segments, simplification time) and calling ``record`` for the
    re-check. Simplification: OMPL's ``PathSimplifier`` with the setup's objective, at most 1 s."""
    import ompl.geometric as og

    bundle.ss.setup()
    goal = bundle.ss.getProblemDefinition().getGoal()
    runs = []
    for _ in range(int(config.runs)):
        t0 = time.perf_counter()
        path = ground_guided_path(bundle, np.array(prob.ugv_start), np.array(prob.uav_start),
                                  np.array(prob.ugv_goal), np.array(prob.uav_goal), float(config.time_budget))
        t = time.perf_counter() - t0
        solved = path is not None
        props = {"time REAL": repr(t), "solved BOOLEAN": int(solved),
                 "status ENUM": _STATUS_EXACT if solved else _STATUS_TIMEOUT,
                 "approximate solution BOOLEAN": 0, "correct solution BOOLEAN": int(solved and path.check())}
        if solved:
            props.update({"solution length REAL": repr(path.length()),
                          "solution segments INTEGER": path.getStateCount() - 1})
            if config.simplify:
                t1 = time.perf_counter()
                og.PathSimplifier(bundle.si, goal, bundle.objective).simplify(path, 1.0)
                props.update({"simplification time REAL": repr(time.perf_counter() - t1),
                              "simplified solution length REAL": repr(path.length()),
                              "simplified solution segments INTEGER": path.getStateCount() - 1,
                              "simplified correct solution BOOLEAN": int(path.check())})
        runs.append(_Props(props))
        record(pname, solved, t, path)
    return _ManualPlanner(name=f"geometric_{pname}", common=_Props({"repair_time": 1.0, "hover": 1.0}), runs=runs)


def write_ompl_log(path: Path, data, extras: dict[str, list[dict[str, str]]],
                   experiment_properties: dict[str, tuple[str, str]]) -> None:
    """Write a ``CompleteExperiment`` in OMPL's benchmark-log format with extra run properties.

    ``ompl.tools.Benchmark`` hands Python a copy of each run's properties, so extra per-run values
    (re-validation, tether length) cannot be added in the post-run event; this writer merges them.

    Args:
        path: log file to write.
        data: ``Benchmark.getRecordedExperimentData()``.
        extras: planner name (without ``geometric_``) -> one dict of ``"name TYPE": value`` per run.
        experiment_properties: ``name -> (SQL type, value)`` added to the experiment row.
    """
    lines: list[str] = []
    lines.append("OMPL version 2.0.1" if not _ompl_version() else f"OMPL version {_ompl_version()}")
    lines.append(f"Experiment {data.name}")
    lines.append(f"{len(experiment_properties)} experiment properties")
    for k, (typ, v) in experiment_properties.items():
        lines.append(f"{k} {typ} = {v}")
    lines.append(f"Running on {data.host}")
    lines.append(f"Starting at {data.startTime.strftime('%Y-%m-%d %H:%M:%S')}")
    lines.append("<<<|")
    lines.append(data.setupInfo.rstrip("\n"))
    lines.append("|>>>")
    lines.append("<<<|")
    lines.append(data.cpuInfo.rstrip("\n"))
    lines.append("|>>>")
    lines.append(f"{data.seed} is the random seed")
    lines.append(f"{data.maxTime} seconds per run")
    lines.append(f"{data.maxMem} MB per run")
    lines.append(f"{data.runCount} runs per planner")
    lines.append(f"{data.totalDuration} seconds spent to collect the data")
    lines.append("1 enum type")
    lines.append(_STATUS_ENUM)
    lines.append(f"{len(data.planners)} planners")
    for pl in data.planners:
        lines.append(pl.name)
        common = pl.common.to_dict()
        lines.append(f"{len(common)} common properties")
        for k in sorted(common):
            lines.append(f"{k} = {common[k]}")
        short = pl.name.split("_", 1)[1] if pl.name.startswith("geometric_") else pl.name
        short = _REQUESTED_NAME.get(short, short)
        runs = [r.to_dict() for r in pl.runs]
        ext = extras.get(short, [])
        for i, r in enumerate(runs):
            if i < len(ext):
                r.update(ext[i])
        names = sorted({k for r in runs for k in r})
        lines.append(f"{len(names)} properties for each run")
        lines.extend(names)
        lines.append(f"{len(runs)} runs")
        for r in runs:
            lines.append("".join(f"{r.get(k, '')}; " for k in names))
        prog_names = list(pl.progressPropertyNames)
        prog = pl.runsProgressData
        if prog_names and prog:
            lines.append(f"{len(prog_names)} progress properties for each run")
            lines.extend(prog_names)
            lines.append(f"{len(prog)} runs")
            for series in prog:
                lines.append("".join("".join(f"{sample.get(k, '')}," for k in prog_names) + ";" for sample in series))
        lines.append(".")
    path.write_text("\n".join(lines) + "\n")


def _ompl_version() -> str:
    try:
        from importlib.metadata import version

        return version("ompl")
    except Exception:
        return ""


def make_database(db: Path, logs: list[Path]) -> Path:
    """Turn OMPL logs into Planner Arena's SQLite database with OMPL's own ``ompl_benchmark_statistics``
    code (``readBenchmarkLog`` then ``computeViews``), replacing ``db``."""
    from ompl.tools import computeViews, readBenchmarkLog

    db = Path(db)
    if db.exists():
        db.unlink()
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):  # the OMPL script prints one line per log and planner
        readBenchmarkLog(str(db), [str(p) for p in logs], False)
        computeViews(str(db), False)
    LOG.debug("%s", buf.getvalue())
    return db


def database_summary(db: Path) -> dict:
    """Experiments and run counts in a benchmark database (for checks and tests)."""
    with contextlib.closing(sqlite3.connect(str(db))) as conn:
        exps = conn.execute("SELECT id, name, mode, kind, world FROM experiments ORDER BY id").fetchall()
        planners = [r[0] for r in conn.execute("SELECT DISTINCT name FROM plannerConfigs ORDER BY name")]
        runs = conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    return {"experiments": [{"id": e[0], "name": e[1], "mode": e[2], "kind": e[3], "world": e[4]} for e in exps],
            "planners": planners, "runs": runs}


def write_plots(result: BenchmarkResult, out: Path) -> list[Path]:
    """PNG plots: success rate, time to first solution, path length, tether length used."""
    os.environ.setdefault("MPLBACKEND", "Agg")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    summary = result.summary()
    planners = list(summary)
    modes = [m for m in MODES if any(m in summary[p] for p in planners)]
    colors = {"tether-aware": "tab:blue", "baseline": "tab:orange"}
    paths: list[Path] = []
    width = 0.8 / max(len(modes), 1)
    x = np.arange(len(planners))

    fig, ax = plt.subplots(figsize=(7, 4))
    for i, mode in enumerate(modes):
        solved = [summary[p].get(mode, {}).get("solved_rate", 0.0) * 100 for p in planners]
        good = [summary[p].get(mode, {}).get("success_rate", 0.0) * 100 for p in planners]
        pos = x + (i - (len(modes) - 1) / 2) * width
        ax.bar(pos, solved, width, color=colors.get(mode), alpha=0.35, label=f"{mode}: solved")
        ax.bar(pos, good, width, color=colors.get(mode), label=f"{mode}: solved and tether-valid")
    ax.set_xticks(x, planners)
    ax.set_ylabel("runs [%]")
    ax.set_ylim(0, 105)
    ax.set_title(f"Success rate ({len(result.records) // max(len(planners) * len(modes), 1)} runs per planner and mode)")
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    paths.append(out / "success_rate.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    def box(metric: str, attr: str, ylabel: str, title: str, only_good: bool, fname: str, log: bool = False) -> None:
        fig, ax = plt.subplots(figsize=(7, 4))
        for i, mode in enumerate(modes):
            data, pos = [], []
            for j, p in enumerate(planners):
                vals = [getattr(r, attr) for r in result.records if r.planner == p and r.mode == mode and r.solved
                        and (r.revalidated or not only_good) and math.isfinite(getattr(r, attr))]
                data.append(vals if vals else [float("nan")])
                pos.append(j + (i - (len(modes) - 1) / 2) * width)
            bp = ax.boxplot(data, positions=pos, widths=width * 0.9, patch_artist=True, showfliers=True)
            for patch in bp["boxes"]:
                patch.set_facecolor(colors.get(mode, "gray"))
                patch.set_alpha(0.6)
            ax.plot([], [], color=colors.get(mode), label=mode, linewidth=6, alpha=0.6)
        ax.set_xticks(x, planners)
        ax.set_ylabel(ylabel)
        if log:
            ax.set_yscale("log")
        ax.set_title(title)
        ax.legend(fontsize=8)
        fig.tight_layout()
        paths.append(out / fname)
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)

    box("time", "time", "time [s]", "Time to first solution (solved runs)", False, "time_to_first_solution.png",
        log=True)
    box("path", "path_length", "UAV path length [m]", "Path length (solved, tether-valid)", True, "path_length.png")
    box("tether", "max_tether_length", "max paid-out tether [m]", "Tether length used (solved, tether-valid)",
        True, "tether_length.png")
    return paths
