"""Several teams in one world: inter-team rules, joint planning, the crossing re-check, the benchmark."""

from __future__ import annotations

import json

import numpy as np
import pytest

from marsupial.cli import main as marsupial_main
from tether_planner.benchmark import database_summary
from tether_planner.options import TeamModel
from tether_planner.team_benchmark import (TeamBenchmarkConfig, make_team_problems, run_team_benchmark, summarize)
from tether_planner.team_file import TeamFileError, parse_teams
from tether_planner.team_recheck import recheck_teams
from tether_planner.team_rules import (TETHER_TETHER, UAV_TETHER, MultiTeamChecker, rects_overlap,
                                       segment_distance_3d)
from tether_planner.teams import TeamSpec, merge_timed_paths, plan_teams
from tether_planner.tether_shape import catenary_shapes
from tether_planner.world import load_world

# team1 crosses to room B, team2 to room A: both tethers must pass the one doorway
CROSSING = [TeamSpec("team1", (-3.0, -1.0, 0.0), (-3.0, -1.0, 1.45), (2.0, 1.5, 1.5)),
            TeamSpec("team2", (3.0, 0.0, 3.14), (3.0, 0.0, 1.45), (-2.5, 1.0, 1.5))]


def test_segment_distance_matches_sampling() -> None:
    rng = np.random.default_rng(3)
    p0, p1, q0, q1 = (rng.uniform(-1, 1, (200, 3)) for _ in range(4))
    d = segment_distance_3d(p0, p1, q0, q1)
    t = np.linspace(0, 1, 301)
    a = p0[:, None] + (p1 - p0)[:, None] * t[None, :, None]
    b = q0[:, None] + (q1 - q0)[:, None] * t[None, :, None]
    brute = np.linalg.norm(a[:, :, None] - b[:, None, :], axis=-1).min(axis=(1, 2))
    assert np.all(d <= brute + 1e-12)
    assert np.all(brute - d < 0.02)


def test_rectangles_overlap() -> None:
    a = np.array([[0.0, 0.0, 0.0]] * 3)
    b = np.array([[0.9, 0.0, 0.0], [1.1, 0.0, 0.0], [0.0, 0.69, np.pi / 2]])
    assert rects_overlap(a, b, 1.0, 0.7, 0.0).tolist() == [True, False, True]


def test_inter_team_rules_never_miss_a_close_tether() -> None:
    """Random joint states: whenever the sampled tethers come within the clearance of each other (or a UAV of
    the other tether), the checker says so (its screens are conservative)."""
    w = load_world("cluttered")
    mc = MultiTeamChecker(w, 2)
    rng = np.random.default_rng(0)
    k = 120
    g = np.zeros((k, 2, 3))
    u = np.zeros((k, 2, 3))
    g[..., 0], g[..., 1], g[..., 2] = rng.uniform(-3.5, 3.5, (k, 2)), rng.uniform(-2, 2, (k, 2)), rng.uniform(-3, 3, (k, 2))
    u[..., 0], u[..., 1], u[..., 2] = rng.uniform(-3.7, 3.7, (k, 2)), rng.uniform(-2.2, 2.2, (k, 2)), rng.uniform(0.3, 2.7, (k, 2))
    codes = mc.inter_reasons(g, u)
    c = mc.rules.clearance
    seen_tt = 0
    for i in range(k):
        if codes[i] not in (0, TETHER_TETHER, UAV_TETHER):
            continue
        reel = mc.team.reel_positions(g[i])
        L = mc.team.tether_lengths(reel, u[i])
        pa, pb = (catenary_shapes(reel[t], u[i, t], L[t], 401).points[0] for t in range(2))
        d = segment_distance_3d(pa[:-1, None], pa[1:, None], pb[None, :-1], pb[None, 1:]).min()
        dut = min(np.linalg.norm(pb - u[i, 0], axis=1).min(), np.linalg.norm(pa - u[i, 1], axis=1).min())
        if d < c or dut < mc.model.uav.radius + c:
            assert codes[i] != 0, (i, d, dut)
        seen_tt += codes[i] == TETHER_TETHER
    assert seen_tt > 0


