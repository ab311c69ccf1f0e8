"""The tether length as a planning variable (issue 15, ``TetherOptions.length_rule = "planned"``):
states shorter than their chord are refused, motions faster than the reel are refused, a goal near full
reach is planned and re-checked (the ``slack`` rule cannot reach it), the planned lengths respect the
pay-out rate, and the default rule is unchanged."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from marsupial.cli import main as marsupial_main
from tether_planner.checker import Reason, TeamChecker
from tether_planner.length_variable import choose_lengths, motion_duration, payout_rates
from tether_planner.ompl_setup import build_setup
from tether_planner.options import TeamModel, TetherOptions, UavModel, UgvModel
from tether_planner.planning import PlanRequest, densify, path_valid, plan
from tether_planner.revalidate import revalidate_path
from tether_planner.world import World

from planner_worlds import room

PARKED = (0.0, 0.0, 0.0)
PLANNED = TeamModel(tether=TetherOptions(length_rule="planned"))


def _arrays(result):
    return (np.array([w.ugv for w in result.waypoints]), np.array([w.uav for w in result.waypoints]),
            np.array([w.tether_length for w in result.waypoints]))


def _chord(checker: TeamChecker, ugv, uav) -> float:
    return float(np.linalg.norm(np.asarray(uav, float) - checker.reel_positions(ugv)[0]))


def corridor() -> World:
    """A 12 m corridor 2 m high, the UGV parked at its west end (x = -5): with the reel at 0.45 m and
    the UAV at most 1.75 m up, a 10 m tether with 5 % slack sags onto the floor beyond a chord of about
    4.5 m, so the ``slack`` rule (5 % up to the cap at the maximum length) cannot fly the UAV out to the
    east end, where a nearly taut tether is fine."""
    return World(name="corridor", bounds_min=(-6.0, -1.5, 0.0), bounds_max=(6.0, 1.5, 2.0), obstacles=(),
                 ground=True)


CORRIDOR_UGV = (-5.0, 0.0, 0.0)
CORRIDOR_START = (-4.0, 0.0, 1.0)
#: chord 9.98 m from the reel at (-5, 0, 0.45): within 1 % of the 10 m maximum
CORRIDOR_GOAL = (4.9, 0.0, 1.7)


# --- options ------------------------------------------------------------------------------
def test_options_are_validated_naming_the_field() -> None:
    with pytest.raises(ValueError, match="length_rule"):
        TetherOptions(length_rule="free")
    for bad in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="TetherOptions.payout_rate"):
            TetherOptions(length_rule="planned", payout_rate=bad)
    with pytest.raises(ValueError, match="UgvModel.speed"):
        UgvModel(speed=0.0)
    with pytest.raises(ValueError, match="UgvModel.yaw_rate"):
        UgvModel(yaw_rate=-1.0)
    with pytest.raises(ValueError, match="UavModel.speed"):
        UavModel(speed=math.nan)
    assert TetherOptions(length_rule="planned").planned and not TetherOptions().planned


# --- states -------------------------------------------------------------------------------
def test_state_with_a_length_below_the_chord_is_refused() -> None:
    w = room()
    chk = TeamChecker(w, PLANNED, check_ugv=False)
    uav = (2.0, 0.0, 1.5)
    c = _chord(chk, PARKED, uav)
    codes = chk.reasons(np.tile(PARKED, (4, 1)), np.tile(uav, (4, 1)), lengths=[0.9 * c, 1.02 * c, 10.5, math.nan])
    assert codes.tolist() == [Reason.TETHER_TOO_SHORT, Reason.OK, Reason.TETHER_TOO_LONG, Reason.NOT_FINITE]
    assert not chk.state_valid(PARKED, uav, length=0.9 * c)
    assert chk.state_valid(PARKED, uav, length=1.02 * c)
    assert chk.state_valid(PARKED, uav)                      # no length of its own: the slack rule's
    dense = chk.tether_reasons_dense(np.tile(PARKED, (2, 1)), np.tile(uav, (2, 1)), lengths=[0.9 * c, 1.02 * c])
    assert dense.tolist() == [Reason.TETHER_TOO_SHORT, Reason.OK]
    assert "shorter than the reel-UAV distance" in chk.explain(PARKED, uav, lengths=0.9 * c)
    # the catenary of the state's own length is what the shape checks use: 60 % slack sags onto the floor
    assert chk.reasons(PARKED, uav, lengths=1.6 * c)[0] == Reason.TETHER_BELOW_FLOOR
    # a chord beyond the maximum length is out of reach whatever the length
    far = (10.5, 0.0, 1.5)
    assert TeamChecker(room(half=12.0), PLANNED, check_ugv=False).reasons(PARKED, far, lengths=10.0)[0] \
        == Reason.TETHER_TOO_LONG


# --- motions ------------------------------------------------------------------------------
def test_motion_whose_length_change_exceeds_the_rate_is_refused() -> None:
    w = room()
    chk = TeamChecker(w, PLANNED, check_ugv=False)
    a, b = (2.0, 0.0, 1.5), (2.5, 0.0, 1.5)           # 0.5 m at 0.5 m/s: 1 s, the reel may change 0.5 m
    assert motion_duration(PLANNED, PARKED, a, PARKED, b) == pytest.approx(1.0)
    la = 1.02 * _chord(chk, PARKED, a)
    lb_ok = la + 0.46
    lb_fast = la + 0.58
    assert lb_ok >= _chord(chk, PARKED, b)
    assert chk.motion_valid(PARKED, a, PARKED, b, length_a=la, length_b=lb_ok)
    assert chk.motion_valid_dense(PARKED, a, PARKED, b, length_a=la, length_b=lb_ok)
    assert not chk.motion_valid(PARKED, a, PARKED, b, length_a=la, length_b=lb_fast)
    assert not chk.motion_valid_dense(PARKED, a, PARKED, b, length_a=la, length_b=lb_fast)
    # a faster reel makes the same motion valid
    fast = TeamChecker(w, TeamModel(tether=TetherOptions(length_rule="planned", payout_rate=1.0)), check_ugv=False)
    assert fast.motion_valid(PARKED, a, PARKED, b, length_a=la, length_b=lb_fast)
    # the length interpolates linearly: keeping the start's length, the tether is too short at the end
    assert not chk.motion_valid(PARKED, a, PARKED, b, length_a=la, length_b=la)
    # a length change without any motion is beyond any reel
    assert not chk.motion_valid(PARKED, a, PARKED, a, length_a=la, length_b=la + 0.01)
    with pytest.raises(ValueError, match="length_a"):
        chk.motion_valid(PARKED, a, PARKED, b, length_a=la)


def test_fast_motion_check_agrees_with_the_dense_one_on_planned_lengths() -> None:
    from tether_planner.world import Box

    w = room(Box(name="bar", center=(1.5, 0.0, 0.5), size=(0.02, 8.0, 0.02), kind="debris"))
    chk = TeamChecker(w, PLANNED)
    rng = np.random.default_rng(3)
    agree = valid = 0
    for _ in range(40):
        ga = np.array([rng.uniform(-2, 0), rng.uniform(-1, 1), rng.uniform(-3, 3)])
        gb = ga + np.array([rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)])
        ua = np.array([rng.uniform(-1, 3), rng.uniform(-2, 2), rng.uniform(0.5, 2.5)])
        ub = ua + rng.uniform(-1.0, 1.0, 3)
        la = _chord(chk, ga, ua) * (1 + rng.uniform(-0.05, 0.3))
        lb = _chord(chk, gb, ub) * (1 + rng.uniform(-0.05, 0.3))
        fast = chk.motion_valid(ga, ua, gb, ub, length_a=la, length_b=lb)
        agree += fast == chk.motion_valid_dense(ga, ua, gb, ub, length_a=la, length_b=lb)
        valid += fast
    assert agree == 40 and 0 < valid < 40


# --- planning -----------------------------------------------------------------------------
def test_default_rule_is_unchanged() -> None:
    assert TetherOptions().length_rule == "slack" and TetherOptions().payout_rate == 0.5
    w = room()
    chk = TeamChecker(w, TeamModel(), check_ugv=False)
    bundle = build_setup(chk, "uav", parked_ugv=PARKED)
    try:
        assert not bundle.planned and bundle.space.getDimension() == 3
    finally:
        bundle.release()
    r = plan(w, PlanRequest(uav_start=(1.0, 0.0, 1.0), uav_goal=(2.5, 1.0, 1.5), ugv_start=PARKED, kind="uav"))
    assert r.ok, r.reason
    g, u, L = _arrays(r)
    assert np.allclose(L, chk.tether_lengths(chk.reel_positions(g), u))
    d = r.to_dict()
    assert d["length_rule"] == "slack" and d["max_payout_rate_m_s"] is None
    # a planned start length needs the planned rule
    bad = plan(w, PlanRequest(uav_start=(1.0, 0.0, 1.0), uav_goal=(2.5, 1.0, 1.5), ugv_start=PARKED, kind="uav",
                              tether_start=2.0))
    assert bad.status == "error" and "tether_start" in bad.reason


def test_planned_space_has_the_length_dimension() -> None:
    chk = TeamChecker(room(), PLANNED)
    for kind, dim in (("uav", 4), ("marsupial", 7)):
        bundle = build_setup(chk, kind, parked_ugv=PARKED)
        try:
            assert bundle.planned and bundle.space.getDimension() == dim
            st = bundle.alloc(np.array(PARKED), np.array([2.0, 0.0, 1.5]), 2.5)
            assert bundle.to_length(st) == 2.5
            st2 = bundle.alloc(np.array(PARKED), np.array([2.0, 0.0, 1.5]))   # default: the slack rule's
            assert bundle.to_length(st2) == pytest.approx(
                float(chk.tether_lengths(chk.reel_positions(PARKED), np.array([[2.0, 0.0, 1.5]]))[0]))
        finally:
            bundle.release()


def _check_planned_path(world: World, model: TeamModel, result, check_ugv: bool) -> None:
    """The planned lengths respect the pay-out rate between consecutive waypoints, every vertex
    is at least its chord, and the dense re-check of the planned lengths passes."""
    g, u, L = _arrays(result)
    truth = TeamChecker(world, model, check_ugv=check_ugv)
    chord = np.linalg.norm(u - truth.reel_positions(g), axis=1)
    assert (L >= chord - 1e-9).all() and (L <= model.tether.max_length + 1e-12).all()
    rates = payout_rates(model, g, u, L)
    assert (rates <= model.tether.payout_rate + 1e-9).all(), rates
    assert result.max_payout_rate == pytest.approx(float(rates.max()))
    for i in range(len(L) - 1):
        limit = model.tether.payout_rate * motion_duration(model, g[i], u[i], g[i + 1], u[i + 1])
        assert abs(L[i + 1] - L[i]) <= limit + 1e-9
    assert path_valid(truth, g, u, lengths=L)
    rv = revalidate_path(truth, g, u, lengths=L)
    assert rv.ok, rv.reason
    # densified waypoints interpolate the planned lengths (not the rule's)
    dense = densify(truth, result.waypoints, step=0.25)
    dg, du, dL = (np.array([w.ugv for w in dense]), np.array([w.uav for w in dense]),
                  np.array([w.tether_length for w in dense]))
    assert dL[0] == L[0] and dL[-1] == L[-1] and revalidate_path(truth, dg, du, lengths=dL).ok


def test_goal_near_full_reach_is_planned_only_with_the_planned_length() -> None:
    w = corridor()
    full_reach = TeamChecker(w, PLANNED, check_ugv=False)
    c = _chord(full_reach, CORRIDOR_UGV, CORRIDOR_GOAL)
    assert 0.99 * PLANNED.tether.max_length <= c <= PLANNED.tether.max_length
    req = PlanRequest(uav_start=CORRIDOR_START, uav_goal=CORRIDOR_GOAL, ugv_start=CORRIDOR_UGV, kind="uav",
                      planner="RRTConnect", time_budget=20.0)
    r = plan(w, req, PLANNED)
    assert r.status == "solved", r.reason
    assert r.waypoints[-1].uav == CORRIDOR_GOAL and r.waypoints[-1].tether_length >= c
    _check_planned_path(w, PLANNED, r, check_ugv=False)
    # the slack rule: the goal state is valid (the cap tautens it) but cut off from the start
    slack = TeamModel()
    assert TeamChecker(w, slack, check_ugv=False).state_valid(CORRIDOR_UGV, CORRIDOR_GOAL)
    rs = plan(w, PlanRequest(uav_start=CORRIDOR_START, uav_goal=CORRIDOR_GOAL, ugv_start=CORRIDOR_UGV, kind="uav",
                             planner="RRTConnect", time_budget=2.0), slack)
    assert rs.status == "no_solution", rs.reason


def test_goal_at_full_reach_that_the_slack_rule_lets_sag_gets_a_tauter_length() -> None:
    """UAV 9.95 m out at reel height: the slack rule's 10 m tether sags onto the floor, a tauter one is valid."""
    w = corridor()
    goal = (4.9, 0.0, 0.5)
    rule = TeamChecker(w, TeamModel(), check_ugv=False)
    assert rule.reasons(CORRIDOR_UGV, goal)[0] == Reason.TETHER_BELOW_FLOOR
    chk = TeamChecker(w, PLANNED, check_ugv=False)
    L, code = choose_lengths(chk, np.array([CORRIDOR_UGV]), np.array([goal]))
    assert code[0] == 0 and _chord(chk, CORRIDOR_UGV, goal) <= L[0] < 10.0
    r = plan(w, PlanRequest(uav_start=CORRIDOR_START, uav_goal=goal, ugv_start=CORRIDOR_UGV, kind="uav"), TeamModel())
    assert r.status == "invalid_goal"


