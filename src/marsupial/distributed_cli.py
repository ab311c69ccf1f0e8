"""Commands of issue 14: ``marsupial mission batch`` (many missions, serially or on Dask) and
``marsupial bench scaling`` (how cost grows with the work).

``mission batch`` is attached to the ``mission`` command that :mod:`marsupial.mission_cli` defines
(this module comes after it in :data:`marsupial.cli.COMMAND_MODULES`).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
    return value


def add_distributed_args(p: argparse.ArgumentParser, what: str) -> None:
    """``--workers N`` | ``--scheduler ADDRESS`` (mutually exclusive)."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", type=_positive_int, default=None, metavar="N",
                   help=f"run {what} as tasks on an embedded Dask LocalCluster of N worker processes")
    g.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help=f"send {what} to an existing Dask cluster (e.g. tcp://127.0.0.1:8786)")


def _mission_subparsers(sub: argparse._SubParsersAction):
    mission = sub.choices.get("mission")
    if mission is None:
        return None
    for action in mission._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action
    return None


def add_commands(sub: argparse._SubParsersAction) -> None:
    """Attach ``marsupial mission batch``."""
    msub = _mission_subparsers(sub)
    if msub is None:   # pragma: no cover - mission_cli not installed
        return
    b = msub.add_parser(
        "batch", help="run many missions (and seeds), serially or on Dask; one outcome table",
        description="Run each MISSION (file or built-in name) once per seed of --seeds (default: its own seed), "
                    "each with every node its own process on its own reserved ROS domain on whichever worker "
                    "runs it (mission run's entry). Each run's folder is kept as OUT/<mission>-seed<N>; the "
                    "outcomes and localization errors of all runs go to OUT/batch.json and OUT/batch.csv.")
    b.add_argument("missions", nargs="+", metavar="MISSION")
    b.add_argument("--seeds", default=None, metavar="A..B", help="seeds A to B inclusive (or A,B,C)")
    b.add_argument("--out", default="missions_batch", help="output folder (default ./missions_batch)")
    b.add_argument("--speed", type=float, default=1.0,
                   help="sim time per wall time of each run (default 1; 0 = as fast as possible)")
    b.add_argument("--json", action="store_true", help="print the rows as JSON")
    add_distributed_args(b, "the missions")
    b.set_defaults(func=_batch)


def _batch(args: argparse.Namespace) -> int:
    from marsupial.mission import MissionError
    from marsupial.mission_batch import format_rows, parse_seeds, plan_runs, run_batch, write_table
    from marsupial_core.distributed import DistributedSetupError, validate_options

    out = Path(args.out)
    try:
        validate_options(args.workers, args.scheduler)
        seeds = parse_seeds(args.seeds)
        runs = plan_runs(args.missions, seeds, out, args.speed)
    except (ValueError, MissionError) as exc:
        print(f"marsupial mission batch: {exc}", file=sys.stderr)
        return 2
    busy = [r.out_dir for r in runs if (Path(r.out_dir) / "bag").exists()]
    if busy:
        print(f"marsupial mission batch: {busy[0]} already holds a run; choose another --out", file=sys.stderr)
        return 2

    def progress(done: int, total: int, key: str) -> None:
        print(f"[{done}/{total}] {key}", file=sys.stderr, flush=True)

    try:
        rows, failures = run_batch(runs, workers=args.workers, scheduler=args.scheduler, progress=progress)
    except DistributedSetupError as exc:
        print(f"marsupial mission batch: {exc}", file=sys.stderr)
        return 2
    paths = write_table(rows, out)
    if args.json:
        print(json.dumps(rows, indent=1))
    else:
        print(format_rows(rows))
        print(f"table: {paths[0]} and {paths[1]}")
    for f in failures:
        print(f"marsupial mission batch: {f.line()}", file=sys.stderr)
    return 0 if all(r["status"] == "ok" for r in rows) else 1