def test_recheck_counts_a_tether_swept_through_another() -> None:
    """team2's UAV flies through the middle of team1's tether: its tether passes through it (one crossing,
    and one UAV-tether contact)."""
    w = load_world("cluttered")
    mc = MultiTeamChecker(w, 2)
    g1, u1 = np.array([-3.0, -1.5, 0.0]), np.array([-1.0, -1.5, 1.5])
    reel = mc.team.reel_positions(g1)
    mid = catenary_shapes(reel, u1, mc.team.tether_lengths(reel, u1), 101).points[0, 50]
    g = np.array([[g1, [mid[0], 0.0, 0.0]]] * 2)
    u = np.array([[u1, mid + [0.0, 0.5, 0.0]], [u1, mid - [0.0, 0.5, 0.0]]])
    rc = recheck_teams(w, g, u)
    assert not rc.ok and rc.crossings == 1 and rc.contacts == 1, rc
    assert "cross" in rc.reason
    # the same with team2's UAV staying 0.5 m away: nothing
    u2 = u.copy()
    u2[1, 1] = u2[0, 1]
    rc2 = recheck_teams(w, g, u2)
    assert rc2.ok and rc2.crossings == 0 and rc2.contacts == 0, rc2


def test_joint_plan_through_one_doorway_does_not_cross() -> None:
    w = load_world("cluttered")
    r = plan_teams(w, CROSSING, time_budget=10.0, mode="joint")
    assert r.status == "solved", r.reason
    assert len(r.paths) == 2 and len(r.paths[0]) == len(r.paths[1])
    g, u = r.arrays()
    np.testing.assert_allclose(u[-1], [s.uav_goal for s in CROSSING])
    mc = MultiTeamChecker(w, 2)
    assert all(mc.motion_valid(g[i], u[i], g[i + 1], u[i + 1]) for i in range(len(g) - 1))
    rc = recheck_teams(w, g, u)
    assert rc.ok and rc.crossings == 0, rc


def test_plan_teams_reports_bad_input() -> None:
    w = load_world("cluttered")
    assert "seed" in plan_teams(w, CROSSING, seed=-1).reason
    assert plan_teams(w, CROSSING, time_budget=float("nan")).status == "error"
    bad = [CROSSING[0], TeamSpec("team1", CROSSING[1].ugv_start, CROSSING[1].uav_start, CROSSING[1].uav_goal)]
    assert "unique" in plan_teams(w, bad).reason
    nan = [CROSSING[0], TeamSpec("team2", (np.nan, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, 1.0, 1.0))]
    assert "team2.ugv_start" in plan_teams(w, nan).reason
    both = [CROSSING[0], TeamSpec("team2", CROSSING[0].ugv_start, CROSSING[0].uav_start, (1.0, 1.0, 1.0))]
    r = plan_teams(w, both)
    assert r.status == "invalid_start" and "UGVs of two teams collide" in r.reason


def test_timed_merge_keeps_each_team_on_its_path() -> None:
    a = (np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]), np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 1.0]]))
    b = (np.array([[0.0, 2.0, 0.0], [0.0, 2.0, 0.0], [0.0, 3.0, 0.0]]), np.array([[0.0, 2.0, 1.0], [0.0, 2.0, 2.0], [0.0, 3.0, 2.0]]))
    G, U = merge_timed_paths([a, b])
    # team a takes 2 s (UGV 0.5 m/s), team b 1 s + 2 s: joint vertices at 0, 1, 2, 3 s
    assert G.shape == (4, 2, 3)
    np.testing.assert_allclose(G[:, 0, 0], [0.0, 0.5, 1.0, 1.0])
    np.testing.assert_allclose(U[:, 1, 2], [1.0, 2.0, 2.0, 2.0])
    np.testing.assert_allclose(G[:, 1, 1], [2.0, 2.0, 2.5, 3.0])


def test_team_file_errors_name_the_field() -> None:
    with pytest.raises(TeamFileError, match=r"teams\[0\] \(a\): missing uav_goal"):
        parse_teams({"teams": [{"name": "a", "ugv_start": [0, 0, 0]}]})
    with pytest.raises(TeamFileError, match="ugv_start: expected a list of 3 numbers"):
        parse_teams({"teams": [{"name": "a", "ugv_start": [0, 0], "uav_goal": [1, 1, 1]}]})
    with pytest.raises(TeamFileError, match="unique"):
        parse_teams({"teams": [{"name": "a", "ugv_start": [0, 0, 0], "uav_goal": [1, 1, 1]}] * 2})
    world, specs = parse_teams({"world": "cluttered", "teams": [{"ugv_start": [0, 0, 0], "uav_goal": [1, 1, 1]}]},
                               TeamModel())
    assert world == "cluttered" and specs[0].name == "team1" and specs[0].uav_start == (0.0, 0.0, 1.45)