def test_marsupial_plan_with_planned_lengths_in_clutter() -> None:
    from tether_planner.world import load_world

    w = load_world("cluttered")
    req = PlanRequest(uav_start=(-2.5, 0.0, 1.45), uav_goal=(2.0, 1.5, 1.5), ugv_start=(-2.5, 0.0, 0.0),
                      planner="RRTConnect", time_budget=20.0)
    r = plan(w, req, PLANNED)
    assert r.status == "solved", r.reason
    assert r.length_rule == "planned" and math.isfinite(r.max_payout_rate)
    _check_planned_path(w, PLANNED, r, check_ugv=True)


def test_given_start_and_goal_lengths_are_used_and_checked() -> None:
    w = room()
    start, goal = (1.0, 0.0, 1.0), (2.5, 1.0, 1.5)
    chk = TeamChecker(w, PLANNED, check_ugv=False)
    ls, lg = 1.2 * _chord(chk, PARKED, start), 1.01 * _chord(chk, PARKED, goal)
    r = plan(w, PlanRequest(uav_start=start, uav_goal=goal, ugv_start=PARKED, kind="uav", time_budget=10.0,
                            tether_start=ls, tether_goal=lg), PLANNED)
    assert r.status == "solved", r.reason
    assert r.waypoints[0].tether_length == pytest.approx(ls) and r.waypoints[-1].tether_length == pytest.approx(lg)
    short = plan(w, PlanRequest(uav_start=start, uav_goal=goal, ugv_start=PARKED, kind="uav",
                                tether_goal=0.5 * _chord(chk, PARKED, goal)), PLANNED)
    assert short.status == "invalid_goal" and "shorter" in short.reason
    bad = plan(w, PlanRequest(uav_start=start, uav_goal=goal, ugv_start=PARKED, kind="uav", tether_start=11.0), PLANNED)
    assert bad.status == "error" and "tether_start" in bad.reason