def add_bench_commands(bench_sub: argparse._SubParsersAction) -> None:
    """Add ``marsupial bench scaling``."""
    p = bench_sub.add_parser(
        "scaling", help="how cost grows: localizer batch size, planner obstacles and tether limit, sim segments "
                        "and reel speed",
        description="Measure how cost grows with the work and draw one PNG per curve in --out: localizer "
                    "throughput against batch size (1 ... 1e7 readings); planner success and time to first "
                    "solution against obstacle count and tether length limit, per planner; sim real-time factor "
                    "against tether segments and reel speed (marsupial_sim.bench).")
    p.add_argument("--out", default="bench-scaling", help="output folder (default ./bench-scaling)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--parts", nargs="+", choices=("localizer", "planner", "sim"), default=["localizer", "planner", "sim"],
                   help="curves to measure (default: all)")
    p.add_argument("--quick", action="store_true", help="fewer points and shorter runs (a smoke test)")
    p.add_argument("--max-batch", type=float, default=1e7, help="largest localizer batch (default 1e7)")
    p.add_argument("--planners", nargs="+", default=["RRTConnect", "RRTstar", "BITstar"],
                   help="planners of the planner curves (default RRTConnect RRTstar BITstar)")
    p.add_argument("--queries", type=int, default=6, help="queries per planner point (default 6)")
    p.add_argument("--time", type=float, default=1.0, help="planner time budget per run [s] (default 1)")
    p.add_argument("--seed", type=int, default=0, help="seed (default 0)")
    add_distributed_args(p, "the planner runs")
    p.set_defaults(func=_scaling)

    d = bench_sub.add_parser(
        "distributed", help="speed-up of Dask over the serial run (planner benchmark, paper grid)",
        description="Run the planner benchmark (cluttered queries and random worlds, default planners, both "
                    "modes, 1 s) and a short paper grid (UGV setup, 8 flights) serially, then on --workers N "
                    "(default 2; an embedded LocalCluster, start-up included) and/or --scheduler ADDRESS; print "
                    "wall times, speed-ups, the load average and whether the answers were the same.")
    d.add_argument("--workers", type=_positive_int, default=None, metavar="N",
                   help="embedded LocalCluster size (default 2 unless only --scheduler is given)")
    d.add_argument("--scheduler", default=None, metavar="ADDRESS", help="also run on this existing cluster")
    d.add_argument("--parts", nargs="+", choices=("planners", "paper-grid"), default=["planners", "paper-grid"])
    d.add_argument("--queries", type=int, default=4, help="planner queries in cluttered (default 4)")
    d.add_argument("--random", type=int, default=4, help="random worlds of the planner workload (default 4)")
    d.add_argument("--points", type=_positive_int, default=3,
                   help="paper-grid targets per method flight (default 3; 8 flights: 3 methods, 5 sweep tensions)")
    d.add_argument("--json", action="store_true", help="print one JSON object")
    d.set_defaults(func=_distributed)


def _distributed(args: argparse.Namespace) -> int:
    from marsupial.distributed_bench import format_distributed, run_distributed_bench
    from marsupial_core.distributed import DistributedSetupError

    workers = args.workers if args.workers is not None else (None if args.scheduler else 2)
    if args.queries < 0 or args.random < 0 or args.queries + args.random < 1:
        print("marsupial bench distributed: --queries and --random >= 0, at least one query", file=sys.stderr)
        return 2
    try:
        result = run_distributed_bench(workers=workers, scheduler=args.scheduler, parts=tuple(args.parts),
                                       queries=args.queries, random_worlds=args.random, points=args.points,
                                       progress=None if args.json else
                                       (lambda line: print(line, file=sys.stderr, flush=True)))
    except DistributedSetupError as exc:
        print(f"marsupial bench distributed: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(result) if args.json else format_distributed(result))
    return 0


def _scaling(args: argparse.Namespace) -> int:
    from marsupial.scaling import ScalingOptions, format_scaling, run_scaling
    from marsupial_core.distributed import DistributedSetupError, validate_options

    try:
        validate_options(args.workers, args.scheduler)
        opts = ScalingOptions(parts=tuple(args.parts), quick=args.quick, max_batch=int(args.max_batch),
                              planners=tuple(args.planners), queries=args.queries, time_budget=args.time,
                              seed=args.seed, workers=args.workers, scheduler=args.scheduler)
    except ValueError as exc:
        print(f"marsupial bench scaling: {exc}", file=sys.stderr)
        return 2

    def progress(line: str) -> None:
        if not args.json:
            print(line, file=sys.stderr, flush=True)

    try:
        result = run_scaling(opts, Path(args.out), progress=progress)
    except DistributedSetupError as exc:
        print(f"marsupial bench scaling: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(result))
    else:
        print(format_scaling(result))
    return 0
