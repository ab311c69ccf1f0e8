"""Planner benchmarking with OMPL's own machinery: ``ompl.tools.Benchmark`` runs the planners,
logs are written in OMPL's benchmark-log format, and OMPL's ``ompl_benchmark_statistics`` code
(``ompl.tools.readBenchmarkLog`` / ``computeViews``, shipped in the wheel) turns them into the
SQLite database Planner Arena opens.

One task per (problem, mode, planner, run), seeded (:func:`task_seed`), run serially or on Dask
(:mod:`marsupial_core.distributed`) with the same answers; the tasks' results are merged into one
OMPL log per (problem, mode), and all logs are one experiment (one name, ``BenchmarkConfig.name``)
with the experiment parameters ``mode``, ``problem``, ``kind`` and ``world``: Planner Arena shows one
problem whose parameters it filters or groups by (``mode``: "all (separate)" sets tether-aware
against baseline). Each log carries the standard OMPL run properties plus, per run, the results of
the dense independent re-check
(:mod:`tether_planner.revalidate`) of the path the planner returned:

- ``revalidated BOOLEAN``: 1 when solved and the path passes the re-check, 0 otherwise;
- ``revalidation failure BOOLEAN``: 1 when the planner reported an exact solution that fails it;
- ``max tether length REAL`` [m] and ``uav path length REAL`` [m] of the returned path;
- ``ugv path length REAL`` [m], ``ugv reference length REAL`` [m] (the UGV's shortest ground path,
  with ``reference``) and ``recheck time REAL`` [s] (wall time of the dense re-check);
- experiment properties ``mode``, ``problem``, ``kind`` and ``world``.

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
                                     make_planner, path_lengths, path_states)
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
        seed: base of every run's OMPL seed (:func:`task_seed`).
        name: the experiment's name in the logs and the database (one word).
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
    seed: int = 1
    name: str = "marsupial-benchmark"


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
    failures: list = field(default_factory=list)
    where: str = "serial"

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


#: Columns of the ``runs`` table that measure time or memory of this process and so differ between
#: two runs of the same seeded benchmark (serial or on Dask); everything else is reproducible for the
#: single-threaded planners (PRM and PRM* grow their roadmap in a second thread: their counts vary).
TIMING_RUN_COLUMNS: tuple[str, ...] = ("time", "memory", "simplification_time", "recheck_time")
#: Columns of the ``experiments`` table that describe when, where and how fast the benchmark ran
#: (``setup`` holds OMPL's sampling speed of the state space).
TIMING_EXPERIMENT_COLUMNS: tuple[str, ...] = ("totaltime", "date", "hostname", "cpuinfo", "setup")


@dataclass(frozen=True)
class PlannerTask:
    """One unit of work: one run of one planner on one problem in one mode, with its OMPL seed."""

    problem_index: int
    problem: Problem
    mode: str
    planner: str
    run: int
    seed: int

    @property
    def key(self) -> str:
        """Unique task name (Dask key)."""
        return f"plan-{self.problem_index:03d}-{self.problem.name}-{self.mode}-{self.planner}-{self.run}"

    def describe(self) -> dict:
        """The inputs, for a failure report."""
        return {"problem": self.problem.name, "world": self.problem.world.name, "kind": self.problem.kind,
                "mode": self.mode, "planner": self.planner, "run": self.run, "seed": self.seed}


@dataclass
class PlannerTaskResult:
    """What one :class:`PlannerTask` returns (plain Python: it travels back from a Dask worker).

    ``properties`` holds OMPL's run properties (``"name TYPE": value``) with the re-check's merged in.
    """

    problem_index: int
    mode: str
    planner: str
    run: int
    ompl_name: str
    common: dict
    properties: dict
    progress_names: list
    progress: list
    record: RunRecord
    setup_info: str
    cpu_info: str
    host: str
    duration: float


def task_seed(base_seed: int, problem_index: int, problem_name: str, mode: str, planner: str, run: int) -> int:
    """OMPL seed of one task (1 .. 2**32 - 1), the same wherever and in whatever order it runs."""
    import zlib

    text = f"{base_seed}|{problem_index}|{problem_name}|{mode}|{planner}|{run}"
    return zlib.crc32(text.encode()) or 1


def make_tasks(problems: list[Problem], config: BenchmarkConfig) -> list[PlannerTask]:
    """The benchmark's tasks in serial order: problem, mode, planner, run."""
    return [PlannerTask(pi, prob, mode, planner, run, task_seed(config.seed, pi, prob.name, mode, planner, run))
            for pi, prob in enumerate(problems) for mode in config.modes for planner in config.planners
            for run in range(int(config.runs))]


