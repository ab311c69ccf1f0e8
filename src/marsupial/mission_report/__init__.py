"""Mission reports: ``write_report(out_dir)`` turns a mission folder (MCAP recording and
summary.json) into report.md / report.html with a map, error and tether plots."""

from marsupial.mission_report.report import write_report

__all__ = ["write_report"]
