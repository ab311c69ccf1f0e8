"""Multi-team planner benchmark: ``marsupial bench planners --teams N``.

Random ``N``-team problems in a world (default the cluttered one), planned in three modes:

- ``"tether-aware"``: the joint planner (:func:`tether_planner.teams.plan_teams`, ``mode="joint"``), run
  by ``ompl.tools.Benchmark`` on the joint ``SimpleSetup``;
- ``"sequential"``: one team after the other, the others parked (``plan_teams(mode="sequential")``);
- ``"auto"``: the joint search for the whole budget, the best measured (``plan_teams(mode="auto")``);
- ``"baseline"``: the same joint space without any tether rule (tether-unaware), also by OMPL's Benchmark;
- ``"one-at-a-time"``: every team planned alone (tether-aware, ignoring the other teams) and started
  together (run here, written into the same logs).

Every solved run is re-checked by :func:`~tether_planner.team_recheck.recheck_teams`; a run succeeds when
it is solved within the budget and the re-check passes (no world contact, **no tether crossing**, no
contact between teams). OMPL logs and the Planner Arena database are written with
:mod:`tether_planner.benchmark`'s writers; each run also carries ``tether crossings INTEGER``,
``team contacts INTEGER``, ``revalidated BOOLEAN``, ``revalidation failure BOOLEAN``, ``recheck time REAL``
and ``min tether distance REAL``; the experiment carries ``mode``, ``kind`` (``teams<N>``) and ``world``.
"""

from __future__ import annotations

import gc
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tether_planner.benchmark import (BenchmarkResult, RunRecord, _ManualPlanner, _Props, make_database,
                                      write_ompl_log, write_plots, _fmt, _REQUESTED_NAME)
from tether_planner.ompl_setup import make_planner
from tether_planner.options import TeamModel
from tether_planner.problems import random_query
from tether_planner.team_recheck import recheck_teams
from tether_planner.team_rules import InterTeamRules, MultiTeamChecker
from tether_planner.teams import (SIMPLIFY_TIME_PER_TEAM, TeamSpec, _JointBundle, _scale_range, choose_team_goals,
                                  plan_teams, shortcut_path)
from tether_planner.world import World

TEAM_BENCH_MODES: tuple[str, ...] = ("tether-aware", "sequential", "auto", "baseline", "one-at-a-time")


class _ExperimentView:
    """OMPL's recorded experiment (or, with only the Python-side modes, a stand-in header) plus the
    Python-side planners, in the shape :func:`~tether_planner.benchmark.write_ompl_log` writes."""

    def __init__(self, data, manual: list, name: str, config, duration: float) -> None:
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


#: Modes run through :func:`~tether_planner.teams.plan_teams` here (not by ``ompl.tools.Benchmark``).
_MANUAL_MODES = {"sequential": "sequential", "auto": "auto", "one-at-a-time": "one-at-a-time"}
_STATUS_TIMEOUT, _STATUS_EXACT = 4, 6


@dataclass(frozen=True)
class TeamProblem:
    """One multi-team query: the teams' specs (UGV goals chosen) in a world."""

    name: str
    world: World
    specs: tuple[TeamSpec, ...]


@dataclass
class TeamRunRecord(RunRecord):
    """A run with the joint re-check's counts."""

    crossings: int = 0
    contacts: int = 0
    min_tether_distance: float = float("nan")


@dataclass
class TeamBenchmarkConfig:
    """What to run (see :class:`tether_planner.benchmark.BenchmarkConfig` for the shared fields)."""

    planners: tuple[str, ...] = ("RRTConnect",)
    modes: tuple[str, ...] = TEAM_BENCH_MODES
    runs: int = 1
    time_budget: float = 2.0
    out_dir: Path = Path("bench-planners")
    model: TeamModel = field(default_factory=TeamModel)
    rules: InterTeamRules = field(default_factory=InterTeamRules)
    plots: bool = True


def random_team_problem(world: World, teams: int, seed: int, model: TeamModel | None = None,
                        rules: InterTeamRules | None = None, attempts: int = 50, name: str | None = None
                        ) -> TeamProblem | None:
    """``teams`` random team queries in ``world`` (each as :func:`~tether_planner.problems.random_query`:
    UGV at a random valid pose, UAV 1 m above its reel, UAV goal at least 2 m away), redrawn until the
    joint start is valid and joint UGV goals exist (:func:`~tether_planner.teams.choose_team_goals`);
    None after ``attempts`` draws."""
    model = model or TeamModel()
    rng = np.random.default_rng(seed)
    checker = MultiTeamChecker(world, teams, model, rules=rules)
    for _ in range(attempts):
        specs = []
        for k in range(teams):
            p = random_query(world, int(rng.integers(1 << 31)), "marsupial", model)
            if p is None:
                break
            specs.append(TeamSpec(f"team{k + 1}", p.ugv_start, p.uav_start, p.uav_goal))
        if len(specs) < teams:
            continue
        g0 = np.array([s.ugv_start for s in specs])
        u0 = np.array([s.uav_start for s in specs])
        if checker.reasons(g0[None], u0[None])[0] != 0:
            continue
        goals, _ = choose_team_goals(checker, specs, seed=int(rng.integers(1 << 31)))
        if goals is None:
            continue
        specs = [TeamSpec(s.name, s.ugv_start, s.uav_start, s.uav_goal, tuple(float(x) for x in gl))
                 for s, gl in zip(specs, goals)]
        return TeamProblem(name or f"{world.name}-t{teams}-s{seed}", world, tuple(specs))
    return None


