"""``marsupial plan`` and ``marsupial bench planners``.

Heavy imports (ompl, matplotlib) happen inside the handlers so ``--help`` stays fast.
"""

from __future__ import annotations

import argparse
import json
import math
import sys


def _finite(text: str) -> float:
    """argparse type: a finite float (NaN and inf are refused with the flag named by argparse)."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return v


#: Bounds of the flags (inclusive unless said): one message naming the flag for anything outside.
MAX_TIME_S = 1e9           # planning budget (planning.MAX_TIME_BUDGET): 'until Ctrl-C'
MIN_STEP_M, MAX_STEP_M = 0.01, 100.0
MAX_SLACK = 5.0
MAX_TETHER_M = 1000.0
MAX_CLEARANCE_M = 1.0
MAX_REEL_M = 10.0
MAX_PAYOUT_M_S = 10.0      # --payout-rate: a fast winch pays out a few m/s
MAX_SPEED_M_S = 20.0       # --ugv-speed, --uav-speed


def _flag_errors(args) -> list[str]:
    """Messages for the flags out of their bounds (empty when all are fine)."""
    errs: list[str] = []
    if hasattr(args, "time") and not (0 < args.time <= MAX_TIME_S):
        errs.append(f"--time: expected 0 < seconds <= {MAX_TIME_S:g}, got {args.time:g}")
    if hasattr(args, "seed") and args.seed < 0:
        errs.append(f"--seed: expected an integer >= 0, got {args.seed}")
    if getattr(args, "step", 0.0) != 0.0 and not (MIN_STEP_M <= args.step <= MAX_STEP_M):
        errs.append(f"--step: expected 0 (vertices only) or {MIN_STEP_M:g} <= metres <= {MAX_STEP_M:g}, "
                    f"got {args.step:g}")
    if hasattr(args, "slack") and not (0 <= args.slack <= MAX_SLACK):
        errs.append(f"--slack: expected 0 <= slack <= {MAX_SLACK:g}, got {args.slack:g}")
    if hasattr(args, "max_length") and not (0.3 < args.max_length <= MAX_TETHER_M):
        errs.append(f"--max-length: expected 0.3 (the shortest paid-out length) < metres <= {MAX_TETHER_M:g}, "
                    f"got {args.max_length:g}")
    if hasattr(args, "clearance") and not (0 <= args.clearance <= MAX_CLEARANCE_M):
        errs.append(f"--clearance: expected 0 <= metres <= {MAX_CLEARANCE_M:g}, got {args.clearance:g}")
    if hasattr(args, "reel_offset") and not all(abs(v) <= MAX_REEL_M for v in args.reel_offset):
        errs.append(f"--reel-offset: expected each |value| <= {MAX_REEL_M:g} m, got {list(args.reel_offset)}")
    if getattr(args, "reel_height", None) is not None and not (0 <= args.reel_height <= MAX_REEL_M):
        errs.append(f"--reel-height: expected 0 <= metres <= {MAX_REEL_M:g}, got {args.reel_height:g}")
    if hasattr(args, "payout_rate") and not (0 < args.payout_rate <= MAX_PAYOUT_M_S):
        errs.append(f"--payout-rate: expected 0 < m/s <= {MAX_PAYOUT_M_S:g}, got {args.payout_rate:g}")
    for flag in ("ugv_speed", "uav_speed"):
        if hasattr(args, flag) and not (0 < getattr(args, flag) <= MAX_SPEED_M_S):
            errs.append(f"--{flag.replace('_', '-')}: expected 0 < m/s <= {MAX_SPEED_M_S:g}, "
                        f"got {getattr(args, flag):g}")
    for flag in ("tether_start", "tether_goal"):
        v = getattr(args, flag, None)
        if v is None:
            continue
        name = "--" + flag.replace("_", "-")
        if getattr(args, "length_rule", "slack") != "planned":
            errs.append(f"{name}: needs --length-rule planned")
        elif hasattr(args, "max_length") and not (0.3 <= v <= args.max_length):
            errs.append(f"{name}: expected 0.3 (the shortest paid-out length) <= metres <= --max-length "
                        f"({args.max_length:g}), got {v:g}")
    if getattr(args, "length_rule", "slack") == "planned" and getattr(args, "teams", None) not in (None, 1):
        errs.append("--length-rule planned: single-team planning only (not with --teams)")
    return errs


class _StopOnSigint:
    """While active, the first Ctrl-C (SIGINT) only sets :attr:`stopped` (the planner polls it and ends
    its solve); a second one raises ``KeyboardInterrupt`` as usual."""

    def __init__(self) -> None:
        self.stopped = False
        self._old = None

    def __call__(self) -> bool:
        return self.stopped

    def _handle(self, signum, frame) -> None:
        if self.stopped:
            raise KeyboardInterrupt
        self.stopped = True
        print("marsupial plan: interrupted, stopping the planner (Ctrl-C again to abort)", file=sys.stderr, flush=True)

    def __enter__(self) -> "_StopOnSigint":
        import signal
        import threading

        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        import signal

        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)


def _add_model_args(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("robots and tether")
    g.add_argument("--tether-model", choices=("catenary", "straight"), default="catenary",
                   help="tether shape used for validity (default: catenary)")
    g.add_argument("--slack", type=_finite, default=0.05, help="planned length = chord * (1 + slack) (default 0.05)")
    g.add_argument("--max-length", type=_finite, default=10.0, help="maximum paid-out tether length [m] (default 10)")
    g.add_argument("--length-rule", choices=("slack", "tapered", "planned"), default="slack",
                   help="slack: chord * (1 + slack) capped at the maximum (default); tapered: the slack shrinks "
                        "linearly with the chord to none at the maximum length; planned: the length is a planning "
                        "variable between taut and the maximum, changed at most at --payout-rate")
    g.add_argument("--payout-rate", type=_finite, default=0.5, metavar="M_PER_S",
                   help=f"with --length-rule planned: the reel's fastest pay-out / reel-in [m/s], 0-{MAX_PAYOUT_M_S:g} "
                        "(default 0.5)")
    g.add_argument("--ugv-speed", type=_finite, default=0.5, metavar="M_PER_S",
                   help="with --length-rule planned: UGV speed that times a motion [m/s] (default 0.5; "
                        "turning 0.5 rad/s)")
    g.add_argument("--uav-speed", type=_finite, default=0.5, metavar="M_PER_S",
                   help="with --length-rule planned: UAV speed that times a motion [m/s] (default 0.5)")
    g.add_argument("--clearance", type=_finite, default=0.05,
                   help="clearance of UAV, UGV and tether from obstacles [m] (default 0.05)")
    g.add_argument("--reel-offset", type=_finite, nargs=3, metavar=("X", "Y", "Z"), default=(0.0, 0.0, 0.45),
                   help="reel exit in base_link [m] (default 0 0 0.45)")
    g.add_argument("--reel-height", type=_finite, default=None, metavar="Z",
                   help="reel exit height above the floor [m] (overrides the Z of --reel-offset)")
    o = p.add_argument_group("objective")
    o.add_argument("--objective", choices=("length", "team"), default="length",
                   help="length: OMPL path length in the state-space metric (default); team: UGV path length "
                        "x1 + UGV turning x0.1 m/rad + UAV path length x0.5 + tether pay-out x0.2")


def _model_from_args(args):
    from tether_planner.checker import TeamModel, TetherOptions, UavModel, UgvModel

    offset = tuple(args.reel_offset)
    if args.reel_height is not None:
        if not (math.isfinite(args.reel_height) and args.reel_height >= 0):
            raise ValueError(f"--reel-height: expected a height >= 0 m, got {args.reel_height}")
        offset = (offset[0], offset[1], float(args.reel_height))
    return TeamModel(ugv=UgvModel(reel_offset=offset, clearance=args.clearance, speed=args.ugv_speed),
                     uav=UavModel(clearance=args.clearance, speed=args.uav_speed),
                     tether=TetherOptions(model=args.tether_model, slack=args.slack, max_length=args.max_length,
                                          length_rule=args.length_rule, payout_rate=args.payout_rate,
                                          clearance=args.clearance))


def add_commands(subparsers) -> None:
    """Add ``marsupial plan``."""
    from tether_planner.ompl_setup import PLANNER_NAMES

    p = subparsers.add_parser(
        "plan", help="plan a tether-aware path for the UAV (and UGV) in a world",
        description="Plan a path from --start to --goal (UAV positions, map frame, metres) in a world file; "
                    "prints waypoints with the planned tether length of each. Exit code 0 when a "
                    "tether-valid path was found and passed the dense re-check, 1 otherwise.")
    p.add_argument("--world", default="cluttered", help="built-in world name or YAML path (default: cluttered)")
    p.add_argument("--start", type=_finite, nargs=3, metavar=("X", "Y", "Z"), default=None,
                   help="UAV start [m] (required unless --teams)")
    p.add_argument("--goal", type=_finite, nargs=3, metavar=("X", "Y", "Z"), default=None,
                   help="UAV goal [m] (required unless --teams)")
    p.add_argument("--teams", default=None, metavar="FILE",
                   help="plan several teams together from a YAML file (teams: [{name, ugv_start, uav_goal, "
                        "uav_start?, ugv_goal?}], world?); see the planner README")
    p.add_argument("--team-mode", choices=("joint", "auto", "sequential", "baseline", "one-at-a-time"), default="joint",
                   help="with --teams: joint (one compound space; default, the best measured), auto (the measured best: the joint search for the whole budget), "
                        "sequential (one team after the other), baseline (tether-unaware joint), one-at-a-time "
                        "(each team alone, not checked against the others)")
    p.add_argument("--team-clearance", type=_finite, default=0.10,
                   help="with --teams: clearance between teams' tethers, UAVs and UGVs [m] (default 0.10)")
    p.add_argument("--ugv-start", type=_finite, nargs=3, metavar=("X", "Y", "YAW"), default=None,
                   help="UGV start pose [m, m, rad] (default: the world's ugv_start)")
    p.add_argument("--ugv-goal", type=_finite, nargs=3, metavar=("X", "Y", "YAW"), default=None,
                   help="UGV goal pose (marsupial; default: chosen so the goal's tether is valid)")
    p.add_argument("--kind", choices=("uav", "marsupial"), default="marsupial",
                   help="uav: UGV parked, reel fixed; marsupial: plan UGV and UAV together (default)")
    p.add_argument("--planner", choices=PLANNER_NAMES, default="RRTConnect", help="OMPL planner (default RRTConnect)")
    p.add_argument("--time", type=_finite, default=1.0,
                   help=f"planning time budget [s], at most {MAX_TIME_S:g} (default 1); Ctrl-C stops the "
                        "planner early (with --optimize: keeps the best path so far)")
    p.add_argument("--mode", choices=("tether-aware", "baseline"), default="tether-aware",
                   help="baseline ignores the tether while planning and checks it afterwards")
    p.add_argument("--optimize", action="store_true", help="let optimizing planners use the whole budget")
    p.add_argument("--step", type=_finite, default=0.0,
                   help=f"densify the output so waypoints are at most STEP metres apart, {MIN_STEP_M:g}-{MAX_STEP_M:g} "
                        "(default 0: vertices only)")
    p.add_argument("--seed", type=int, default=0, help="seed for the UGV goal choice (>= 0)")
    p.add_argument("--tether-start", type=_finite, default=None, metavar="L",
                   help="with --length-rule planned: paid-out length at the start [m] (default: chosen)")
    p.add_argument("--tether-goal", type=_finite, default=None, metavar="L",
                   help="with --length-rule planned: paid-out length at the goal [m] (default: any of a few valid ones)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    _add_model_args(p)
    p.set_defaults(func=_plan)


def _plan(args) -> int:
    import numpy as np

    from tether_planner.world import WorldFileError, load_world
    from tether_planner.checker import TeamChecker
    from tether_planner.planning import PlanRequest, densify, plan
    from tether_planner.revalidate import revalidate_path

    errs = _flag_errors(args)
    if args.teams is None and (args.start is None or args.goal is None):
        errs.append("--start and --goal are required (or --teams FILE)")
    if not (0 <= args.team_clearance <= MAX_CLEARANCE_M):
        errs.append(f"--team-clearance: expected 0 <= metres <= {MAX_CLEARANCE_M:g}, got {args.team_clearance:g}")
    if errs:
        for e in errs:
            print(f"marsupial plan: {e}", file=sys.stderr)
        return 2
    if args.teams is not None:
        return _plan_teams(args)
    try:
        world = load_world(args.world)
        model = _model_from_args(args)
    except (WorldFileError, ValueError) as exc:
        print(f"marsupial plan: {exc}", file=sys.stderr)
        return 2
    ugv_start = tuple(args.ugv_start) if args.ugv_start else (world.ugv_start.x, world.ugv_start.y, world.ugv_start.yaw)
    req = PlanRequest(uav_start=tuple(args.start), uav_goal=tuple(args.goal), ugv_start=ugv_start,
                      ugv_goal=tuple(args.ugv_goal) if args.ugv_goal else None, kind=args.kind,
                      planner=args.planner, time_budget=args.time, mode=args.mode, optimize=args.optimize,
                      seed=args.seed, objective=args.objective, reference=args.kind == "marsupial",
                      tether_start=args.tether_start, tether_goal=args.tether_goal)
    with _StopOnSigint() as stop:
        if args.time > 5.0 and not args.json:
            # a long budget (an --optimize run may use all of it): say how to end it early
            print(f"marsupial plan: planning with {args.planner} for up to {args.time:g} s (Ctrl-C stops it and "
                  "keeps the best path so far)", file=sys.stderr, flush=True)
        result = plan(world, req, model, stop=stop)
    truth = TeamChecker(world, model, tether_aware=True, check_ugv=args.kind == "marsupial")
    recheck = None
    if result.waypoints:
        g = np.array([w.ugv for w in result.waypoints])
        u = np.array([w.uav for w in result.waypoints])
        planned_lengths = np.array([w.tether_length for w in result.waypoints]) if model.tether.planned else None
        recheck = revalidate_path(truth, g, u, lengths=planned_lengths)
        if args.step > 0:
            result.waypoints = densify(truth, result.waypoints, args.step)
    ok = result.ok and recheck is not None and recheck.ok
    if args.json:
        d = result.to_dict()
        d["world"] = world.name
        d["revalidation"] = None if recheck is None else {"ok": recheck.ok, "reason": recheck.reason}
        print(json.dumps(d))
        return 0 if ok else 1
    print(f"world {world.name}  planner {args.planner}  mode {args.mode}  kind {args.kind}")
    print(f"status: {result.status}: {result.reason}")
    if result.waypoints:
        print(f"{'#':>3} {'ugv_x':>7} {'ugv_y':>7} {'ugv_yaw':>7} {'uav_x':>7} {'uav_y':>7} {'uav_z':>7} {'tether_m':>8}")
        for i, w in enumerate(result.waypoints):
            print(f"{i:>3} {w.ugv[0]:7.3f} {w.ugv[1]:7.3f} {w.ugv[2]:7.3f} {w.uav[0]:7.3f} {w.uav[1]:7.3f} "
                  f"{w.uav[2]:7.3f} {w.tether_length:8.3f}")
        print(f"UAV path length {result.path_length:.2f} m, max tether {result.max_tether_length:.2f} m, "
              f"solve time {result.solve_time:.3f} s")
        if model.tether.planned and math.isfinite(result.max_payout_rate):
            print(f"planned tether length: fastest pay-out/reel-in {result.max_payout_rate:.3f} m/s "
                  f"(limit {model.tether.payout_rate:g} m/s)")
        if math.isfinite(result.ugv_reference_length) and result.ugv_reference_length > 0:
            print(f"UGV path length {result.ugv_path_length:.2f} m, shortest ground path {result.ugv_reference_length:.2f} m "
                  f"(ratio {result.ugv_path_length / result.ugv_reference_length:.3f})")
        print(f"dense re-check: {'ok' if recheck.ok else 'FAILED: ' + recheck.reason}")
    return 0 if ok else 1


def _plan_teams(args) -> int:
    """``marsupial plan --teams FILE``: a joint plan for several teams, re-checked densely."""
    from tether_planner.team_file import TeamFileError, load_team_file
    from tether_planner.team_recheck import recheck_teams
    from tether_planner.team_rules import InterTeamRules
    from tether_planner.teams import plan_teams
    from tether_planner.world import WorldFileError, load_world

    try:
        model = _model_from_args(args)
        world_name, specs = load_team_file(args.teams, model)
        world = load_world(world_name or args.world)
    except (TeamFileError, WorldFileError, ValueError) as exc:
        print(f"marsupial plan: {exc}", file=sys.stderr)
        return 2
    with _StopOnSigint() as stop:
        res = plan_teams(world, specs, model, planner=args.planner, time_budget=args.time, mode=args.team_mode,
                         rules=InterTeamRules(clearance=args.team_clearance), seed=args.seed, stop=stop)
    recheck = None
    if res.ok:
        g, u = res.arrays()
        recheck = recheck_teams(world, g, u, model, names=res.teams)
    ok = res.ok and recheck is not None and recheck.ok
    if args.json:
        d = res.to_dict()
        d["world"] = world.name
        d["revalidation"] = None if recheck is None else recheck.to_dict()
        print(json.dumps(d))
        return 0 if ok else 1
    print(f"world {world.name}  planner {args.planner}  teams {len(specs)}  mode {args.team_mode}")
    print(f"status: {res.status}: {res.reason}")
    for name, path in zip(res.teams, res.paths):
        print(f"{name}: {len(path)} waypoints")
        print(f"  {'#':>3} {'ugv_x':>7} {'ugv_y':>7} {'ugv_yaw':>7} {'uav_x':>7} {'uav_y':>7} {'uav_z':>7} {'tether_m':>8}")
        for i, w in enumerate(path):
            print(f"  {i:>3} {w.ugv[0]:7.3f} {w.ugv[1]:7.3f} {w.ugv[2]:7.3f} {w.uav[0]:7.3f} {w.uav[1]:7.3f} "
                  f"{w.uav[2]:7.3f} {w.tether_length:8.3f}")
    if recheck is not None:
        print(f"dense re-check: {'ok' if recheck.ok else 'FAILED: ' + recheck.reason} ({recheck.crossings} tether "
              f"crossings, {recheck.contacts} other contacts, {recheck.checked_instants} instants)")
    return 0 if ok else 1


def add_bench_commands(subparsers) -> None:
    """Add ``marsupial bench planners``, ``planner-checks`` and ``planner-recheck``."""
    from tether_planner.ompl_setup import DEFAULT_PLANNERS, PLANNER_NAMES

    p = subparsers.add_parser(
        "planners", help="OMPL planner benchmark, tether-aware vs baseline",
        description="Run OMPL's Benchmark over queries in hand-made worlds (--world) and random worlds "
                    "(--random), tether-aware and baseline; write OMPL logs, the Planner Arena SQLite "
                    "database (via OMPL's ompl_benchmark_statistics code) and PNG plots to --out. Every "
                    "reported solution is re-checked densely. --json prints one object keyed by planner "
                    "then mode.")
    p.add_argument("--world", nargs="*", default=None, metavar="W",
                   help="hand-made worlds (names or YAML paths); default: cluttered unless --random is given")
    p.add_argument("--queries", type=int, default=5, help="random queries per hand-made world (default 5)")
    p.add_argument("--random", type=int, default=0, metavar="N", help="N random worlds, one query each")
    p.add_argument("--large", type=int, default=0, metavar="N",
                   help="N large generated worlds (walls, maze, serpentine, columns in turn), one query each")
    p.add_argument("--large-kinds", nargs="+", choices=("walls", "maze", "serpentine", "columns"), default=None,
                   help="kinds of large world (default: all four)")
    p.add_argument("--large-size", type=float, default=None,
                   help="side of the large worlds [m] (default: drawn in 100-200 m per world)")
    p.add_argument("--reference", action="store_true",
                   help="report UGV path lengths against the shortest ground path (marsupial)")
    p.add_argument("--seed", type=int, default=1, help="seed for worlds and queries (default 1)")
    p.add_argument("--kind", choices=("uav", "marsupial"), default="marsupial", help="problem kind (default marsupial)")
    p.add_argument("--planners", nargs="+", choices=PLANNER_NAMES, default=list(DEFAULT_PLANNERS),
                   help=f"planners (default: {' '.join(DEFAULT_PLANNERS)})")
    p.add_argument("--modes", nargs="+", choices=("tether-aware", "baseline", "sequential", "auto", "one-at-a-time"), default=None,
                   help="default: tether-aware baseline; with --teams: tether-aware (joint) sequential auto baseline "
                        "one-at-a-time (see the planner README)")
    p.add_argument("--teams", type=int, default=1, metavar="N",
                   help="N >= 2: random N-team problems (--queries per world, default world cluttered), joint "
                        "planning; adds the tether crossings found by the dense re-check (default 1: one team)")
    p.add_argument("--runs", type=int, default=1, help="runs per planner and query (default 1)")
    dist = p.add_mutually_exclusive_group()
    dist.add_argument("--workers", type=int, default=None, metavar="N",
                      help="run each (problem, mode, planner, run) as a task on an embedded Dask LocalCluster of "
                           "N worker processes (seeded: the same database as serial, apart from timings)")
    dist.add_argument("--scheduler", default=None, metavar="ADDRESS",
                      help="send the runs to an existing Dask cluster (e.g. tcp://127.0.0.1:8786)")
    p.add_argument("--time", type=_finite, default=1.0, help="time budget per run [s] (default 1)")
    p.add_argument("--optimize", action="store_true", help="optimizing planners use the whole budget")
    p.add_argument("--out", default="bench-planners", help="output folder (default ./bench-planners)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--json", action="store_true", help="print one JSON object: {planner: {mode: stats}, ...}")
    _add_model_args(p)
    p.set_defaults(func=_bench)

    c = subparsers.add_parser(
        "planner-checks", help="speed of the planner's validity checks: fast paths vs dense references",
        description="Time TeamChecker.motion_valid against motion_valid_dense and state_valid against the "
                    "dense state check on the same random states and motions in random worlds (CPU time), "
                    "and count disagreements (expected 0).")
    c.add_argument("--worlds", type=int, default=10, help="random worlds (default 10)")
    c.add_argument("--motions", type=int, default=60, help="motions (and states) per world (default 60)")
    c.add_argument("--seed", type=int, default=0, help="seed (default 0)")
    c.add_argument("--json", action="store_true", help="print one JSON object")
    c.set_defaults(func=_bench_checks)

    r = subparsers.add_parser(
        "planner-recheck", help="time of the dense re-check on a planned path with a long (~50 m) tether",
        description="Plan a marsupial path in a large generated world (columns, 120 m) whose tether reaches at "
                    "least 90 %% of --max-length (reel --reel-height up, 2 %% slack), then time the dense "
                    "independent re-check of that path (wall time, best of --repeats).")
    r.add_argument("--seed", type=int, default=0, help="seed of the world and query (default 0)")
    r.add_argument("--max-length", type=float, default=50.0, help="maximum tether length [m] (default 50)")
    r.add_argument("--reel-height", type=float, default=2.0, help="reel height above the floor [m] (default 2)")
    r.add_argument("--repeats", type=int, default=3, help="re-check runs (default 3)")
    r.add_argument("--json", action="store_true", help="print one JSON object")
    r.set_defaults(func=_bench_recheck)


def _bench_recheck(args) -> int:
    from tether_planner.check_bench import time_recheck

    if not (args.max_length > 1 and args.reel_height >= 0 and args.repeats >= 1):
        print("marsupial bench planner-recheck: --max-length > 1, --reel-height >= 0, --repeats >= 1", file=sys.stderr)
        return 2
    r = time_recheck(args.seed, args.repeats, max_length=args.max_length, reel_height=args.reel_height)
    if r is None:
        print("marsupial bench planner-recheck: no long-tether path was planned for this seed", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(r.to_dict()))
    else:
        print(f"{r.world} ({r.boxes} boxes): {r.waypoints} waypoints, UGV {r.ugv_path_length_m:.1f} m, "
              f"UAV {r.uav_path_length_m:.1f} m, max tether {r.max_tether_length_m:.1f} m")
        print(f"dense re-check: {'ok' if r.recheck_ok else 'FAILED'}, {r.checked_states} states, "
              f"{r.recheck_s:.3f} s (runs {r.recheck_runs})")
    return 0 if r.recheck_ok else 1


def _bench_checks(args) -> int:
    from tether_planner.check_bench import time_checks

    if args.worlds < 1 or args.motions < 1:
        print("marsupial bench planner-checks: --worlds and --motions must be >= 1", file=sys.stderr)
        return 2
    r = time_checks(args.worlds, args.motions, args.seed)
    if args.json:
        print(json.dumps(r.to_dict()))
    else:
        print(f"{r.motions} motions ({r.motion_valid_fraction * 100:.0f} % valid): fast {r.motion_fast_ms:.3f} ms, "
              f"dense {r.motion_dense_ms:.3f} ms per motion, {r.motion_disagreements} disagreements")
        print(f"{r.states} states: fast {r.state_fast_ms:.3f} ms, dense {r.state_dense_ms:.3f} ms per state, "
              f"{r.state_disagreements} disagreements")
    return 0 if r.motion_disagreements == 0 and r.state_disagreements == 0 else 1


def _opt(v, digits: int) -> str:
    return "-" if v is None else f"{v:.{digits}f}"


def _bench_teams(args) -> int:
    from pathlib import Path

    from tether_planner.team_benchmark import TEAM_BENCH_MODES, TeamBenchmarkConfig, make_team_problems, run_team_benchmark, summarize
    from tether_planner.world import WorldFileError, load_world

    try:
        worlds = [load_world(n) for n in (args.world or ["cluttered"])]
        model = _model_from_args(args)
    except (WorldFileError, ValueError) as exc:
        print(f"marsupial bench planners: {exc}", file=sys.stderr)
        return 2
    problems = make_team_problems(worlds, args.teams, args.queries, args.seed, model=model)
    if not problems:
        print("marsupial bench planners: no valid multi-team query could be drawn", file=sys.stderr)
        return 2
    modes = tuple(args.modes or TEAM_BENCH_MODES)
    cfg = TeamBenchmarkConfig(planners=tuple(args.planners), modes=modes, runs=args.runs, time_budget=args.time,
                              out_dir=Path(args.out), model=model, plots=not args.no_plots)

    def progress(done: int, total: int, name: str) -> None:
        if not args.json:
            print(f"[{done}/{total}] {name}", file=sys.stderr, flush=True)

    result = run_team_benchmark(problems, cfg, progress=progress)
    summary = summarize(result)
    if args.json:
        print(json.dumps(_bench_json(result, summary, problems, args, kind="marsupial", teams=args.teams)))
        return 0
    print(f"{len(problems)} {args.teams}-team queries x {args.runs} run(s), {args.time:g} s budget; "
          f"wall time {result.wall_time:.1f} s")
    print(f"{'planner':<16} {'mode':<14} {'success':>8} {'solved':>7} {'median_t_s':>10} {'p95_t_s':>8} "
          f"{'reval_fail':>10} {'crossings':>9} {'runs_x':>6} {'contacts':>8} {'min_tt_m':>8}")
    for planner, ms in summary.items():
        for mode, s in ms.items():
            print(f"{planner:<16} {mode:<14} {s['success_rate'] * 100:7.1f}% {s['solved_rate'] * 100:6.1f}% "
                  f"{_opt(s['median_time_s'], 4):>10} {_opt(s['p95_time_s'], 3):>8} {s['revalidation_failures']:>10} "
                  f"{s['crossings']:>9} {s['runs_with_crossings']:>6} {s['contacts']:>8} "
                  f"{_opt(s['min_tether_distance_m'], 3):>8}")
    print(f"database: {result.database}")
    for p in result.plots:
        print(f"plot: {p}")
    return 0


def _bench_json(result, summary: dict, problems: list, args, **head) -> dict:
    """The ``--json`` object of ``bench planners`` (one team or several): ``head`` (kind, teams)
    first, then the summary, counts, outputs and where the runs ran."""
    return {"planners": summary, "problems": len(problems), **head, "runs_per_query": args.runs,
            "time_budget_s": args.time, "database": str(result.database),
            "plots": [str(p) for p in result.plots], "wall_time_s": round(result.wall_time, 2),
            "where": result.where, "failures": [f.line() for f in result.failures]}


def _bench(args) -> int:
    from pathlib import Path

    from tether_planner.world import WorldFileError, load_world
    from tether_planner.benchmark import BenchmarkConfig, run_benchmark
    from tether_planner.problems import make_large_problems, make_problems

    if (args.runs < 1 or args.queries < 0 or args.random < 0 or args.large < 0
            or not (args.large_size is None or 20 <= args.large_size <= 1000)):
        print("marsupial bench planners: --runs >= 1, --queries >= 0, --random >= 0, --large >= 0, "
              "20 <= --large-size <= 1000", file=sys.stderr)
        return 2
    errs = _flag_errors(args)
    if args.workers is not None and args.workers < 1:
        errs.append(f"--workers: expected at least 1 worker, got {args.workers}")
    if args.teams > 1 and (args.workers is not None or args.scheduler is not None):
        errs.append("--workers / --scheduler: the several-team benchmark runs serially for now")
    if not 1 <= args.teams <= 6:
        errs.append(f"--teams: expected 1 to 6 teams, got {args.teams}")
    if args.teams > 1 and (args.random or args.large or args.kind != "marsupial" or "GroundGuided" in args.planners):
        errs.append("--teams N > 1 takes hand-made worlds (--world, --queries) and OMPL planners, marsupial kind only")
    if args.teams == 1 and args.modes and set(args.modes) - {"tether-aware", "baseline"}:
        errs.append("--modes sequential, auto and one-at-a-time need --teams N > 1")
    if errs:
        for e in errs:
            print(f"marsupial bench planners: {e}", file=sys.stderr)
        return 2
    if args.teams > 1:
        return _bench_teams(args)
    if args.modes is None:
        args.modes = ["tether-aware", "baseline"]
    names = args.world if args.world is not None else ([] if args.random or args.large else ["cluttered"])
    try:
        worlds = [load_world(n) for n in names]
        model = _model_from_args(args)
    except (WorldFileError, ValueError) as exc:
        print(f"marsupial bench planners: {exc}", file=sys.stderr)
        return 2
    # the planned length draws the slack rule's queries (the same as --length-rule slack), whose start
    # and goal are valid with the rule's lengths: the planned start and goal lengths in the benchmark
    query_model = model
    if model.tether.planned:
        from dataclasses import replace

        query_model = replace(model, tether=replace(model.tether, length_rule="slack"))
    problems = make_problems(worlds, args.queries, args.random, args.seed, kind=args.kind, model=query_model)
    if args.large:
        problems += make_large_problems(args.large, args.seed, tuple(args.large_kinds or ()), args.large_size,
                                        kind=args.kind, model=query_model)
    if not problems:
        print("marsupial bench planners: no valid query could be drawn", file=sys.stderr)
        return 2
    cfg = BenchmarkConfig(planners=tuple(args.planners), modes=tuple(args.modes), runs=args.runs,
                          time_budget=args.time, out_dir=Path(args.out), optimize=args.optimize, model=model,
                          plots=not args.no_plots, objective=args.objective, reference=args.reference,
                          seed=args.seed)

    def progress(done: int, total: int, name: str) -> None:
        if not args.json:
            print(f"[{done}/{total}] {name}", file=sys.stderr, flush=True)

    from marsupial_core.distributed import DistributedSetupError

    try:
        result = run_benchmark(problems, cfg, progress=progress, workers=args.workers, scheduler=args.scheduler)
    except (ValueError, DistributedSetupError) as exc:
        print(f"marsupial bench planners: {exc}", file=sys.stderr)
        return 2
    for f in result.failures:
        print(f"marsupial bench planners: task failed: {f.line()}", file=sys.stderr)
    summary = result.summary()
    if args.json:
        print(json.dumps(_bench_json(result, summary, problems, args, kind=args.kind)))
        return 0
    print(f"{len(problems)} {args.kind} queries x {args.runs} run(s), {args.time:g} s budget; "
          f"wall time {result.wall_time:.1f} s")
    print(f"{'planner':<16} {'mode':<13} {'success':>8} {'solved':>7} {'median_t_s':>10} {'p95_t_s':>8} "
          f"{'reval_fail':>10} {'path_m':>7} {'tether_m':>8} {'ugv_ratio':>9} {'recheck_s':>9}")
    for planner, modes in summary.items():
        for mode, s in modes.items():
            mt = s["median_time_s"]
            pl = s["median_path_length_m"]
            tl = s["median_max_tether_length_m"]
            print(f"{planner:<16} {mode:<13} {s['success_rate'] * 100:7.1f}% {s['solved_rate'] * 100:6.1f}% "
                  f"{'-' if mt is None else f'{mt:.4f}':>10} {_opt(s['p95_time_s'], 3):>8} "
                  f"{s['revalidation_failures']:>10} "
                  f"{'-' if pl is None else f'{pl:.2f}':>7} {'-' if tl is None else f'{tl:.2f}':>8} "
                  f"{_opt(s['median_ugv_length_ratio'], 3):>9} {_opt(s['max_recheck_time_s'], 3):>9}")
    print(f"database: {result.database}")
    for p in result.plots:
        print(f"plot: {p}")
    return 0