_REFERENCES: dict = {}
_PROCESS_READY = False


def _prepare_process() -> None:
    """Once per process: OMPL's console output limited to errors, and nanobind's reference-leak
    report at interpreter exit (cycles between OMPL objects and Python callbacks, harmless then)
    kept off the terminal; ``MARSUPIAL_SHOW_NANOBIND_LEAKS=1`` keeps it."""
    global _PROCESS_READY
    if _PROCESS_READY:
        return
    import atexit
    import sys

    from tether_planner.ompl_setup import quiet_ompl

    quiet_ompl()
    if os.environ.get("MARSUPIAL_SHOW_NANOBIND_LEAKS", "") not in ("1", "true", "yes"):
        def mute_stderr_at_exit() -> None:
            try:
                sys.stderr.flush()
                fd = os.open(os.devnull, os.O_WRONLY)
                os.dup2(fd, 2)   # nanobind reports after the atexit handlers, on fd 2
            except OSError:
                pass

        atexit.register(mute_stderr_at_exit)
    _PROCESS_READY = True


def _seed_ompl(seed: int) -> None:
    """Seed OMPL's seed generator, so the RNGs allocated next (planner, samplers, simplifier) draw the
    same numbers in any process. OMPL reseeds even after its first RNG but complains on the error
    level that determinism is then not guaranteed: it is, for the objects created afterwards."""
    import ompl.util as ou

    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    try:
        ou.RNG.setSeed(int(seed))
    finally:
        ou.setLogLevel(ou.LogLevel.LOG_ERROR)


def _reference_length(prob: Problem, truth: TeamChecker, config: BenchmarkConfig) -> float:
    if not (config.reference and prob.kind == "marsupial"):
        return float("nan")
    key = (prob.name, prob.world.name, prob.ugv_start, prob.ugv_goal, repr(config.model))
    if key not in _REFERENCES:
        _REFERENCES[key] = shortest_ground_path(truth, prob.ugv_start, prob.ugv_goal)
    ref = _REFERENCES[key]
    return ref.length if ref is not None else float("nan")


