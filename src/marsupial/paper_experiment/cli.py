"""``marsupial experiment paper-grid``: the paper's Sec. V experiment reproduced in simulation."""

from __future__ import annotations

import argparse
import contextlib
import json
import logging
import os
import shlex
import sys


@contextlib.contextmanager
def _c_stdout_to_stderr():
    """Send file descriptor 1 to stderr meanwhile: PyBullet's C code prints banners and URDF
    warnings straight to fd 1, which would corrupt ``--json`` output."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not value > 0 or value != value or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return value


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
    return value


def _command_line(args: argparse.Namespace) -> str:
    """The command that reproduces this run (every option spelled out)."""
    parts = ["marsupial", "experiment", "paper-grid", "--setup", args.setup, "--out", args.out,
             "--tension", f"{args.tension:g}",
             "--hover", f"{args.hover:g}", "--settle-min", f"{args.settle_min:g}",
             "--settle-max", f"{args.settle_max:g}", "--ki", f"{args.ki:g}", "--max-rate", f"{args.max_rate:g}",
             "--nav", args.nav or ("tether" if args.setup == "ground_station" else "position"), "--seed", str(args.seed), "--world", args.world,
             "--methods", *args.methods]
    if args.points is not None:
        parts += ["--points", str(args.points)]
    if args.sweep_points is not None:
        parts += ["--sweep-points", str(args.sweep_points)]
    parts += ["--no-sweep"] if args.no_sweep else ["--tensions", *(f"{t:g}" for t in args.tensions)]
    if getattr(args, "workers", None) is not None:
        parts += ["--workers", str(args.workers)]
    if getattr(args, "scheduler", None) is not None:
        parts += ["--scheduler", args.scheduler]
    if args.json:
        parts.append("--json")
    return " ".join(shlex.quote(p) for p in parts)


def _paper_grid(args: argparse.Namespace) -> int:
    from dataclasses import replace
    from pathlib import Path

    from marsupial.paper_experiment.experiment import ExperimentConfig
    from marsupial.paper_experiment.report import write_outputs
    from marsupial.paper_experiment.runner import TrialSettings
    from marsupial.paper_experiment.sim_adapter import run_paper_grid

    log = logging.getLogger("marsupial.paper_experiment")
    trial = TrialSettings(hover_s=args.hover, settle_min_s=min(args.settle_min, args.settle_max),
                          settle_max_s=args.settle_max)
    sweep = () if args.no_sweep else tuple(args.tensions)
    try:
        base = ExperimentConfig()
        corrector = replace(base.corrector, ki=args.ki, max_rate=args.max_rate)
        config = ExperimentConfig(setup=args.setup, methods=tuple(args.methods), tension_n=args.tension, sweep_tensions_n=sweep,
                                  points=args.points, sweep_points=args.sweep_points, seed=args.seed,
                                  trial=trial, corrector=corrector, nav=args.nav)
    except ValueError as exc:
        print(f"marsupial experiment paper-grid: {exc}", file=sys.stderr)
        return 2

    def progress(line: str) -> None:
        if not args.quiet:
            print(line, file=sys.stderr, flush=True)

    from marsupial_core.distributed import DistributedSetupError, validate_options

    try:
        validate_options(args.workers, args.scheduler)
    except ValueError as exc:
        print(f"marsupial experiment paper-grid: {exc}", file=sys.stderr)
        return 2
    try:
        # the embedded cluster's workers are started in here: their fd 1 is stderr too
        with _c_stdout_to_stderr():
            result = run_paper_grid(config, progress=progress, world=args.world, workers=args.workers,
                                    scheduler=args.scheduler)
    except ValueError as exc:  # setup that cannot work (grid does not fit, bad world)
        print(f"marsupial experiment paper-grid: {exc}", file=sys.stderr)
        return 2
    except DistributedSetupError as exc:
        print(f"marsupial experiment paper-grid: {exc}", file=sys.stderr)
        return 2
    paths = write_outputs(result, Path(args.out), command=_command_line(args))
    log.info("report: %s", paths["report"])
    if args.json:
        keep = ("methods", "offline", "offline_by_flight", "improvement", "checks", "sweep", "paper_table_i", "setup",
                "wall_time_s")
        slim = {k: result[k] for k in keep}
        for m in slim["methods"].values():
            m.pop("failures", None)
        print(json.dumps(slim, indent=1))
    else:
        print(paths["report"].read_text())
        print(f"files in {args.out}: " + ", ".join(p.name for p in paths.values()))
    return 0


def add_commands(sub: argparse._SubParsersAction) -> None:
    """Register ``marsupial experiment`` and its ``paper-grid`` subcommand."""
    exp = sub.add_parser("experiment", help="reproducible experiments (the paper's, in simulation)",
                         description="Reproducible experiments run in-process on the PyBullet sim.")
    exp_sub = exp.add_subparsers(dest="experiment", metavar="EXPERIMENT", required=True)
    pg = exp_sub.add_parser(
        "paper-grid", help="the paper's 24-target grid, each localizer closed in the loop (Table I, Fig. 7)",
        description=(
            "Reproduce Sec. V of Xiao et al. (SSRR 2018) in simulation, in-process (no ROS, "
            "deterministic): studio world, 24 targets on a 0.5 m grid in the -45 deg azimuth plane, "
            "each flown once with each localizer closed in the loop, hover recorded after settling; "
            "Table I's tracking error (true hover vs target) and the localization error (estimate vs "
            "truth); every estimator also run on the same recorded data; a sweep of reel tension. "
            "--setup ground_station (default, the paper's): reel fixed on the floor, length mode "
            "driven to each method's model arc length, Eq. 21 navigation. --setup ugv: reel on the "
            "parked UGV 0.45 m up, constant tension. Writes report.md, results.json, trials.csv and "
            "PNG figures to --out."))
    pg.add_argument("--out", default="paper-grid-results", help="output folder (default: ./paper-grid-results)")
    pg.add_argument("--json", action="store_true", help="print the numbers as one JSON object on stdout")
    pg.add_argument("--points", type=_positive_int, default=None,
                    help="fly only N grid targets spread over the tether lengths (default: all 24)")
    pg.add_argument("--sweep-points", type=_positive_int, default=None,
                    help="targets per sweep tension (default: same as --points)")
    from marsupial.paper_experiment.defaults import (DEFAULT_KI, DEFAULT_MAX_RATE_M_S, DEFAULT_SWEEP_N,
                                                     DEFAULT_TENSION_N)

    from marsupial.paper_experiment.defaults import DEFAULT_SETUP, SETUPS

    pg.add_argument("--setup", choices=SETUPS, default=DEFAULT_SETUP,
                    help="ground_station (default): the paper's setup, reel on the floor in length mode, "
                         "targets 0.5-2 m above the reel; ugv: reel on the parked UGV 0.45 m above the floor, "
                         "constant tension, targets 0.5-2 m above the floor")
    pg.add_argument("--tension", type=_positive_float, default=DEFAULT_TENSION_N,
                    help=f"reel tension of the ugv setup's main run [N] (default {DEFAULT_TENSION_N}; the "
                         "ground station's reel runs in length mode)")
    pg.add_argument("--tensions", type=_positive_float, nargs="+", default=list(DEFAULT_SWEEP_N),
                    metavar="N", help="reel tensions of the sweep [N] (default: "
                    + " ".join(f"{t:g}" for t in DEFAULT_SWEEP_N) + ")")
    pg.add_argument("--no-sweep", action="store_true", help="skip the tension sweep")
    pg.add_argument("--methods", nargs="+", choices=("straight", "paper", "catenary"),
                    default=["straight", "paper", "catenary"], help="localizers to fly (default: all three)")
    pg.add_argument("--hover", type=_positive_float, default=5.0, help="hover recorded per target [s] (default 5)")
    pg.add_argument("--settle-max", type=_positive_float, default=15.0,
                    help="longest settling time per target after arriving [s] (default 15)")
    pg.add_argument("--settle-min", type=_positive_float, default=5.0,
                    help="shortest settling time per target after arriving [s] (default 5: the tether's "
                         "swing must die out)")
    pg.add_argument("--ki", type=_positive_float, default=DEFAULT_KI,
                    help=f"integral gain of the set-point correction on the estimate [1/s] (default {DEFAULT_KI:g})")
    pg.add_argument("--max-rate", type=_positive_float, default=DEFAULT_MAX_RATE_M_S,
                    help=f"set point speed limit [m/s] (default {DEFAULT_MAX_RATE_M_S:g})")
    pg.add_argument("--nav", choices=("position", "tether"), default=None,
                    help="position: the UAV's set point corrected until the estimate sits on the target "
                         "(default for --setup ugv); tether: the paper's Eq. 21 PID loops on length, elevation, "
                         "azimuth (default for --setup ground_station)")
    pg.add_argument("--seed", type=int, default=0, help="sim noise seed (default 0)")
    pg.add_argument("--world", default="studio", help="world (default studio, the paper's 2.5 m cube)")
    pg.add_argument("--quiet", action="store_true", help="no per-trial progress lines on stderr")
    dist = pg.add_mutually_exclusive_group()
    dist.add_argument("--workers", type=_positive_int, default=None, metavar="N",
                      help="fly the flights (each method's pass, each sweep tension) as tasks on an embedded Dask "
                           "LocalCluster of N worker processes (same tables as the serial run)")
    dist.add_argument("--scheduler", default=None, metavar="ADDRESS",
                      help="send the flights to an existing Dask cluster (e.g. tcp://127.0.0.1:8786)")
    pg.set_defaults(func=_paper_grid)
