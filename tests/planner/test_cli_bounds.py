"""``marsupial plan`` flags out of bounds (issue 13): one message naming the flag, exit 2, no traceback;
Ctrl-C stops a long solve; a long tether in a small world still finds its UGV goal."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

from marsupial.cli import main as marsupial_main
from tether_planner.checker import TeamChecker
from tether_planner.options import TeamModel, TetherOptions
from tether_planner.planning import PlanRequest, choose_ugv_goal, plan
from tether_planner.world import load_world

BASE = ["plan", "--start", "-2.5", "0", "1.45", "--goal", "2", "1.5", "1.5"]


@pytest.mark.parametrize("extra, flag", [
    (["--seed", "-1"], "--seed"),
    (["--time", "2e10"], "--time"),
    (["--time", "0"], "--time"),
    (["--time", "nan"], "--time"),
    (["--step", "-1"], "--step"),
    (["--step", "nan"], "--step"),
    (["--step", "1e-7"], "--step"),
    (["--slack", "-0.1"], "--slack"),
    (["--max-length", "0"], "--max-length"),
    (["--clearance", "1e200"], "--clearance"),
    (["--reel-height", "-1"], "--reel-height"),
    (["--start", "nan", "0", "1"], "--start"),
])
def test_bad_flag_is_one_message_naming_it(extra, flag, capsys) -> None:
    argv = BASE + extra if extra[0] != "--start" else ["plan", *extra, "--goal", "2", "1.5", "1.5"]
    try:
        code = marsupial_main(argv)
    except SystemExit as exc:  # argparse's own refusal (non-finite numbers): also exit 2, one line
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert flag in err and "Traceback" not in err


def test_plan_request_seed_and_budget_are_checked() -> None:
    w = load_world("cluttered")
    r = plan(w, PlanRequest(uav_start=(-2.5, 0, 1.45), uav_goal=(2, 1.5, 1.5), ugv_start=(-2.5, 0, 0), seed=-1))
    assert r.status == "error" and "seed" in r.reason
    r = plan(w, PlanRequest(uav_start=(-2.5, 0, 1.45), uav_goal=(2, 1.5, 1.5), ugv_start=(-2.5, 0, 0), time_budget=2e10))
    assert r.status == "error" and "time_budget" in r.reason


def test_long_tether_in_a_small_world_finds_its_ugv_goal() -> None:
    """With a 35 m tether the candidate disc is far larger than the 8 x 5 m world; the goal is reachable."""
    w = load_world("cluttered")
    model = TeamModel(tether=TetherOptions(max_length=35.0))
    full = TeamChecker(w, model)
    pose, _ = choose_ugv_goal(full, (-2.5, 0.0, 0.0), (2.0, 1.5, 1.5))
    assert pose is not None and full.valid(pose, (2.0, 1.5, 1.5))[0]
    r = plan(w, PlanRequest(uav_start=(-2.5, 0, 1.45), uav_goal=(2, 1.5, 1.5), ugv_start=(-2.5, 0, 0),
                            time_budget=5.0), model)
    assert r.status == "solved", r.reason


def test_ctrl_c_stops_an_endless_optimizing_solve() -> None:
    p = subprocess.Popen([sys.executable, "-m", "marsupial.cli", *BASE, "--planner", "RRTstar", "--optimize",
                          "--time", "1e9"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    # wait (bounded) until the solve has started: the CLI says so on stderr
    first = p.stderr.readline()
    assert "planning with RRTstar" in first, first
    p.send_signal(signal.SIGINT)
    t0 = time.monotonic()
    out, err = p.communicate(timeout=30)
    assert time.monotonic() - t0 < 10
    assert "interrupted" in err and "Traceback" not in err
    assert p.returncode in (0, 1)
    assert "status:" in out