def make_team_problems(worlds: list[World], teams: int, queries_per_world: int, seed: int,
                       model: TeamModel | None = None, rules: InterTeamRules | None = None) -> list[TeamProblem]:
    """``queries_per_world`` random ``teams``-team problems in each world, reproducible from ``seed``."""
    rng = np.random.default_rng(seed)
    out = []
    for w in worlds:
        for q in range(queries_per_world):
            p = random_team_problem(w, teams, int(rng.integers(1 << 31)), model, rules, name=f"{w.name}-t{teams}-q{q}")
            if p is not None:
                out.append(p)
    return out


def run_team_benchmark(problems: list[TeamProblem], config: TeamBenchmarkConfig, progress=None) -> BenchmarkResult:
    """Benchmark ``config.planners`` in ``config.modes`` on ``problems``; write logs, DB and plots
    (:class:`~tether_planner.benchmark.BenchmarkResult`; its records are :class:`TeamRunRecord`)."""
    import ompl.tools as ot

    out = Path(config.out_dir)
    (out / "logs").mkdir(parents=True, exist_ok=True)
    records: list[RunRecord] = []
    logs: list[Path] = []
    t_start = time.perf_counter()
    total = len(problems) * len(config.modes)
    done = 0
    for pi, prob in enumerate(problems):
        n = len(prob.specs)
        g0 = np.array([s.ugv_start for s in prob.specs], dtype=float)
        u0 = np.array([s.uav_start for s in prob.specs], dtype=float)
        g1 = np.array([s.ugv_goal for s in prob.specs], dtype=float)
        u1 = np.array([s.uav_goal for s in prob.specs], dtype=float)
        names = [s.name for s in prob.specs]
        for mode in config.modes:
            name = f"{prob.name}/teams{n}/{mode}"
            extras: dict[str, list[dict[str, str]]] = {}

            def record(pname: str, solved: bool, t: float, g, u, _prob=prob, _mode=mode, _extras=extras) -> None:
                ext = {"revalidated BOOLEAN": "0", "revalidation failure BOOLEAN": "0", "tether crossings INTEGER": "",
                       "team contacts INTEGER": "", "recheck time REAL": "", "min tether distance REAL": "",
                       "uav path length REAL": "", "max tether length REAL": ""}
                rec = TeamRunRecord(problem=_prob.name, planner=pname, mode=_mode, solved=solved, time=t,
                                    revalidated=False, revalidation_failure=False, reason="not solved",
                                    path_length=float("nan"), max_tether_length=float("nan"),
                                    budget=float(config.time_budget))
                if solved:
                    t_rv = time.perf_counter()
                    rc = recheck_teams(_prob.world, g, u, config.model, names=names)
                    rec.recheck_time = time.perf_counter() - t_rv
                    rec.revalidated, rec.revalidation_failure, rec.reason = rc.ok, not rc.ok, rc.reason
                    rec.crossings, rec.contacts = rc.crossings, rc.contacts
                    rec.min_tether_distance = rc.min_tether_distance
                    rec.path_length = float(sum(np.linalg.norm(np.diff(u[:, i], axis=0), axis=1).sum() for i in range(n)))
                    chk = MultiTeamChecker(_prob.world, n, config.model).team
                    rec.max_tether_length = float(max(chk.tether_lengths(chk.reel_positions(g[:, i]), u[:, i]).max()
                                                      for i in range(n)))
                    ext.update({"revalidated BOOLEAN": "1" if rc.ok else "0",
                                "revalidation failure BOOLEAN": "0" if rc.ok else "1",
                                "tether crossings INTEGER": str(rc.crossings), "team contacts INTEGER": str(rc.contacts),
                                "recheck time REAL": _fmt(rec.recheck_time),
                                "min tether distance REAL": _fmt(rc.min_tether_distance),
                                "uav path length REAL": _fmt(rec.path_length),
                                "max tether length REAL": _fmt(rec.max_tether_length)})
                _extras.setdefault(pname, []).append(ext)
                records.append(rec)

            t_exp = time.perf_counter()
            if mode in _MANUAL_MODES:
                manual = [_run_manual(p, _MANUAL_MODES[mode], prob, config, record) for p in config.planners]
                data = _ExperimentView(None, manual, name, config, time.perf_counter() - t_exp)
                bundle = None
            else:
                checker = MultiTeamChecker(prob.world, n, config.model, tether_aware=mode == "tether-aware",
                                           rules=config.rules)
                bundle = _JointBundle(checker)
                ss = bundle.ss
                ss.setStartAndGoalStates(bundle.alloc(g0, u0), bundle.alloc(g1, u1))
                bench = ot.Benchmark(ss, name)
                for planner in config.planners:
                    bench.addPlannerAllocator(lambda si, p=planner, _b=bundle, _n=n: _alloc(p, si, _b, _n))

                def post_run(planner, run, _bundle=bundle, _checker=checker) -> None:
                    pname = _REQUESTED_NAME.get(planner.getName(), planner.getName())
                    solved = bool(_bundle.ss.haveExactSolutionPath())
                    t = float(run["time REAL"]) if "time REAL" in run else float("nan")
                    g = u = None
                    if solved:
                        g, u = _bundle.path_arrays(_bundle.ss.getSolutionPath())
                        g, u = shortcut_path(_checker, g, u, time.monotonic() + SIMPLIFY_TIME_PER_TEAM * n)
                    record(pname, solved, t, g, u)

                bench.setPostRunEvent(post_run)
                # OMPL's simplifier runs a full pass whatever its limit (seconds here): the post-run event
                # shortcuts each path instead, with the same joint motion validator
                req = ot.Request(float(config.time_budget), 4096.0, int(config.runs), 0.05, False, False, False)
                bench.benchmark(req)
                data = bench.getRecordedExperimentData()
                data = _ExperimentView(data, [], name, config, time.perf_counter() - t_exp)
            path = out / "logs" / f"{pi:03d}-{prob.name}-{mode}.log"
            write_ompl_log(path, data, extras, {"mode": ("TEXT", mode), "problem": ("TEXT", prob.name),
                                                "kind": ("TEXT", f"teams{n}"), "world": ("TEXT", prob.world.name)})
            logs.append(path)
            if bundle is not None:
                del bench, data, ss, post_run
                bundle.release()
            gc.collect()
            done += 1
            if progress is not None:
                progress(done, total, name)
    db = out / "benchmark.db"
    make_database(db, logs)
    result = BenchmarkResult(records=records, logs=logs, database=db, plots=[], wall_time=time.perf_counter() - t_start)
    if config.plots:
        result.plots = write_plots(result, out)
    return result