def run_planner_task(task: PlannerTask, config: BenchmarkConfig) -> PlannerTaskResult:
    """Run one task (module level: Dask workers import it): build the problem's OMPL setup, seed
    OMPL, run the planner once with ``ompl.tools.Benchmark`` (or the Python planner), re-check the
    path densely, and return OMPL's run properties with the re-check's."""
    import platform

    import ompl.tools as ot

    _prepare_process()
    prob = task.problem
    aware = task.mode == "tether-aware"
    t_task = time.perf_counter()
    _seed_ompl(task.seed)
    planning_checker = TeamChecker(prob.world, config.model, tether_aware=aware, check_ugv=prob.kind == "marsupial")
    truth = TeamChecker(prob.world, config.model, tether_aware=True, check_ugv=prob.kind == "marsupial")
    ref_len = _reference_length(prob, truth, config)
    bundle = build_setup(planning_checker, prob.kind, parked_ugv=prob.ugv_start)
    ss = bundle.ss
    ss.setStartAndGoalStates(bundle.alloc(np.array(prob.ugv_start), np.array(prob.uav_start)),
                             bundle.alloc(np.array(prob.ugv_goal), np.array(prob.uav_goal)))
    bundle.objective = make_objective(config.objective, bundle, first_solution=not config.optimize,
                                      weights=config.weights)
    ss.setOptimizationObjective(bundle.objective)
    captured: dict = {}

    def record(pname: str, solved: bool, t: float, path) -> None:
        rec_extra = {"revalidated BOOLEAN": "0", "revalidation failure BOOLEAN": "0",
                     "max tether length REAL": "", "uav path length REAL": "",
                     "ugv path length REAL": "", "ugv reference length REAL": _fmt(ref_len),
                     "recheck time REAL": ""}
        reason = "not solved"
        plen = tlen = glen = rtime = float("nan")
        ok = False
        if solved:
            g, u = path_states(bundle, path)
            t_rv = time.perf_counter()
            # with the planned length (--length-rule planned) the path's own lengths are re-checked
            rv = revalidate_path(truth, g, u, lengths=path_lengths(bundle, path))
            rtime = time.perf_counter() - t_rv
            glen = float(np.hypot(*np.diff(g[:, :2], axis=0).T).sum())
            ok, reason = rv.ok, rv.reason
            plen = float(np.linalg.norm(np.diff(u, axis=0), axis=1).sum())
            tlen = rv.max_tether_length
            rec_extra.update({"revalidated BOOLEAN": "1" if ok else "0",
                              "revalidation failure BOOLEAN": "0" if ok else "1",
                              "max tether length REAL": _fmt(tlen), "uav path length REAL": _fmt(plen),
                              "ugv path length REAL": _fmt(glen), "recheck time REAL": _fmt(rtime)})
        captured["extra"] = rec_extra
        captured["record"] = RunRecord(problem=prob.name, planner=pname, mode=task.mode, solved=solved, time=t,
                                       revalidated=ok, revalidation_failure=solved and not ok, reason=reason,
                                       path_length=plen, max_tether_length=tlen, ugv_path_length=glen,
                                       ugv_reference_length=ref_len, recheck_time=rtime,
                                       budget=float(config.time_budget))

    if task.planner in PYTHON_PLANNERS:
        from dataclasses import replace

        manual = _run_python_planner(task.planner, bundle, prob, replace(config, runs=1), record)
        ompl_name, common, props = manual.name, manual.common.to_dict(), manual.runs[0].to_dict()
        prog_names, prog = [], []
        setup_info, cpu_info, host = "", "", platform.node()
    else:
        bench = ot.Benchmark(ss, _one_token(config.name))
        bench.addPlannerAllocator(lambda si, p=task.planner: make_planner(p, si))

        def post_run(planner, run) -> None:
            pname = _REQUESTED_NAME.get(planner.getName(), planner.getName())
            solved = bool(bundle.ss.haveExactSolutionPath())
            t = float(run["time REAL"]) if "time REAL" in run else float("nan")
            record(pname, solved, t, bundle.ss.getSolutionPath() if solved else None)

        bench.setPostRunEvent(post_run)
        stand_in = _skip_setup_sampling(bench, bundle)
        bench.benchmark(ot.Request(float(config.time_budget), 4096.0, 1, 0.05, False, False, bool(config.simplify)))
        data = bench.getRecordedExperimentData()
        pl = data.planners[0]
        ompl_name, common, props = pl.name, pl.common.to_dict(), pl.runs[0].to_dict()
        prog_names = list(pl.progressPropertyNames)
        prog = [[dict(sample) for sample in series] for series in pl.runsProgressData]
        setup_info, cpu_info, host = _note_skipped_sampling(str(data.setupInfo)), str(data.cpuInfo), str(data.host)
        del bench, data, pl, post_run, stand_in
    props = {k: str(v) for k, v in props.items()}
    props.update(captured["extra"])
    rec = captured["record"]
    del ss, record
    bundle.release()
    gc.collect()  # free this task's OMPL objects now (cycles through C++ callbacks)
    return PlannerTaskResult(problem_index=task.problem_index, mode=task.mode, planner=task.planner, run=task.run,
                             ompl_name=ompl_name, common={k: str(v) for k, v in common.items()}, properties=props,
                             progress_names=prog_names, progress=prog, record=rec, setup_info=setup_info,
                             cpu_info=cpu_info, host=host, duration=time.perf_counter() - t_task)


