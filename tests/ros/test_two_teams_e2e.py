"""Two teams in one run over real DDS (issue #11): the built-in ``two_teams`` mission in a short
form (its first 14 s: both UGVs drive toward the doorway with their UAVs tethered above them),
every node in its own process, each team in its namespace. Checks from the recording: both teams'
poses under ``/team1`` and ``/team2`` with prefixed frames, one tree per team in ``/tf``, no
root-namespace team topics; summary.json with each team's errors and status ok; the report over
both teams."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from marsupial.mission import read_mission_text
from marsupial.recording import read_messages, topic_counts

pytestmark = pytest.mark.ros   # about 30 s on the 2-core machine: not marked slow, it runs in CI

SHORT_S = 14.0


def short_two_teams(path: Path) -> Path:
    """two_teams.yaml cut to its first SHORT_S seconds (the targets after that dropped)."""
    data = yaml.safe_load(read_mission_text("two_teams"))
    data["duration"] = SHORT_S
    for team in data["teams"]:
        team["uav"]["targets"] = [t for t in team["uav"]["targets"] if t["t"] < SHORT_S]
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_two_teams_short_run(ros_env: dict[str, str], tmp_path: Path) -> None:
    mission = short_two_teams(tmp_path / "two_teams_short.yaml")
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "marsupial.cli", "mission", "run", str(mission), "--out", str(out),
                           # real time: flat out, the sim outruns the nodes on a loaded machine (20 % of
                           # the poses seen once under load, README_ros *Run a mission*)
                           "--speed", "1", "--no-progress", "--domain-id", ros_env["ROS_DOMAIN_ID"]],
                          capture_output=True, text=True, timeout=600)
    summary = json.loads((out / "summary.json").read_text())
    assert proc.returncode == 0, (proc.stdout[-3000:], proc.stderr[-3000:], summary.get("reason"))
    assert summary["status"] == "ok" and summary["verdict"]["status"] == "ok"
    assert set(summary["teams"]) == {"team1", "team2"}
    for team, sec in summary["teams"].items():
        assert sec["namespace"] == f"/{team}" and sec["status"] == "ok", (team, sec.get("verdict"))
        il = sec["localization"]["in_loop"]
        assert il["poses_reel_recorded"] > 50 and il["poses_odom_recorded"] > 50, team
        assert math.isfinite(il["pose_reel"]["mean"]) and il["pose_reel"]["mean"] < 0.5, (team, il["pose_reel"])
        assert math.isfinite(il["pose_odom"]["mean"]), team
    for team in ("team1", "team2"):
        assert f"team {team} (/{team}): ok" in proc.stdout
    # the two teams' errors are their own: different streams, different numbers
    m1 = summary["teams"]["team1"]["localization"]["in_loop"]["pose_reel"]["mean"]
    m2 = summary["teams"]["team2"]["localization"]["in_loop"]["pose_reel"]["mean"]
    assert m1 != m2

    bag = out / "bag"
    counts = topic_counts(bag)
    for team in ("team1", "team2"):
        for topic in ("uav/pose", "uav/pose_reel", "ugv/odom", "tether/state", "sim/ground_truth/uav"):
            assert counts.get(f"/{team}/{topic}", 0) > 20, (team, topic, counts)
    for root in ("/uav/pose", "/uav/pose_reel", "/ugv/odom", "/tether/state"):
        assert root not in counts, root   # nothing of a team in the root namespace
    frame_ids: dict[str, set[str]] = {}
    tf_edges: set[tuple[str, str]] = set()
    topics = ["/team1/uav/pose", "/team2/uav/pose", "/team1/uav/pose_reel", "/team2/uav/pose_reel",
              "/team1/ugv/odom", "/team2/ugv/odom", "/tf"]
    for topic, _, _, msg in read_messages(bag, topics):
        if topic == "/tf":
            tf_edges |= {(t.header.frame_id, t.child_frame_id) for t in msg.transforms}
            continue
        frame_ids.setdefault(topic, set()).add(msg.header.frame_id)
    for team in ("team1", "team2"):
        assert frame_ids[f"/{team}/uav/pose"] == {f"{team}/odom"}
        assert frame_ids[f"/{team}/uav/pose_reel"] == {f"{team}/reel"}
        assert frame_ids[f"/{team}/ugv/odom"] == {f"{team}/odom"}
        assert (f"{team}/odom", f"{team}/base_link") in tf_edges and ("map", f"{team}/odom") in tf_edges
    # the report shows every team
    report = (out / "report.md").read_text()
    assert "report_team1.md" in report and "report_team2.md" in report
    assert (out / "report_team1.md").exists() and (out / "report_team2.html").exists()
