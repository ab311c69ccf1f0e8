"""The joint checker's fast paths (quick screens against the boxes, scalar robot rules and sweeps, one-pass
level-0 bounds, remembered verdicts) give the same verdicts as the plain implementation they replaced.

The reference below is that implementation as it was (one pair of teams and one rule at a time, every
team's own rules by ``TeamChecker``); it reuses only the pieces the fast paths left unchanged (the
tether curves and their sampling, ``TeamChecker``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tether_planner.checker import interpolate_states
from tether_planner.enclosures import ARC_POINTS, BOUND_MARGIN
from tether_planner.options import TeamModel, TetherOptions
from tether_planner.problems import random_world
from tether_planner.team_rules import (InterTeamRules, MultiTeamChecker, _arc_view, _boxes_distance_local,
                                       _point_curves, rects_overlap, segment_distance_2d,
                                       segment_distance_3d)
from tether_planner.world import load_world
from planner_worlds import room


# --- the reference: the joint checker as it was before the fast paths (one pair, one rule at a time) ---------
def _ref_segment_distance_2d(a0, a1, b0, b1):
    def pt_seg(p, s0, s1):
        d = s1 - s0
        den = (d * d).sum(-1)
        t = np.clip(np.where(den > 0, ((p - s0) * d).sum(-1) / np.where(den > 0, den, 1.0), 0.0), 0.0, 1.0)
        q = s0 + d * t[..., None]
        return np.sqrt(((p - q) ** 2).sum(-1))

    def cross(o, a, b):
        return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])

    d1, d2 = cross(b0, b1, a0), cross(b0, b1, a1)
    d3, d4 = cross(a0, a1, b0), cross(a0, a1, b1)
    proper = (d1 * d2 < 0) & (d3 * d4 < 0)
    d = np.minimum(np.minimum(pt_seg(a0, b0, b1), pt_seg(a1, b0, b1)),
                   np.minimum(pt_seg(b0, a0, a1), pt_seg(b1, a0, a1)))
    return np.where(proper, 0.0, d)


def _ref_rects_overlap(pa, pb, length, width, grow):
    hl = np.array([length / 2 + grow, width / 2 + grow])
    ca, sa, cb, sb = np.cos(pa[:, 2]), np.sin(pa[:, 2]), np.cos(pb[:, 2]), np.sin(pb[:, 2])
    axes_a = np.stack([np.stack([ca, sa], 1), np.stack([-sa, ca], 1)], 1)
    axes_b = np.stack([np.stack([cb, sb], 1), np.stack([-sb, cb], 1)], 1)
    d = pb[:, :2] - pa[:, :2]
    sep = np.zeros(pa.shape[0], dtype=bool)
    for axes in (axes_a, axes_b):
        for i in range(2):
            ax = axes[:, i, :]
            ra = hl[0] * np.abs((ax * axes_a[:, 0]).sum(-1)) + hl[1] * np.abs((ax * axes_a[:, 1]).sum(-1))
            rb = hl[0] * np.abs((ax * axes_b[:, 0]).sum(-1)) + hl[1] * np.abs((ax * axes_b[:, 1]).sum(-1))
            sep |= np.abs((d * ax).sum(-1)) > ra + rb
    return ~sep


def _ref_robots_conflict(mc: MultiTeamChecker, ugv, uav):
    c = mc.rules.clearance
    m = mc.model
    bad = np.zeros(ugv.shape[0], dtype=bool)
    for i in range(mc.n):
        for j in range(i + 1, mc.n):
            gi, gj, ui, uj = ugv[:, i], ugv[:, j], uav[:, i], uav[:, j]
            far = np.hypot(gi[:, 0] - gj[:, 0], gi[:, 1] - gj[:, 1]) > 2 * (mc._ugv_reach + c)
            if not far.all():
                bad |= ~far & _ref_rects_overlap(gi, gj, m.ugv.length, m.ugv.width, c / 2)
            bad |= mc._uav_body_distance(ui, gj) < mc._r_uav + c
            bad |= mc._uav_body_distance(uj, gi) < mc._r_uav + c
            bad |= np.linalg.norm(ui - uj, axis=1) < 2 * mc._r_uav + c
    return bad


def _ref_tether_near_body(mc: MultiTeamChecker, cur, sel, g, clearance):
    out = np.zeros(sel.size, dtype=bool)
    need = clearance + BOUND_MARGIN
    dxy = _ref_segment_distance_2d(cur.reel[sel, :2], cur.uav[sel, :2], g[:, :2], g[:, :2])
    dz = np.maximum(cur.z_lo[sel] - 2 * mc._ugv_half[2], 0.0)
    doubt = np.flatnonzero(np.hypot(np.maximum(dxy - mc._ugv_reach, 0.0), dz) < need)
    if doubt.size == 0:
        return out
    pts = cur.sample(sel[doubt], mc.model.tether.resolution)
    c, s = np.cos(g[doubt, 2])[:, None], np.sin(g[doubt, 2])[:, None]
    dx, dy = pts[..., 0] - g[doubt, 0][:, None], pts[..., 1] - g[doubt, 1][:, None]
    loc = np.stack([c * dx + s * dy, -s * dx + c * dy, pts[..., 2] - mc._ugv_half[2]], -1)
    out[doubt] = (_boxes_distance_local(loc, mc._ugv_half) < clearance).any(axis=1)
    return out


def _ref_curve_near(mc: MultiTeamChecker, a, sel, b, need):
    out = np.zeros(sel.size, dtype=bool)
    margin = need + BOUND_MARGIN
    dxy = _ref_segment_distance_2d(a.reel[sel, :2], a.uav[sel, :2], b.reel[:, :2], b.uav[:, :2])
    dz = np.maximum(np.maximum(a.z_lo[sel] - b.z_hi, b.z_lo - a.z_hi[sel]), 0.0)
    doubt = np.flatnonzero(np.hypot(dxy, dz) < margin)
    if doubt.size == 0:
        return out
    m1 = ARC_POINTS - 1
    aa, ab = a.arc_subset(sel[doubt]), b.arc_subset(doubt)
    A = _arc_view(aa, doubt.size, m1)
    B = _arc_view(ab, doubt.size, m1)
    dxy1 = _ref_segment_distance_2d(A[0][:, :, None], A[1][:, :, None], B[0][:, None, :], B[1][:, None, :])
    dz1 = np.maximum(np.maximum(A[2][:, :, None] - B[3][:, None, :], B[2][:, None, :] - A[3][:, :, None]), 0.0)
    close = np.hypot(dxy1, dz1) < margin
    bad_shape = ~(aa.ok & ab.ok)
    out[doubt[bad_shape]] = True
    rows = np.flatnonzero(close.any(axis=(1, 2)) & ~bad_shape)
    if rows.size == 0:
        return out
    res = mc.model.tether.resolution
    pa = a.sample(sel[doubt[rows]], res, per_arc=True)
    pb = b.sample(doubt[rows], res, per_arc=True)
    for r, row in enumerate(rows):
        ia, ib = np.nonzero(close[row])
        sa, sb = pa[r, ia], pb[r, ib]
        d = segment_distance_3d(sa[:, :-1, None, :], sa[:, 1:, None, :], sb[:, None, :-1, :], sb[:, None, 1:, :])
        if (d < need).any():
            out[doubt[row]] = True
    return out


def _ref_inter_ok(mc: MultiTeamChecker, ugv, uav) -> bool:
    """``not inter_reasons(ugv, uav, early_exit=True, robots=False).any()`` as it was."""
    k = ugv.shape[0]
    code = np.zeros(k, dtype=int)
    c = mc.rules.clearance
    curves = [mc._curves(ugv[:, i], uav[:, i]) for i in range(mc.n)]
    for i in range(mc.n):
        for j in range(i + 1, mc.n):
            for a, b in ((i, j), (j, i)):
                sel = np.flatnonzero(code == 0)
                if sel.size:
                    code[sel[_ref_tether_near_body(mc, curves[a], sel, ugv[sel, b], c)]] = 23
                sel = np.flatnonzero(code == 0)
                if sel.size:
                    code[sel[_ref_curve_near(mc, curves[b], sel, _point_curves(uav[sel, a]), mc._r_uav + c)]] = 24
            if code.any():
                return False
            sel = np.flatnonzero(code == 0)
            if sel.size:
                code[sel[_ref_curve_near(mc, curves[i], sel, curves[j].take(sel), c)]] = 25
            if code.any():
                return False
    return True


def _ref_state_valid(mc: MultiTeamChecker, g, u) -> bool:
    g = np.asarray(g, dtype=float).reshape(mc.n, 3)
    u = np.asarray(u, dtype=float).reshape(mc.n, 3)
    team = mc.team
    if not (np.isfinite(g).all() and np.isfinite(u).all()):
        return False
    if mc.n > 1 and _ref_robots_conflict(mc, g[None], u[None]).any():
        return False
    for t in range(mc.n):
        if not team._cheap_motion_valid(g[t], u[t], g[t], u[t], g[t:t + 1], u[t:t + 1]):
            return False
    if not mc.tether_aware:
        return True
    for t in range(mc.n):
        if team._tether_codes(g[t:t + 1], u[t:t + 1], early_exit=True).any():
            return False
    return mc.n < 2 or _ref_inter_ok(mc, g[None], u[None])


def _ref_stage(mc: MultiTeamChecker, g, u) -> str:
    """Which rules reject a joint state: ``"robots"`` (between teams), ``"own"``, ``"inter"`` (the
    tethers between teams) or ``"valid"``."""
    if mc.n > 1 and _ref_robots_conflict(mc, g[None], u[None]).any():
        return "robots"
    if not all(mc.team.state_valid(g[t], u[t]) for t in range(mc.n)):
        return "own"
    return "inter" if mc.tether_aware and not _ref_inter_ok(mc, g[None], u[None]) else "valid"


def _ref_motion_valid(mc: MultiTeamChecker, ga, ua, gb, ub) -> bool:
    ga, ua, gb, ub = (np.asarray(x, float).reshape(mc.n, 3) for x in (ga, ua, gb, ub))
    if not _ref_state_valid(mc, gb, ub):
        return False
    team = mc.team
    res = mc.model.motion_resolution
    steps = [team._steps(ga[i], ua[i], gb[i], ub[i], res) for i in range(mc.n)]
    if min(steps) < 0:
        return False
    g = u = None
    if mc.n > 1:
        n = max(steps)
        t = np.arange(1, n + 1, dtype=float) / n
        g, u = mc.interpolate(ga, ua, gb, ub, t)
        if _ref_robots_conflict(mc, g, u).any():
            return False
    own = []
    for i in range(mc.n):
        t = np.arange(1, steps[i] + 1, dtype=float) / steps[i]
        gi, ui = interpolate_states(ga[i], ua[i], gb[i], ub[i], t)
        if not team._cheap_motion_valid(ga[i], ua[i], gb[i], ub[i], gi, ui):
            return False
        own.append((gi, ui))
    if not mc.tether_aware:
        return True
    for og_, ou_ in own:
        if team._tether_codes(og_, ou_, early_exit=True).any():
            return False
    return mc.n < 2 or _ref_inter_ok(mc, g, u)


# --- random joint states and motions that reach every rule ------------------------------------------------
def _team_states(rng: np.random.Generator, mc: MultiTeamChecker, k: int) -> tuple[np.ndarray, np.ndarray]:
    """``k`` team states: UGV poses anywhere in the world, the UAV around and above it; 85 % of them
    among the draws whose robots pass their own rules, the rest among those that fail them (so the
    quick rejections are exercised)."""
    lo, hi = np.asarray(mc.world.bounds_min), np.asarray(mc.world.bounds_max)
    g = np.c_[rng.uniform(lo[0], hi[0], 4 * k), rng.uniform(lo[1], hi[1], 4 * k), rng.uniform(-np.pi, np.pi, 4 * k)]
    u = g.copy()
    u[:, :2] += rng.normal(0.0, 1.2, (4 * k, 2))
    u[:, 2] = rng.uniform(0.3, hi[2] - 0.3, 4 * k)
    free = mc.team.reasons(g, u, with_tether=False) == 0
    pick = np.r_[np.flatnonzero(free)[: int(0.85 * k)], np.flatnonzero(~free)]
    pick = np.r_[pick, np.arange(4 * k)][:k]
    return g[pick], u[pick]


def _joint_states(rng: np.random.Generator, mc: MultiTeamChecker, k: int) -> tuple[np.ndarray, np.ndarray]:
    """``(k, N, 3)`` joint states; in a third of them team 1's UAV is put near team 0's tether (a sampled
    point of it, moved by up to 0.4 m), so the tether rules between teams are reached at every level."""
    parts = [_team_states(rng, mc, k) for _ in range(mc.n)]
    g = np.stack([p[0] for p in parts], 1)
    u = np.stack([p[1] for p in parts], 1)
    near = np.flatnonzero(rng.random(k) < 0.33)
    for i in near:
        reel = mc.team.reel_positions(g[i, :1])
        pts = mc.team.tether_shapes(reel, u[i, :1]).points[0]
        if np.isfinite(pts).all():
            u[i, 1] = pts[rng.integers(len(pts))] + rng.uniform(-0.4, 0.4, 3)
    return g, u


def _motions(rng: np.random.Generator, mc: MultiTeamChecker, k: int, valid: tuple[np.ndarray, np.ndarray]):
    """Motions from a joint state (three quarters from the valid ones ``valid``, ``(V, N, 3)`` each) to a
    nearby one (each team moving up to about a planner's range, or, in a quarter of the cases, standing
    still; some yaws across the +-pi wrap)."""
    g, u = _joint_states(rng, mc, k)
    from_valid = np.flatnonzero(rng.random(k) < 0.75)
    pick = rng.integers(len(valid[0]), size=from_valid.size)
    g[from_valid], u[from_valid] = valid[0][pick], valid[1][pick]
    gb, ub = g.copy(), u.copy()
    move = rng.random((k, mc.n)) > 0.25
    step = rng.uniform(0.05, 0.8, (k, 1, 1))
    gb[..., :2] += move[..., None] * step * rng.uniform(-1.0, 1.0, (k, mc.n, 2))
    gb[..., 2] = np.where(move, np.angle(np.exp(1j * (g[..., 2] + step[..., 0] * rng.uniform(-1.5, 1.5, (k, mc.n))))),
                          g[..., 2])
    ub += move[..., None] * step * rng.uniform(-1.0, 1.0, (k, mc.n, 3))
    wrap = rng.random(k) < 0.1
    g[wrap, 0, 2], gb[wrap, 0, 2] = math.pi - 0.01, -math.pi + 0.02
    return g, u, gb, ub


CASES = [("cluttered", 2, TeamModel(), InterTeamRules()),
         ("cluttered", 3, TeamModel(), InterTeamRules(clearance=0.2)),
         (3, 2, TeamModel(tether=TetherOptions(model="straight")), InterTeamRules()),
         (5, 2, TeamModel(tether=TetherOptions(slack=0.25)), InterTeamRules(clearance=0.0)),
         ("empty", 2, TeamModel(), InterTeamRules())]


@pytest.mark.parametrize("world, teams, model, rules", CASES, ids=["cluttered-2", "cluttered-3", "straight", "slack", "empty"])
@pytest.mark.parametrize("tether_aware", [True, False], ids=["aware", "baseline"])
def test_joint_verdicts_match_the_reference(world, teams, model, rules, tether_aware) -> None:
    """State and motion verdicts of :class:`MultiTeamChecker` equal the reference's on random joint states
    and motions (each asked twice, so the remembered verdicts are compared too)."""
    w = room(name="empty") if world == "empty" else load_world(world) if isinstance(world, str) else random_world(world)
    mc = MultiTeamChecker(w, teams, model, tether_aware=tether_aware, rules=rules)
    ref = MultiTeamChecker(w, teams, model, tether_aware=tether_aware, rules=rules)
    rng = np.random.default_rng(11)
    k = 500 if tether_aware else 200
    g, u = _joint_states(rng, mc, k)
    want = np.array([_ref_state_valid(ref, g[i], u[i]) for i in range(k)])
    for _ in range(2):
        got = np.array([mc.state_valid(g[i], u[i]) for i in range(k)])
        assert np.array_equal(got, want), np.flatnonzero(got != want)
    assert 15 <= want.sum() < 0.9 * k, want.mean()
    ga, ua, gb, ub = _motions(rng, mc, k, (g[want], u[want]))
    want_m = np.array([_ref_motion_valid(ref, ga[i], ua[i], gb[i], ub[i]) for i in range(k)])
    for _ in range(2):
        got = np.array([mc.motion_valid(ga[i], ua[i], gb[i], ub[i]) for i in range(k)])
        assert np.array_equal(got, want_m), np.flatnonzero(got != want_m)
    assert 15 <= want_m.sum() < 0.9 * k, want_m.mean()
    # the tether rules between teams decide some of the states
    if tether_aware:
        assert sum(_ref_stage(ref, g[i], u[i]) == "inter" for i in range(k)) >= 3


def test_robot_rules_between_teams_match_the_reference() -> None:
    """The scalar robot rules and the one-pass pairs give the reference's answer on states where
    the robots of two or three teams are near each other (every bound in doubt somewhere)."""
    w = load_world("cluttered")
    rng = np.random.default_rng(5)
    for teams in (2, 3):
        mc = MultiTeamChecker(w, teams)
        k = 3000
        spread = 0.7 * teams
        g = np.c_[rng.uniform(-spread, spread, (k * teams, 2)), rng.uniform(-np.pi, np.pi, k * teams)].reshape(k, teams, 3)
        u = np.c_[rng.uniform(-1.5 * spread, 1.5 * spread, (k * teams, 2)), rng.uniform(0.0, 1.2, k * teams)].reshape(k, teams, 3)
        want = _ref_robots_conflict(mc, g, u)
        pa, pb = g[:, 0], g[:, 1]
        assert np.array_equal(rects_overlap(pa, pb, 1.0, 0.7, 0.05), _ref_rects_overlap(pa, pb, 1.0, 0.7, 0.05))
        assert np.array_equal(mc._robots_conflict(g, u), want)
        one = np.array([mc._robots_conflict_one(g[i], u[i]) for i in range(k)])
        assert np.array_equal(one, want)
        assert 0.05 < want.mean() < 0.95
        # a motion the sweep clears has no conflict at any of its checked states
        ga, ua = g * [3.0, 3.0, 1.0], u * [3.0, 3.0, 1.0]
        gb, ub = ga[rng.permutation(k)], ua[rng.permutation(k)]
        cleared = 0
        for i in range(400):
            if mc._robots_sweep_clear(ga[i], ua[i], gb[i], ub[i]):
                cleared += 1
                n = mc.motion_steps(ga[i], ua[i], gb[i], ub[i])
                gs, us = mc.interpolate(ga[i], ua[i], gb[i], ub[i], np.arange(1, n + 1) / n)
                assert not _ref_robots_conflict(mc, gs, us).any()
        assert 10 < cleared < 390


def test_segment_distances_match_the_reference_bit_for_bit() -> None:
    """The stacked plan-view segment distance is the reference's, to the last bit (degenerate segments,
    shared ends and grid points included), in the shapes the checker broadcasts."""
    rng = np.random.default_rng(2)
    for shape in [(1,), (9,), (2000,)]:
        a0, a1, b0, b1 = (rng.uniform(-1, 1, shape + (2,)) for _ in range(4))
        a1[: shape[0] // 4] = a0[: shape[0] // 4]
        b0[-(shape[0] // 4):] = a1[-(shape[0] // 4):]
        grid = [np.round(x * 2) / 2 for x in (a0, a1, b0, b1)]
        for args in ((a0, a1, b0, b1), grid):
            assert np.array_equal(segment_distance_2d(*args), _ref_segment_distance_2d(*args))
    a, b = rng.uniform(-1, 1, (2, 7, 8, 2))
    args = (a[:, :, None], b[:, :, None], a[:, None, :], b[:, None, :])
    assert np.array_equal(segment_distance_2d(*args), _ref_segment_distance_2d(*args))
