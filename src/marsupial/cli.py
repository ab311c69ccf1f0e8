"""The ``marsupial`` command: one entry point, subcommands contributed by each package.

Each package that offers commands has a ``cli`` module with two optional functions:

``add_commands(subparsers)``
    adds top-level subcommands (``marsupial localize``, ``marsupial mission`` ...);
``add_bench_commands(subparsers)``
    adds benchmarks under ``marsupial bench`` (``marsupial bench localizer`` ...).

Every parser sets ``func`` (``args -> int`` exit code) with ``set_defaults``. Modules import their
heavy dependencies (pybullet, ompl, rclpy) inside the handlers, so ``--help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys
from collections.abc import Sequence

from marsupial import __version__

#: Modules that contribute subcommands, in the order they appear in ``--help``.
COMMAND_MODULES: tuple[str, ...] = (
    "tether_localizer.cli",
    "marsupial_sim.cli",
    "tether_planner.cli",
    "marsupial.mission_cli",
    "marsupial.paper_experiment.cli",
    "marsupial.viz.cli",
    "marsupial.distributed_cli",
)


def _load(module_name: str):
    try:
        return importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        # A package that is not installed (or has no cli yet) contributes nothing.
        if exc.name and module_name.startswith(exc.name):
            return None
        raise


def build_parser() -> argparse.ArgumentParser:
    """Build the full ``marsupial`` argument parser."""
    parser = argparse.ArgumentParser(
        prog="marsupial",
        description="Marsupial UGV-UAV tools: localize, simulate, plan, benchmark, run missions.",
    )
    parser.add_argument("--version", action="version", version=f"marsupial {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="debug logging")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    bench = sub.add_parser("bench", help="benchmarks (speed, accuracy, planners)",
                           description="Benchmarks. Each prints a table, or one JSON object with --json.")
    bench_sub = bench.add_subparsers(dest="bench", metavar="BENCH", required=True)

    for name in COMMAND_MODULES:
        module = _load(name)
        if module is None:
            continue
        if hasattr(module, "add_commands"):
            module.add_commands(sub)
        if hasattr(module, "add_bench_commands"):
            module.add_bench_commands(bench_sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``marsupial`` console script; returns the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