# --- dense re-check -----------------------------------------------------------------------
def test_recheck_refuses_planned_lengths_too_short_or_too_fast() -> None:
    w = room()
    chk = TeamChecker(w, PLANNED, check_ugv=False)
    g = np.tile(PARKED, (2, 1))
    u = np.array([[2.0, 0.0, 1.5], [2.5, 0.0, 1.5]])
    la = 1.02 * _chord(chk, PARKED, u[0])
    assert revalidate_path(chk, g, u, lengths=[la, la + 0.46]).ok
    too_fast = revalidate_path(chk, g, u, lengths=[la, la + 0.58])
    assert not too_fast.ok and "reel" in too_fast.reason
    too_short = revalidate_path(chk, g, u, lengths=[la, la])
    assert not too_short.ok and "shorter" in too_short.reason
    assert not revalidate_path(chk, g, u, lengths=[la]).ok          # one length per vertex


# --- CLI ----------------------------------------------------------------------------------
BASE = ["plan", "--world", "cluttered", "--kind", "uav", "--ugv-start", "-2.5", "0", "0",
        "--start", "-2.5", "0", "1.45", "--goal", "-1", "0.5", "1.5"]


@pytest.mark.parametrize("extra, flag", [
    (["--length-rule", "planned", "--payout-rate", "0"], "--payout-rate"),
    (["--length-rule", "planned", "--payout-rate", "-1"], "--payout-rate"),
    (["--length-rule", "planned", "--payout-rate", "1e6"], "--payout-rate"),
    (["--length-rule", "planned", "--uav-speed", "0"], "--uav-speed"),
    (["--length-rule", "planned", "--ugv-speed", "100"], "--ugv-speed"),
    (["--length-rule", "planned", "--tether-goal", "20"], "--tether-goal"),
    (["--tether-start", "2"], "--tether-start"),
    (["--length-rule", "planned", "--payout-rate", "nan"], "--payout-rate"),
])
def test_bad_planned_flags_are_one_message(extra, flag, capsys) -> None:
    try:
        code = marsupial_main(BASE + extra)
    except SystemExit as exc:  # argparse's own refusal: exit 2, one line
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert flag in err and "Traceback" not in err


