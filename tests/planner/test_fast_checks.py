"""The fast validity paths (enclosures, sweeps, early exits) agree with the dense reference checks."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tether_planner.world import Box
from planner_worlds import room
from tether_planner.model import TeamChecker, TeamModel, TetherOptions, interpolate_states
from tether_planner.problems import random_world
from tether_planner.tether_shape import arc_bounds, catenary_shapes, lowest_bound, straight_shapes


def _states(rng: np.random.Generator, k: int) -> tuple[np.ndarray, np.ndarray]:
    g = np.c_[rng.uniform(-3.6, 3.6, (k, 2)), rng.uniform(-np.pi, np.pi, k)]
    u = np.c_[rng.uniform(-3.9, 3.9, (k, 2)), rng.uniform(0.1, 2.9, k)]
    return g, u


def _near_box_states(rng: np.random.Generator, world, k: int) -> tuple[np.ndarray, np.ndarray]:
    """UAV positions just around box surfaces (where the enclosures are tight), UGV poses near too."""
    boxes = world.obstacles
    pick = rng.integers(len(boxes), size=k)
    c = np.array([boxes[i].center for i in pick])
    h = np.array([boxes[i].half_extents for i in pick])
    u = c + rng.uniform(-1.0, 1.0, (k, 3)) * (h + 0.35)
    u[:, 2] = np.clip(u[:, 2], 0.1, 2.9)
    g = np.c_[c[:, :2] + rng.uniform(-1.5, 1.5, (k, 2)), rng.uniform(-np.pi, np.pi, k)]
    return g, u


MODELS = [TeamModel(), TeamModel(tether=TetherOptions(model="straight")),
          TeamModel(tether=TetherOptions(slack=0.5, clearance=0.1)),
          TeamModel(tether=TetherOptions(slack=0.0))]


@pytest.mark.parametrize("model", MODELS, ids=["catenary", "straight", "slack", "taut"])
def test_tether_codes_match_the_dense_check(model: TeamModel) -> None:
    rng = np.random.default_rng(7)
    mismatches = checked = 0
    for seed in range(12):
        world = random_world(seed)
        checker = TeamChecker(world, model)
        for g, u in (_states(rng, 150), _near_box_states(rng, world, 150)):
            for size in (1, 9, 150):
                for i in range(0, 150, size):
                    fast = checker.tether_reasons(g[i:i + size], u[i:i + size])
                    dense = checker.tether_reasons_dense(g[i:i + size], u[i:i + size])
                    mismatches += int((fast != dense).sum())
                    checked += fast.size
    assert checked == 12 * 2 * 3 * 150
    assert mismatches == 0


def test_tether_codes_in_degenerate_worlds() -> None:
    rng = np.random.default_rng(3)
    g, u = _states(rng, 200)
    u[:5] = g[:5] + [0.0, 0.0, 0.45]   # reel exactly under the UAV (vertical tether)
    u[5, 0] = np.nan
    for world in (room(name="empty"), room(Box(name="thin", center=(0.0, 0.0, 0.5), size=(0.02, 8.0, 0.02)))):
        checker = TeamChecker(world, TeamModel())
        np.testing.assert_array_equal(checker.tether_reasons(g, u), checker.tether_reasons_dense(g, u))
    no_floor = dataclasses.replace(room(Box(name="b", center=(1.0, 0.0, 1.0), size=(0.5, 0.5, 0.5))), ground=False)
    checker = TeamChecker(no_floor, TeamModel())
    np.testing.assert_array_equal(checker.tether_reasons(g, u), checker.tether_reasons_dense(g, u))


@pytest.mark.parametrize("model", MODELS[:2], ids=["catenary", "straight"])
def test_motions_and_states_match_the_dense_check(model: TeamModel) -> None:
    rng = np.random.default_rng(11)
    outcomes = []
    for seed in range(10):
        world = random_world(100 + seed)
        checker = TeamChecker(world, model)
        g, u = _near_box_states(rng, world, 60)
        g2, u2 = _states(rng, 60)
        for i in range(60):
            # short and long motions from (mostly) near-box states, UGV turning too
            gb = g[i] + rng.uniform(-0.8, 0.8, 3) if i % 2 else g2[i]
            ub = u[i] + rng.uniform(-0.8, 0.8, 3) if i % 2 else u2[i]
            fast = checker.motion_valid(g[i], u[i], gb, ub)
            assert fast == checker.motion_valid_dense(g[i], u[i], gb, ub)
            outcomes.append(fast)
            assert checker.state_valid(gb, ub) == bool(checker.reasons(gb, ub)[0] == 0)
        parked = TeamChecker(world, model, check_ugv=False)
        baseline = TeamChecker(world, model, tether_aware=False)
        for i in range(0, 60, 3):
            ub = u[i] + rng.uniform(-0.8, 0.8, 3)
            assert parked.motion_valid(g[i], u[i], g[i], ub) == parked.motion_valid_dense(g[i], u[i], g[i], ub)
            assert baseline.motion_valid(g[i], u[i], g2[i], u2[i]) == baseline.motion_valid_dense(g[i], u[i], g2[i], u2[i])
            assert baseline.state_valid(g2[i], u2[i]) == bool(baseline.reasons(g2[i], u2[i])[0] == 0)
    assert 0 < sum(outcomes) < len(outcomes)  # both answers occur


def test_fast_motion_check_still_catches_the_thin_bar(bar_world) -> None:
    c = TeamChecker(bar_world, TeamModel())
    parked = np.zeros(3)
    assert not c.motion_valid(parked, [3.0, 0.0, 2.5], parked, [3.0, 0.0, 0.6])
    assert not c.motion_valid_dense(parked, [3.0, 0.0, 2.5], parked, [3.0, 0.0, 0.6])


def test_enclosures_contain_the_sampled_points() -> None:
    rng = np.random.default_rng(5)
    k = 400
    p0 = np.c_[rng.uniform(-3, 3, (k, 2)), rng.uniform(0.2, 1.0, k)]
    p1 = p0 + np.c_[rng.uniform(-4, 4, (k, 2)), rng.uniform(-0.5, 2.5, k)]
    p1[:20, :2] = p0[:20, :2] + rng.uniform(-1e-5, 1e-5, (20, 2))   # nearly vertical
    chord = np.linalg.norm(p1 - p0, axis=1)
    L = chord * rng.uniform(1.0, 2.0, k)
    L[20:40] = chord[20:40]                                            # taut
    shapes = catenary_shapes(p0, p1, L, 120)
    low = lowest_bound(p0, p1, L)
    assert (shapes.points[..., 2].min(axis=1) >= low - 1e-9).all()
    pts = shapes.points
    # the coarse sub-arc enclosures hold every sampled point too
    for m in (3, 9):
        ab = arc_bounds(p0, p1, L, m)
        assert ab.ok.all()
        arcs = m - 1
        a, e = ab.a_xy.reshape(k, arcs, 2), ab.b_xy.reshape(k, arcs, 2)
        zl, zh = ab.z_lo.reshape(k, arcs), ab.z_hi.reshape(k, arcs)
        inside = np.zeros(pts.shape[:2], dtype=bool)
        for i in range(arcs):
            seg = e[:, i] - a[:, i]
            len2 = np.maximum((seg * seg).sum(axis=1), 1e-300)
            tt = np.clip(((pts[..., :2] - a[:, i, None]) * seg[:, None]).sum(-1) / len2[:, None], 0, 1)
            off = np.linalg.norm(pts[..., :2] - (a[:, i, None] + tt[..., None] * seg[:, None]), axis=-1)
            inz = (pts[..., 2] >= zl[:, i, None] - 1e-9) & (pts[..., 2] <= zh[:, i, None] + 1e-9)
            inside |= (off < 1e-7) & inz
        assert inside.all()
    # straight shapes: no vertex
    s = straight_shapes(p0, p1, 30)
    bs = arc_bounds(p0, p1, None, 5)
    zl, zh = bs.z_lo.reshape(k, 4), bs.z_hi.reshape(k, 4)
    assert (s.points[..., 2] >= zl.min(axis=1)[:, None] - 1e-12).all()
    assert (s.points[..., 2] <= zh.max(axis=1)[:, None] + 1e-12).all()

def test_strip_bound_never_exceeds_the_true_distance() -> None:
    world = random_world(4)
    checker = TeamChecker(world, TeamModel())
    rng = np.random.default_rng(9)
    k = 300
    a = rng.uniform(-4, 4, (k, 2))
    b = a + rng.uniform(-2, 2, (k, 2))
    b[:10] = a[:10]                                   # degenerate segments
    zl = rng.uniform(0, 2.5, k)
    zh = zl + rng.uniform(0, 1.0, k)
    lb = checker.boxes.strip_distance_bound(a, b, zl, zh)
    # sample each strip densely and measure the exact distance to each box
    s = np.linspace(0, 1, 41)
    z = np.linspace(0, 1, 21)
    for i in range(0, k, 7):
        xy = a[i] + s[:, None] * (b[i] - a[i])
        zz = zl[i] + z * (zh[i] - zl[i])
        pts = np.array([[x, y, w] for x, y in xy for w in zz])
        q = np.maximum(np.abs(checker.boxes._local(pts)) - checker.boxes.half[None], 0.0)
        true = np.sqrt((q * q).sum(axis=2)).min(axis=0)
        assert (lb[i] <= true + 1e-9).all()


def test_interpolated_motion_states_are_what_the_dense_check_sees() -> None:
    # the fast path checks the same interpolated states (end included, start excluded)
    c = TeamChecker(random_world(1), TeamModel())
    ga, gb = np.array([0.0, 0.0, 0.0]), np.array([1.0, 0.5, 1.0])
    n = c.motion_steps(ga, [0, 0, 1.5], gb, [1, 1, 1.5])
    g, _ = interpolate_states(ga, [0, 0, 1.5], gb, [1, 1, 1.5], np.arange(1, n + 1) / n)
    np.testing.assert_allclose(g[-1], gb)


def test_chord_bound_never_exceeds_the_distance_of_the_sampled_tether() -> None:
    """Level 0 and level 1 enclosures (below the chords) against the exact distance of dense samples."""
    world = random_world(6)
    boxes = TeamChecker(world, TeamModel()).boxes
    rng = np.random.default_rng(13)
    k = 300
    p0 = np.c_[rng.uniform(-3.5, 3.5, (k, 2)), rng.uniform(0.3, 1.0, k)]
    p1 = np.c_[rng.uniform(-3.8, 3.8, (k, 2)), rng.uniform(0.3, 2.8, k)]
    L = np.linalg.norm(p1 - p0, axis=1) * rng.uniform(1.0, 1.3, k)
    shapes = catenary_shapes(p0, p1, L, 200)
    q = np.maximum(np.abs(boxes._local(shapes.points.reshape(-1, 3))) - boxes.half[None], 0.0)
    true = np.sqrt((q * q).sum(axis=2)).reshape(k, 200, -1).min(axis=1)          # (K, N)
    z_lo = lowest_bound(p0, p1, L)
    z_hi = np.maximum(p0[:, 2], p1[:, 2])
    lb0 = boxes.strip_distance_bound(p0[:, :2], p1[:, :2], z_lo, z_hi, p0, p1)
    assert (lb0 <= true + 1e-9).all()
    ab = arc_bounds(p0, p1, L, 9)
    lb1 = boxes.strip_distance_bound(ab.a_xy, ab.b_xy, ab.z_lo, ab.z_hi, ab.a3, ab.b3).reshape(k, 8, -1).min(axis=1)
    assert (lb1 <= true + 1e-9).all()
    # and the chord makes the bound tighter somewhere (boxes above tethers)
    assert (lb0 > boxes.strip_distance_bound(p0[:, :2], p1[:, :2], z_lo, z_hi) + 1e-3).any()


def test_check_bench_reports_agreement_and_times() -> None:
    from tether_planner.check_bench import time_checks

    r = time_checks(worlds=2, motions_per_world=8, seed=3)
    assert 0 < r.motions <= 16 and r.states == r.motions
    assert r.motion_disagreements == 0 and r.state_disagreements == 0
    assert r.motion_fast_ms > 0 and r.motion_dense_ms > 0
    assert set(r.to_dict()) >= {"motion_fast_ms", "motion_dense_ms", "state_fast_ms"}