#: the lines of OMPL's setup report that sample the validity checks (1000 states, 1000 motions)
_SAMPLED_SETUP_LINES = ("probability of valid states", "average length of a valid motion")


def _skip_setup_sampling(bench, bundle):
    """Keep ``Benchmark.benchmark`` from sampling 1000 states and motions through the Python
    validity checks for its setup report (about 1 s per call here, more than most runs take): the
    checks answer "valid" until the planner-switch event, which OMPL calls after the report and
    before the planner's setup and runs, and which puts the real checks back. The two sampled lines
    of the report are then marked as not sampled (:func:`_note_skipped_sampling`). Returns what
    must stay alive until the benchmark returns."""
    import ompl.base as ob

    class AllValid(ob.MotionValidator):
        def checkMotion(self, s1, s2, *last_valid) -> bool:  # noqa: N802 (OMPL's name)
            return True

    stand_in = AllValid(bundle.si)
    real_validity, real_motion = bundle.validity, bundle.motion_validator
    bundle.ss.setStateValidityChecker(lambda state: True)
    bundle.si.setMotionValidator(stand_in)

    def restore(planner) -> None:
        bundle.ss.setStateValidityChecker(real_validity)
        bundle.si.setMotionValidator(real_motion)

    bench.setPlannerSwitchEvent(restore)
    return stand_in, restore


def _note_skipped_sampling(setup_info: str) -> str:
    lines = []
    for line in setup_info.splitlines():
        key = line.strip().lstrip("- ").split(":", 1)[0]
        lines.append(f"  - {key}: not sampled (the benchmark skips it: Python validity checks)"
                     if key in _SAMPLED_SETUP_LINES else line)
    return "\n".join(lines) + ("\n" if setup_info.endswith("\n") else "")


def _one_token(name: str) -> str:
    """OMPL's log parser keeps the last word of the experiment's name: make it one word."""
    return "-".join(str(name).split()) or "marsupial-benchmark"


def run_benchmark(problems: list[Problem], config: BenchmarkConfig, progress=None, workers: int | None = None,
                  scheduler: str | None = None) -> BenchmarkResult:
    """Benchmark ``config.planners`` in ``config.modes`` on ``problems``; write logs, DB and plots.

    One task per (problem, mode, planner, run), seeded by :func:`task_seed`, run here in order or on
    Dask (``workers``: an embedded ``LocalCluster`` of that many processes; ``scheduler``: an
    existing cluster's address); the results are merged in the serial order into one OMPL log per
    (problem, mode), all of them one experiment (``config.name``) whose parameters ``mode``,
    ``problem``, ``world`` and ``kind`` Planner Arena filters and groups by. The database equals the
    serial run's apart from :data:`TIMING_RUN_COLUMNS` and :data:`TIMING_EXPERIMENT_COLUMNS`.

    Args:
        problems: queries (see :mod:`tether_planner.problems`).
        config: what to run and where to write.
        progress: optional callable ``(done, total, text)`` for progress reports.
        workers: worker processes of an embedded Dask ``LocalCluster`` (None: serial).
        scheduler: address of an existing Dask scheduler (excludes ``workers``).

    Raises:
        ValueError: bad ``workers``/``scheduler``.
        marsupial_core.distributed.DistributedSetupError: the cluster cannot be started or reached.
    """
    import datetime
    import platform

    from marsupial_core.distributed import TaskRunner

    _prepare_process()
    out = Path(config.out_dir)
    (out / "logs").mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    started = datetime.datetime.now()
    tasks = make_tasks(problems, config)
    with TaskRunner(workers=workers, scheduler=scheduler, name="bench-planners") as runner:
        batch = runner.map(run_planner_task, tasks, keys=[t.key for t in tasks], describe=PlannerTask.describe,
                           progress=progress, extra_args=(config,))
    by_task = {(r.problem_index, r.mode, r.planner, r.run): r for r in batch.values}
    records: list[RunRecord] = []
    logs: list[Path] = []
    for pi, prob in enumerate(problems):
        for mode in config.modes:
            group = [by_task[(pi, mode, p, k)] for p in config.planners for k in range(int(config.runs))
                     if (pi, mode, p, k) in by_task]
            if not group:
                continue
            records.extend(r.record for r in group)
            planners = []
            for p in config.planners:
                runs = [r for r in group if r.planner == p]
                if not runs:
                    continue
                planners.append(_ManualPlanner(name=runs[0].ompl_name, common=_Props(runs[0].common),
                                               runs=[_Props(r.properties) for r in runs],
                                               progressPropertyNames=runs[0].progress_names,
                                               runsProgressData=[s for r in runs for s in r.progress]))
            first = group[0]
            view = _MergedExperiment(name=_one_token(config.name), host=first.host or platform.node(),
                                     startTime=started, setupInfo=first.setup_info, cpuInfo=first.cpu_info,
                                     seed=int(config.seed), maxTime=float(config.time_budget), maxMem=4096.0,
                                     runCount=int(config.runs), totalDuration=sum(r.duration for r in group),
                                     planners=planners)
            path = out / "logs" / f"{pi:03d}-{prob.name}-{mode}.log"
            write_ompl_log(path, view, {}, {"mode": ("TEXT", mode), "problem": ("TEXT", prob.name),
                                            "kind": ("TEXT", prob.kind), "world": ("TEXT", prob.world.name)})
            logs.append(path)
    db = out / "benchmark.db"
    make_database(db, logs)
    result = BenchmarkResult(records=records, logs=logs, database=db, plots=[],
                             wall_time=time.perf_counter() - t_start, failures=batch.failures, where=batch.where)
    if config.plots and records:
        result.plots = write_plots(result, out)
    return result