def test_cli_plans_with_planned_lengths(capsys) -> None:
    code = marsupial_main(BASE + ["--length-rule", "planned", "--payout-rate", "0.4", "--time", "10", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0, out["reason"]
    assert out["length_rule"] == "planned" and out["revalidation"]["ok"]
    assert out["max_payout_rate_m_s"] <= 0.4 + 1e-9
    assert all("tether_length" in wp for wp in out["waypoints"])
    code = marsupial_main(BASE + ["--length-rule", "planned", "--time", "10"])
    text = capsys.readouterr().out
    assert code == 0 and "fastest pay-out/reel-in" in text and "dense re-check: ok" in text


def test_bench_planners_takes_the_planned_length(tmp_path, capsys) -> None:
    code = marsupial_main(["bench", "planners", "--world", "cluttered", "--queries", "1", "--runs", "1", "--time", "5",
                           "--planners", "RRTConnect", "--modes", "tether-aware", "--length-rule", "planned",
                           "--no-plots", "--json", "--out", str(tmp_path)])
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    s = out["planners"]["RRTConnect"]["tether-aware"]
    assert s["revalidation_failures"] == 0 and out["failures"] == []
    try:
        code = marsupial_main(["bench", "planners", "--teams", "2", "--length-rule", "planned"])
    except SystemExit as exc:
        code = exc.code
    assert code == 2 and "--length-rule planned" in capsys.readouterr().err
