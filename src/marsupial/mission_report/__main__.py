"""``python -m marsupial.mission_report MISSION_DIR``: write the report of a finished mission."""

from __future__ import annotations

import argparse
import logging
import sys


def main(argv: list[str] | None = None) -> int:
    """Write report.md/report.html for each folder given; returns the exit code."""
    parser = argparse.ArgumentParser(prog="python -m marsupial.mission_report",
                                     description="Write report.md and report.html into mission output folders.")
    parser.add_argument("folders", nargs="+", help="mission output folder(s)")
    parser.add_argument("--namespace", default=None, help="the team to report on in a several-team recording "
                        "(e.g. /team1; default: every team of summary.json, else the root namespace)")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    from pathlib import Path

    from marsupial.mission_report import write_report

    rc = 0
    for f in args.folders:
        if not Path(f).is_dir():
            print(f"{f}: not a folder", file=sys.stderr)
            rc = 2
            continue
        print(write_report(f, namespace=args.namespace))
    return rc


if __name__ == "__main__":
    sys.exit(main())
