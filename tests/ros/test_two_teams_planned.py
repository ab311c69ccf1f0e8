"""Two teams that each plan (issue #11): every team gets its own planner and navigation node in
its namespace (planning each team alone, as the planner does today); the navigation node's
``uav/goal`` remap is relative, so it holds inside ``/team1`` too. Checked from the recording:
each team's planned paths under its namespace in its own frame, and each UAV reaches its goal."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from marsupial.recording import read_messages, topic_counts

pytestmark = [pytest.mark.ros, pytest.mark.slow]

GOALS = {"team1": [-2.2, 0.9, 1.2], "team2": [2.2, -0.9, 1.3]}
MISSION = {
    "name": "two_teams_planned", "world": "cluttered", "duration": 22.0, "seed": 1,
    "teams": [
        {"name": name, "ugv": {"start": start, "max_speed": 0.2},
         "uav": {"targets": [{"t": 0.0, "position": [0.6, 0.0, 1.0], "frame": "reel"},
                             {"t": 18.0, "position": [0.6, 0.0, 1.0], "frame": "reel"}],
                 "goals": [{"t": 2.0, "position": GOALS[name], "frame": "map"}], "max_speed": 0.2},
         "planner": {"planner": "RRTConnect", "kind": "uav", "time_budget": 1.0, "max_tether_length": 3.0},
         "navigation": {"cruise_speed": 0.25},
         "tether": {"mode": "tension", "tension": 0.5, "winch_gain": 0.6}}
        for name, start in (("team1", [-3.0, 0.0, 0.0]), ("team2", [3.0, -0.3, 3.14159]))],
}


def test_two_teams_each_plan_in_their_namespace(ros_env: dict[str, str], tmp_path: Path) -> None:
    mission = tmp_path / "planned.yaml"
    mission.write_text(yaml.safe_dump(MISSION, sort_keys=False))
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "marsupial.cli", "mission", "run", str(mission), "--out", str(out),
                           "--speed", "1", "--no-progress", "--domain-id", ros_env["ROS_DOMAIN_ID"]],
                          capture_output=True, text=True, timeout=900)
    summary = json.loads((out / "summary.json").read_text())
    assert proc.returncode in (0, 3), (proc.stdout[-3000:], proc.stderr[-3000:], summary.get("reason"))
    for team in ("team1", "team2"):
        assert f"{team}.planner" in summary["processes"] and f"{team}.navigation" in summary["processes"]
    counts = topic_counts(out / "bag")
    for team in ("team1", "team2"):
        assert counts.get(f"/{team}/uav/path", 0) >= 1, (team, counts)
        assert counts.get(f"/{team}/navigation/hold", 0) >= 1, (team, counts)
    assert "/uav/path" not in counts and "/navigation/hold" not in counts
    frames: dict[str, set[str]] = {}
    closest = {t: np.inf for t in GOALS}
    topics = [f"/{t}/{k}" for t in GOALS for k in ("uav/path", "sim/ground_truth/uav")]
    for topic, _, _, msg in read_messages(out / "bag", topics):
        team = topic.split("/")[1]
        if topic.endswith("uav/path"):
            frames.setdefault(team, set()).add(msg.header.frame_id)
        else:
            p = msg.pose.position
            closest[team] = min(closest[team], float(np.linalg.norm(np.array([p.x, p.y, p.z]) - GOALS[team])))
    assert frames == {"team1": {"team1/odom"}, "team2": {"team2/odom"}}
    for team, d in closest.items():
        assert d < 0.4, (team, d)   # navigation.goal_tolerance 0.3 m, plus the odometry's drift
    # and summary.json scores each team's own goal from its own topics and planner status
    for team in ("team1", "team2"):
        planning = summary["teams"][team]["planning"]
        assert planning["planner_answers"], (team, planning)
        assert planning["uav_paths"], (team, planning)
        assert planning["goals"][0]["closest_m"] is not None and planning["goals"][0]["closest_m"] < 0.4, planning
