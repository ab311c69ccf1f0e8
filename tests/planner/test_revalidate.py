"""The dense independent re-check: it passes planned paths and catches what touches."""

from __future__ import annotations

import math

import numpy as np

from tether_planner.world import Box, load_world
from tether_planner.geometry import BoxSet
from tether_planner.checker import Reason, TeamChecker, TeamModel, TetherOptions
from tether_planner.revalidate import MIN_TETHER_POINTS, _points_inside_boxes, footprints_touch, revalidate_path
from tether_planner.tether_shape import catenary_polylines, catenary_shapes, polyline_length

from planner_worlds import room


def test_tether_through_wall_is_a_failure(wall_world) -> None:
    c = TeamChecker(wall_world, TeamModel(), check_ugv=False)
    g = np.zeros((2, 3))
    ok = revalidate_path(c, g, np.array([[3.0, -1.5, 1.5], [3.0, -2.0, 1.5]]))
    assert ok.ok and ok.checked_states > 10
    bad = revalidate_path(c, g, np.array([[3.0, -1.5, 1.5], [3.0, 1.5, 1.5]]))
    assert not bad.ok and "tether touches 'wall'" in bad.reason and "segment 0" in bad.reason


def test_thin_bar_sweep_is_a_failure(bar_world) -> None:
    c = TeamChecker(bar_world, TeamModel(), check_ugv=False)
    r = revalidate_path(c, np.zeros((2, 3)), np.array([[3.0, 0.0, 2.5], [3.0, 0.0, 0.6]]))
    assert not r.ok and "bar" in r.reason


def test_reach_floor_uav_and_ugv_failures(wall_world) -> None:
    c = TeamChecker(wall_world, TeamModel(tether=TetherOptions(max_length=3.0)))
    g = np.zeros((2, 3))
    r = revalidate_path(c, g, np.array([[-1.0, 0.0, 1.5], [-3.5, 0.0, 1.5]]))
    assert not r.ok and "max 3.00 m" in r.reason
    r = revalidate_path(c, g, np.array([[1.0, 0.0, 1.5], [2.5, 0.0, 1.5]]))
    assert not r.ok and "UAV touches 'wall'" in r.reason
    r = revalidate_path(c, np.array([[0.0, 0.0, 0.0], [1.6, 0.0, 0.0]]), np.array([[0.0, -1.0, 1.5], [0.0, -1.0, 1.5]]))
    assert not r.ok and "UGV touches" in r.reason
    sag = TeamChecker(wall_world, TeamModel(tether=TetherOptions(slack=3.0, max_length=40.0)))
    r = revalidate_path(sag, g, np.array([[-1.0, 0.0, 1.5], [-3.0, 0.0, 0.5]]))
    assert not r.ok and "floor" in r.reason


def test_malformed_paths() -> None:
    c = TeamChecker(load_world("studio"))
    assert not revalidate_path(c, np.zeros((0, 3)), np.zeros((0, 3))).ok
    assert not revalidate_path(c, np.zeros((2, 3)), np.array([[0, 0, 1.5], [np.nan, 0, 1]])).ok


def test_polygon_footprint_test_agrees_with_sat_at_zero_clearance() -> None:
    rng = np.random.default_rng(5)
    boxes = [Box(name=f"b{i}", center=(float(x), float(y), 0.3), size=(float(a), float(b), 0.6), yaw=float(t))
             for i, (x, y, a, b, t) in enumerate(zip(rng.uniform(-2, 2, 8), rng.uniform(-2, 2, 8),
                                                     rng.uniform(0.1, 1.0, 8), rng.uniform(0.1, 1.0, 8),
                                                     rng.uniform(-math.pi, math.pi, 8)))]
    world = room(*boxes)
    c = TeamChecker(world, TeamModel())
    poses = np.column_stack([rng.uniform(-3, 3, 500), rng.uniform(-3, 3, 500), rng.uniform(-math.pi, math.pi, 500)])
    touch = footprints_touch(c, poses)
    sat_clear = BoxSet.from_world(world).footprints_clear(poses, 1.0, 0.7, 0.4, clearance=0.0)
    assert (touch == ~sat_clear).all()  # two exact tests written differently must agree
    assert touch.any() and (~touch).any()