@dataclass
class _MergedExperiment:
    """The header of one (problem, mode) log merged from its tasks (``CompleteExperiment``'s fields)."""

    name: str
    host: str
    startTime: object      # noqa: N815 (OMPL's names)
    setupInfo: str         # noqa: N815
    cpuInfo: str           # noqa: N815
    seed: int
    maxTime: float         # noqa: N815
    maxMem: float          # noqa: N815
    runCount: int          # noqa: N815
    totalDuration: float   # noqa: N815
    planners: list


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
        exps = conn.execute("SELECT id, name, mode, problem, kind, world FROM experiments ORDER BY id").fetchall()
        planners = [r[0] for r in conn.execute("SELECT DISTINCT name FROM plannerConfigs ORDER BY name")]
        runs = conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    return {"experiments": [{"id": e[0], "name": e[1], "mode": e[2], "problem": e[3], "kind": e[4], "world": e[5]}
                            for e in exps],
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


def comparable_database(db: Path) -> dict:
    """The database's tables without the columns that measure time or memory
    (:data:`TIMING_RUN_COLUMNS`, :data:`TIMING_EXPERIMENT_COLUMNS`, the ``progress`` table, sampled
    on a clock): two runs of one seeded benchmark, serial or on Dask, give equal dictionaries.

    Returns ``{table: [row tuples in id order]}`` with the column names under ``"<table>.columns"``.
    """
    drop = {"runs": set(TIMING_RUN_COLUMNS), "experiments": set(TIMING_EXPERIMENT_COLUMNS)}
    out: dict = {}
    with contextlib.closing(sqlite3.connect(str(db))) as conn:
        for table in ("experiments", "plannerConfigs", "enums", "runs"):
            cols = [r[1] for r in conn.execute(f"PRAGMA table_info({table})")]
            keep = [c for c in cols if c not in drop.get(table, ())]
            order = "id" if "id" in cols else ", ".join(keep)
            out[f"{table}.columns"] = keep
            out[table] = conn.execute(f"SELECT {', '.join(chr(34) + c + chr(34) for c in keep)} FROM {table} "
                                      f"ORDER BY {order}").fetchall()
    return out
