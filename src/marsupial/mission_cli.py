"""``marsupial demo`` (and, later, ``marsupial mission``): what a user runs first."""

from __future__ import annotations

import argparse


def _demo(args: argparse.Namespace) -> int:
    # Until the simulated mission exists, the demo runs the localizer on generated readings.
    from tether_localizer.demo import run_demo

    return run_demo(n=args.readings, seed=args.seed)


def add_commands(sub: argparse._SubParsersAction) -> None:
    """Register ``marsupial demo``."""
    demo = sub.add_parser("demo", help="run the default mission headless",
                          description="Run the default mission headless and print its results.")
    demo.add_argument("--readings", type=int, default=2000, help="generated readings (default 2000)")
    demo.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    demo.set_defaults(func=_demo)