def test_short_vertical_slack_tether_passes_the_length_test() -> None:
    # issue 15: a UAV 0.3-0.4 m straight above the reel; the slack tether hangs in a sharp U whose
    # fold uniform samples cut off (polyline 0.300 m for a 0.315 m tether); every state is valid
    world = load_world("cluttered")
    c = TeamChecker(world, TeamModel(), check_ugv=False)
    g = np.array([[-2.5, 0.0, 0.0], [-2.5, 0.0, 0.0]])
    u = np.array([[-2.5, 0.0, 0.75], [-2.5, 0.0, 0.85]])
    assert c.valid(g, u).all()
    r = revalidate_path(c, g, u)
    assert r.ok, r.reason
    # nearly vertical and short, in several directions, with the default and a large slack
    for slack in (0.05, 0.5):
        cs = TeamChecker(world, TeamModel(tether=TetherOptions(slack=slack)), check_ugv=False)
        for dx in (0.0, 1e-5, 1e-3, 0.02):
            r = revalidate_path(cs, g, np.array([[-2.5 + dx, 0.0, 0.8], [-2.5, dx, 1.0]]))
            assert r.ok, (slack, dx, r.reason)


def test_vertex_sampling_keeps_polyline_length() -> None:
    rng = np.random.default_rng(3)
    k = 4000
    p0 = rng.uniform(-1, 1, (k, 3))
    d = rng.normal(size=(k, 3))
    d[: k // 2, :2] *= rng.uniform(0, 1e-3, (k // 2, 1))      # half nearly vertical
    d /= np.linalg.norm(d, axis=1)[:, None]
    chord = np.exp(rng.uniform(np.log(0.01), np.log(50), k))
    length = np.maximum(chord * (1 + np.exp(rng.uniform(np.log(1e-5), np.log(5), k))), 0.3)
    order = np.argsort(length)
    worst_uniform = worst_vertex = 0.0
    for s0 in range(0, k, 40):
        sl = order[s0:s0 + 40]
        n = int(min(max(MIN_TETHER_POINTS, np.ceil(length[sl].max() / 0.02) + 1), 1600))
        p1 = p0[sl] + d[sl] * chord[sl, None]
        with_vertex = catenary_polylines(p0[sl], p1, length[sl], n)
        uniform = catenary_shapes(p0[sl], p1, length[sl], n)
        assert with_vertex.valid.all()
        assert (np.abs(with_vertex.lowest_z - with_vertex.points[..., 2].min(axis=1)) < 1e-9).all()
        for shapes, name in ((with_vertex, "v"), (uniform, "u")):
            err = np.abs(polyline_length(shapes.points) / length[sl] - 1).max()
            if name == "v":
                worst_vertex = max(worst_vertex, err)
            else:
                worst_uniform = max(worst_uniform, err)
    assert worst_vertex < 0.005            # well inside the re-check's 2 % tolerance
    assert worst_uniform > 0.01            # the cause: without the vertex a fold is cut


def _random_boxes(rng, n: int, xy: float, z: tuple[float, float], side: tuple[float, float],
                  height: tuple[float, float]) -> list[Box]:
    """``n`` yawed boxes: centres in ``[-xy, xy]^2 x z``, plan sides in ``side``, heights in ``height`` [m]
    (drawn in this order, so a seed gives the same boxes as the inline draws it replaces)."""
    return [Box(name=f"b{i}", center=(float(x), float(y), float(zc)), size=(float(a), float(b), float(h)),
                yaw=float(t))
            for i, (x, y, zc, a, b, h, t) in enumerate(zip(
                rng.uniform(-xy, xy, n), rng.uniform(-xy, xy, n), rng.uniform(*z, n),
                rng.uniform(*side, n), rng.uniform(*side, n), rng.uniform(*height, n),
                rng.uniform(-math.pi, math.pi, n)))]


def test_grid_culled_point_test_matches_all_pairs() -> None:
    rng = np.random.default_rng(8)
    boxes = _random_boxes(rng, 30, xy=3.0, z=(0.2, 2.5), side=(0.05, 2.0), height=(0.05, 1.5))
    c = TeamChecker(room(*boxes), TeamModel())
    pts = np.column_stack([rng.uniform(-4, 4, 20000), rng.uniform(-4, 4, 20000), rng.uniform(0, 3, 20000)])
    for margin in (0.0, 0.2, 0.7):
        got = _points_inside_boxes(c, pts, margin)
        b = c.boxes
        rel = pts[:, None, :] - b.centers[None]
        px = np.abs(rel[..., 0] * b.cos_yaw + rel[..., 1] * b.sin_yaw) - b.half[:, 0]
        py = np.abs(-rel[..., 0] * b.sin_yaw + rel[..., 1] * b.cos_yaw) - b.half[:, 1]
        pz = np.abs(rel[..., 2]) - b.half[:, 2]
        want = np.sqrt(np.maximum(px, 0) ** 2 + np.maximum(py, 0) ** 2 + np.maximum(pz, 0) ** 2) <= margin
        assert (got == want).all() and want.any()


def test_reach_is_the_full_maximum_length() -> None:
    # the slack rule is capped at the maximum: a UAV 9.9 m from the reel is reachable with a 10 m tether
    world = room(name="big", half=12.0, height=8.0)
    c = TeamChecker(world, TeamModel(tether=TetherOptions(max_length=10.0)), check_ugv=False)
    reel = c.reel_positions(np.zeros(3))[0]
    near_max = reel + [9.9 * math.cos(0.6), 0.0, 9.9 * math.sin(0.6)]
    assert c.tether_lengths(reel[None], near_max[None])[0] == 10.0
    assert c.valid(np.zeros(3), near_max)[0]
    beyond = reel + [10.1 * math.cos(0.6), 0.0, 10.1 * math.sin(0.6)]
    assert c.reasons(np.zeros(3), beyond)[0] == Reason.TETHER_TOO_LONG
    r = revalidate_path(c, np.zeros((2, 3)), np.array([reel + [0, 0, 1.0], near_max]))
    assert r.ok and r.max_tether_length == 10.0


# --- the re-check's optimised code paths against straightforward references -------------------------

def _reference_polylines(p0, p1, length, n):
    """The re-check's tethers computed plainly: np.arcsinh, point-major (K, n + 1, 3) arrays."""
    from tether_planner.tether_shape import TAUT_SLACK, TetherShapes, _fit_catenaries
    p0a, p1a = np.atleast_2d(np.asarray(p0, float)), np.atleast_2d(np.asarray(p1, float))
    p0a, p1a = np.broadcast_arrays(p0a, p1a)
    k = p0a.shape[0]
    lengths = np.broadcast_to(np.asarray(length, float), (k,))
    d = p1a - p0a
    chord = np.linalg.norm(d, axis=1)
    taut = ~(lengths > chord * (1.0 + TAUT_SLACK))
    with np.errstate(all="ignore"):
        h_true, h, v, L, a, s_m, cm = _fit_catenaries(d, chord, lengths, taut)
        sigma0 = a * np.sinh(-s_m / a)
        inside = (s_m > 0) & (s_m < h) & ~taut
        f_v = np.where(inside, -sigma0 / L, 0.0)
        tt = np.append(np.linspace(0.0, 1.0, n), 1.0)
        j = np.clip(np.floor(f_v * (n - 1)).astype(np.int64) + 1, 1, n)
        col = np.arange(n + 1)
        frac = np.where(col[None, :] < j[:, None], tt[None, :], tt[np.maximum(col - 1, 0)][None, :])
        frac[np.arange(k), j] = f_v
        # the original operation order (the curve is ill-conditioned: reordering alone moves points
        # by micrometres on near-taut tethers, whose catenary parameter is huge)
        sa = frac * (L / a)[:, None] + (sigma0 / a)[:, None]
        z = (np.sqrt(sa * sa + 1.0) - cm[:, None]) * a[:, None]
        s = (np.arcsinh(sa) * a[:, None] + s_m[:, None]) * (h_true / h)[:, None]
        ux = np.where(h_true > 0, d[:, 0] / np.where(h_true > 0, h_true, 1.0), 1.0)
        uy = np.where(h_true > 0, d[:, 1] / np.where(h_true > 0, h_true, 1.0), 0.0)
        pts = np.stack([ux[:, None] * s + p0a[:, None, 0], uy[:, None] * s + p0a[:, None, 1], z + p0a[:, None, 2]], -1)
        pts = np.where(taut[:, None, None], p0a[:, None, :] + d[:, None, :] * tt[None, :, None], pts)
        pts[:, 0], pts[:, -1] = p0a, p1a
        lowest = np.where(inside, p0a[:, 2] + a * (1.0 - cm), np.minimum(p0a[:, 2], p1a[:, 2]))
    valid = np.isfinite(pts).all(axis=(1, 2)) & np.isfinite(lowest) & np.isfinite(chord) & np.isfinite(lengths)
    return TetherShapes(points=np.where(valid[:, None, None], pts, np.nan), length=np.where(taut, chord, lengths),
                        taut=taut, valid=valid, lowest_z=lowest)


def _reference_points_touch(checker, pts, margin, scratch=None):
    """Every (point, box) pair, no grid: point within ``margin`` of the box (closed), in point order."""
    p = pts if isinstance(pts, np.ndarray) else np.column_stack(pts)
    b = checker.boxes
    pi, bi = [], []
    for n in range(len(b)):
        rel = p - b.centers[n]
        px = np.maximum(np.abs(rel[:, 0] * b.cos_yaw[n] + rel[:, 1] * b.sin_yaw[n]) - b.half[n, 0], 0.0)
        py = np.maximum(np.abs(-rel[:, 0] * b.sin_yaw[n] + rel[:, 1] * b.cos_yaw[n]) - b.half[n, 1], 0.0)
        pz = np.maximum(np.abs(rel[:, 2]) - b.half[n, 2], 0.0)
        hit = np.flatnonzero(px * px + py * py + pz * pz <= margin * margin)
        pi.append(hit)
        bi.append(np.full(hit.size, n))
    pi, bi = np.concatenate(pi), np.concatenate(bi)
    order = np.lexsort((bi, pi))
    return pi[order], bi[order]


def test_fast_arcsinh_is_within_two_ulp() -> None:
    from tether_planner.tether_shape import Scratch, _arcsinh_with_root
    rng = np.random.default_rng(11)
    x = np.concatenate([rng.uniform(-1, 1, 200_000) * 10.0 ** rng.uniform(-20, 20, 200_000),
                        [0.0, -0.0, 5e-324, -1e-300, 1e-8, 1.1e-16, 1.0, -1.0, 1e150]])
    with np.errstate(all="ignore"):
        got = _arcsinh_with_root(x, np.sqrt(x * x + 1.0), Scratch(), np.empty_like(x))
    want = np.arcsinh(x)
    assert (np.signbit(got) == np.signbit(want)).all()
    assert (np.abs(got - want) <= 2 * np.spacing(np.abs(want))).all()


def test_coordinate_major_polylines_match_the_plain_computation() -> None:
    from tether_planner.tether_shape import Scratch
    rng = np.random.default_rng(12)
    k = 600
    p0 = rng.uniform(-1, 1, (k, 3))
    d = rng.normal(size=(k, 3))
    d[: k // 3, :2] *= 1e-4                                  # nearly vertical
    d /= np.linalg.norm(d, axis=1)[:, None]
    chord = np.exp(rng.uniform(np.log(0.01), np.log(50), k))
    length = chord * (1 + np.exp(rng.uniform(np.log(1e-6), np.log(3), k)))
    length[::9] = chord[::9] * 0.999                         # taut
    p1 = p0 + d * chord[:, None]
    p1[5] = np.nan                                           # not computable
    work = Scratch()
    for s0 in range(0, k, 50):                               # the scratch is reused across sizes
        sl = slice(s0, s0 + 50 - s0 // 100)
        n = int(min(max(MIN_TETHER_POINTS, np.ceil(length[sl].max() / 0.02) + 1), 1600))
        ref = _reference_polylines(p0[sl], p1[sl], length[sl], n)
        for got in (catenary_polylines(p0[sl], p1[sl], length[sl], n),
                    catenary_polylines(p0[sl], p1[sl], length[sl], n, scratch=work)):
            assert (got.valid == ref.valid).all() and (got.taut == ref.taut).all()
            np.testing.assert_array_equal(got.lowest_z, ref.lowest_z)
            np.testing.assert_allclose(got.points, ref.points, rtol=0, atol=1e-7, equal_nan=True)
            d2 = np.diff(ref.points, axis=1)
            want = np.sqrt((d2 * d2).sum(-1)).sum(-1)
            np.testing.assert_allclose(polyline_length(got.points, scratch=work), want, rtol=1e-12, atol=1e-7)
    assert not catenary_polylines(p0[:10], p1[:10], length[:10], 65).valid[5]


def test_optimised_recheck_gives_the_plain_verdicts(monkeypatch) -> None:
    # random paths through random boxes: the re-check with its grid, scratch arrays, coordinate-major
    # points and fast arcsinh against the same re-check with plain tethers and all-pairs box tests
    import tether_planner.revalidate as rv
    rng = np.random.default_rng(13)
    boxes = _random_boxes(rng, 40, xy=9.0, z=(0.3, 4.0), side=(0.1, 1.5), height=(0.1, 1.0))
    world = room(*boxes, half=10.0, height=6.0)
    model = TeamModel(tether=TetherOptions(max_length=12.0, length_rule="tapered"))
    paths = []
    for _ in range(40):
        w = int(rng.integers(2, 5))
        g = np.column_stack([rng.uniform(-8, 8, w), rng.uniform(-8, 8, w), rng.uniform(-math.pi, math.pi, w)])
        g[1:, :2] = g[:1, :2] + rng.uniform(-1.5, 1.5, (w - 1, 2))
        u = np.column_stack([g[:, 0] + rng.uniform(-4, 4, w), g[:, 1] + rng.uniform(-4, 4, w), rng.uniform(0.5, 5.5, w)])
        paths.append((g, u))
    fast = []
    for g, u in paths:
        fast.append(rv.revalidate_path(TeamChecker(world, model), g, u))
    # sub-blocks of a few tethers: the same points, so the same first failure
    with monkeypatch.context() as mp:
        mp.setattr(rv, "POINTS_PER_BLOCK", 700)
        for (g, u), f in zip(paths, fast):
            small = rv.revalidate_path(TeamChecker(world, model), g, u)
            assert (f.ok, f.reason, f.checked_states, f.max_tether_length) == \
                   (small.ok, small.reason, small.checked_states, small.max_tether_length)
    monkeypatch.setattr(rv, "catenary_polylines", lambda p0, p1, L, n, scratch=None: _reference_polylines(p0, p1, L, n))
    monkeypatch.setattr(rv, "_points_touch", _reference_points_touch)
    reasons = set()
    for (g, u), f in zip(paths, fast):
        plain = rv.revalidate_path(TeamChecker(world, model), g, u)
        assert (f.ok, f.reason, f.checked_states, f.max_tether_length) == \
               (plain.ok, plain.reason, plain.checked_states, plain.max_tether_length)
        reasons.add("ok" if f.ok else f.reason.split(" (")[0].split("'")[0])
    assert "ok" in reasons and "tether touches " in reasons and len(reasons) >= 4, reasons