def test_plan_teams_cli(tmp_path, capsys) -> None:
    f = tmp_path / "two.yaml"
    f.write_text("world: cluttered\nteams:\n"
                 "  - {name: team1, ugv_start: [-3.0, -1.0, 0.0], uav_goal: [-2.0, -1.0, 1.5]}\n"
                 "  - {name: team2, ugv_start: [3.0, 0.0, 3.14], uav_goal: [2.5, 0.5, 1.5]}\n")
    assert marsupial_main(["plan", "--teams", str(f), "--time", "5", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "solved" and [t["name"] for t in d["teams"]] == ["team1", "team2"]
    assert d["revalidation"]["ok"] and d["revalidation"]["crossings"] == 0
    f.write_text("teams: 3\n")
    assert marsupial_main(["plan", "--teams", str(f)]) == 2
    assert "teams: expected a list" in capsys.readouterr().err


def test_small_team_benchmark(tmp_path) -> None:
    w = load_world("cluttered")
    problems = make_team_problems([w], 2, 1, seed=5)
    assert len(problems) == 1 and len(problems[0].specs) == 2
    again = make_team_problems([w], 2, 1, seed=5)
    assert again[0].specs == problems[0].specs
    cfg = TeamBenchmarkConfig(planners=("RRTConnect",), time_budget=2.0, out_dir=tmp_path, plots=False)
    res = run_team_benchmark(problems, cfg)
    s = summarize(res)
    assert set(s["RRTConnect"]) == {"tether-aware", "sequential", "auto", "baseline", "one-at-a-time"}
    for mode, st in s["RRTConnect"].items():
        assert {"crossings", "runs_with_crossings", "success_rate", "median_time_s"} <= set(st)
    db = database_summary(res.database)
    assert len(db["experiments"]) == 5 and {e["kind"] for e in db["experiments"]} == {"teams2"}
    assert db["runs"] == 5
    import sqlite3
    with sqlite3.connect(str(res.database)) as conn:
        cols = [r[1] for r in conn.execute("PRAGMA table_info(runs)")]
    assert "tether_crossings" in cols


def test_bench_teams_flag_errors(capsys) -> None:
    assert marsupial_main(["bench", "planners", "--teams", "9"]) == 2
    assert "--teams: expected 1 to 6" in capsys.readouterr().err
    assert marsupial_main(["bench", "planners", "--modes", "one-at-a-time"]) == 2
    assert "need --teams" in capsys.readouterr().err


def test_sequential_moves_one_team_at_a_time() -> None:
    w = load_world("cluttered")
    far = [TeamSpec("team1", (-3.0, -1.0, 0.0), (-3.0, -1.0, 1.45), (-2.0, -1.0, 1.5)),
           TeamSpec("team2", (3.0, 0.0, 3.14), (3.0, 0.0, 1.45), (2.5, 0.5, 1.5))]
    r = plan_teams(w, far, time_budget=5.0, mode="sequential")
    assert r.status == "solved", r.reason
    g, u = r.arrays()
    moving = (np.abs(np.diff(g, axis=0)).sum(-1) + np.abs(np.diff(u, axis=0)).sum(-1)) > 0   # (W-1, N)
    assert (moving.sum(axis=1) <= 1).all()
    assert recheck_teams(w, g, u).ok
    auto = plan_teams(w, far, time_budget=5.0, mode="auto")
    assert auto.status == "solved" and recheck_teams(w, *auto.arrays()).ok


def test_auto_is_the_joint_search() -> None:
    """``auto`` runs the joint search (the measured best; the independent and sequential attempts it
    used to try first only took budget from it): two teams far apart in separate rooms move at the
    same time, and the answer passes the dense re-check and the joint motion validator on every
    joint motion."""
    w = load_world("cluttered")
    far = [TeamSpec("team1", (-3.0, -1.0, 0.0), (-3.0, -1.0, 1.45), (-2.0, -1.0, 1.5)),
           TeamSpec("team2", (3.0, 0.0, 3.14), (3.0, 0.0, 1.45), (2.5, 0.5, 1.5))]
    auto = plan_teams(w, far, time_budget=5.0, mode="auto")
    assert auto.status == "solved" and "joint" in auto.reason, auto.reason
    g, u = auto.arrays()
    moving = (np.abs(np.diff(g, axis=0)).sum(-1) + np.abs(np.diff(u, axis=0)).sum(-1)) > 0
    assert (moving.sum(axis=1) == 2).any()          # both teams move at once somewhere
    assert recheck_teams(w, g, u).ok
    truth = MultiTeamChecker(w, 2, tether_aware=True)
    assert all(truth.motion_valid(g[i], u[i], g[i + 1], u[i + 1]) for i in range(len(g) - 1))