def _alloc(planner: str, si, bundle, n: int):
    p = make_planner(planner, si)
    _scale_range(p, bundle.space, n)
    return p


def _run_manual(pname: str, mode: str, prob: TeamProblem, config: TeamBenchmarkConfig, record) -> _ManualPlanner:
    """``config.runs`` runs of :func:`~tether_planner.teams.plan_teams` in ``mode`` with OMPL's standard run
    properties (time: the planner's solve time, summed over the teams)."""
    runs = []
    for _ in range(int(config.runs)):
        t0 = time.perf_counter()
        r = plan_teams(prob.world, list(prob.specs), config.model, planner=pname, time_budget=config.time_budget,
                       mode=mode, rules=config.rules, simplify=True)
        wall = time.perf_counter() - t0
        # every team's budget counts: solved "within the budget" means the sum of the teams' solve times
        solved = r.ok and r.solve_time <= config.time_budget
        t = r.solve_time if r.ok else wall
        props = {"time REAL": repr(float(t)), "solved BOOLEAN": int(solved),
                 "status ENUM": _STATUS_EXACT if solved else _STATUS_TIMEOUT,
                 "approximate solution BOOLEAN": 0, "correct solution BOOLEAN": int(solved)}
        g = u = None
        if solved:
            g, u = r.arrays()
            props.update({"solution segments INTEGER": len(g) - 1})
        runs.append(_Props(props))
        record(pname, solved, float(t), g, u)
    return _ManualPlanner(name=f"geometric_{pname}", common=_Props({"mode": mode}), runs=runs)


def summarize(result: BenchmarkResult) -> dict:
    """``{planner: {mode: stats}}`` as :meth:`BenchmarkResult.summary`, plus per planner and mode
    ``crossings`` (tether crossings found by the re-check, summed over the solved runs),
    ``runs_with_crossings``, ``contacts`` and ``min_tether_distance_m`` (the least met)."""
    summary = result.summary()
    for planner, modes in summary.items():
        for mode, s in modes.items():
            recs = [r for r in result.records if r.planner == planner and r.mode == mode and r.solved]
            s["crossings"] = int(sum(getattr(r, "crossings", 0) for r in recs))
            s["runs_with_crossings"] = int(sum(getattr(r, "crossings", 0) > 0 for r in recs))
            s["contacts"] = int(sum(getattr(r, "contacts", 0) for r in recs))
            d = [r.min_tether_distance for r in recs if math.isfinite(getattr(r, "min_tether_distance", float("nan")))]
            s["min_tether_distance_m"] = round(min(d), 4) if d else None
    return summary
