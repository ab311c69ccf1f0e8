"""End to end over real DDS: a short PLANNED mission (``uav.goals``) through ``marsupial mission run``.

The executor sends the goal on ``/uav/goal``; the planner node (tether-aware OMPL) publishes
``/uav/path``, ``/ugv/path`` and ``/tether/length_schedule``; the navigation node flies the path
closed on ``/uav/pose``. Checked: the planner produced a path, the UAV (ground truth) reached the
goal region, the report files exist, the recording reads back. And a goal the planner cannot
solve fails the mission with the planner's reason instead of hanging.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from marsupial.recording import read_messages, topic_counts

pytestmark = pytest.mark.ros

SHORT = {
    "name": "planned_hop",
    "description": "CI-sized planned mission: one tether-aware planned hop, then hold.",
    "world": "cluttered",
    "duration": 18.0,
    "settle_time": 2.0,
    "localizer": {"method": "catenary"},
    "uav": {"targets": [{"t": 0.0, "position": [0.6, 0.0, 0.9], "frame": "reel"}],
            "goals": [{"t": 1.0, "position": [-1.3, 0.4, 1.3], "frame": "map"}]},
    "planner": {"time_budget": 1.0, "max_tether_length": 6.0, "retries": 1},
    "navigation": {"cruise_speed": 0.25, "goal_tolerance": 0.3},
    "tether": {"mode": "tension", "tension": 0.5, "winch_gain": 0.6},
    "limits": {"startup_timeout": 60.0, "wall_timeout": 120.0},
}


def _run(tmp_path: Path, ros_env: dict[str, str], mission: dict, name: str, timeout: float = 150.0):
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(mission, sort_keys=False))
    out = tmp_path / f"out_{name}"
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "marsupial.cli", "mission", "run", str(path), "--out", str(out),
                           "--speed", "2", "--no-progress", "--domain-id", ros_env["ROS_DOMAIN_ID"]],
                          env=ros_env, capture_output=True, text=True, timeout=timeout)
    return proc, out, time.monotonic() - t0


@pytest.mark.slow
def test_planned_mission_reaches_the_goal_and_writes_the_report(tmp_path: Path, ros_env) -> None:
    proc, out, wall = _run(tmp_path, ros_env, SHORT, "hop")
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok"
    plan = summary["planning"]
    # the planner answered OK and published a path that ends at the goal (odom = map - start pose)
    assert plan["planner_failures"] == 0 and plan["planner_answers"] and plan["planner_answers"][0]["ok"]
    assert plan["uav_paths"] and plan["uav_paths"][0]["poses"] >= 2 and plan["ugv_paths"] >= 1
    end = plan["uav_paths"][0]["end_odom"]
    assert abs(end[0] - (-1.3 + 2.5)) < 1e-6 and abs(end[1] - 0.4) < 1e-6 and abs(end[2] - 1.3) < 1e-6
    assert plan["length_schedules"] and plan["length_schedules"][0]["n"] == plan["uav_paths"][0]["poses"]
    # the UAV really got there (ground truth), flying on the localizer's estimate
    goal = plan["goals"][0]
    assert goal["reached"], goal
    assert goal["final_m"] < 0.3
    # report files, well formed
    for name in ("report.md", "report.html", "report_map.png", "report_localization_error.png", "report_tether.png"):
        assert (out / name).stat().st_size > 0, name
    md = (out / "report.md").read_text()
    assert "Mission report" in md and "## Planned goals" in md and "| 0 | 1 |" in md
    assert (out / "report_map.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert summary["report"].endswith("report.md")
    assert f"report: {out / 'report.md'}" in proc.stdout
    # the recording reads back, with the planner's and the navigation's topics in it
    counts = topic_counts(out / "bag")
    for topic in ("/uav/path", "/ugv/path", "/tether/length_schedule", "/uav/goal", "/uav/cmd", "/uav/pose"):
        assert counts.get(topic, 0) > 0, (topic, counts)
    n_path = sum(1 for _ in read_messages(out / "bag", ["/uav/path"]))
    assert n_path == counts["/uav/path"]
    assert summary["localization"]["offline"]["catenary"]["mean"] < summary["localization"]["offline"]["straight"]["mean"]
    assert wall < 60.0, f"planned CI mission took {wall:.0f} s wall"


def test_unsolvable_goal_fails_the_mission_with_the_planners_reason(tmp_path: Path, ros_env) -> None:
    bad = json.loads(json.dumps(SHORT))
    bad["name"] = "planned_into_crate"
    bad["uav"]["goals"] = [{"t": 1.0, "position": [-2.0, 1.6, 0.25], "frame": "map"}]   # inside crate_a
    bad["planner"] = {"time_budget": 0.3, "retries": 1}
    proc, out, wall = _run(tmp_path, ros_env, bad, "crate", timeout=120.0)
    assert proc.returncode == 1, proc.stdout[-2000:] + proc.stderr[-3000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed"
    assert "planning failed" in summary["reason"] and "goal 0" in summary["reason"], summary["reason"]
    assert "2 time(s)" in summary["reason"]                      # tried, re-planned once, gave up
    answers = summary["planning"]["planner_answers"]
    assert answers and not any(a["ok"] for a in answers)
    assert (out / "report.md").exists()                          # a failed run still gets its report
    assert wall < 60.0
