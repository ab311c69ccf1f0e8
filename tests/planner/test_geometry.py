"""Pure geometric checker: boxes with yaw against points, segments and footprints."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tether_planner.world import Box, load_world
from tether_planner.geometry import BoxSet, footprint_corners, in_bounds

from planner_worlds import room


def test_distance_to_a_yawed_box() -> None:
    b = BoxSet.from_boxes([Box(name="b", center=(1.0, 2.0, 0.5), size=(2.0, 1.0, 1.0), yaw=math.pi / 2)])
    # yawed by 90 deg: extends 0.5 m along world x and 1.0 m along world y
    assert b.distance([1.0, 2.0, 0.5])[0] == 0.0
    assert b.distance([1.0 + 0.5 + 0.3, 2.0, 0.5])[0] == pytest.approx(0.3)
    assert b.distance([1.0, 2.0 + 1.0 + 0.3, 0.5])[0] == pytest.approx(0.3)
    assert b.distance([1.0 + 0.5 + 0.3, 2.0 + 1.0 + 0.4, 0.5])[0] == pytest.approx(0.5)
    assert b.distance([1.0, 2.0, 1.0 + 0.25])[0] == pytest.approx(0.25)


def test_points_clear_with_clearance_and_nan() -> None:
    b = BoxSet.from_boxes([Box(name="b", center=(0, 0, 0), size=(1, 1, 1))])
    pts = np.array([[0.6, 0, 0], [0.7, 0, 0], [np.nan, 0, 0], [5, 5, 5]])
    assert b.points_clear(pts, clearance=0.15).tolist() == [False, True, False, True]
    assert b.first_hit(pts[:1], 0.15) == "b"
    assert b.first_hit(pts[3:], 0.15) is None


def test_points_clear_keeps_batch_shape() -> None:
    b = BoxSet.from_boxes([Box(name="b", center=(0, 0, 0), size=(1, 1, 1))])
    pts = np.zeros((4, 7, 3))
    pts[1] += 5.0
    out = b.points_clear(pts, 0.0)
    assert out.shape == (4, 7) and out[1].all() and not out[0].any()


def test_segment_through_a_thin_plate_is_caught() -> None:
    b = BoxSet.from_boxes([Box(name="plate", center=(0, 0, 1), size=(0.01, 2, 2))])
    assert not b.segments_clear([-1, 0, 1], [1, 0, 1], 0.0, resolution=0.005)[0]
    assert b.segments_clear([-1, 2, 1], [1, 2, 1], 0.0, resolution=0.005)[0]


def test_footprint_against_yawed_boxes() -> None:
    b = BoxSet.from_boxes([Box(name="crate", center=(2.0, 0.0, 0.25), size=(0.6, 0.6, 0.5), yaw=math.pi / 4)])
    # diagonal of the rotated crate reaches 0.424 m from its centre along x
    ok = b.footprints_clear([[2.0 - 0.424 - 0.5 - 0.06, 0.0, 0.0]], 1.0, 0.7, 0.4, clearance=0.05)
    hit = b.footprints_clear([[2.0 - 0.424 - 0.5 - 0.04, 0.0, 0.0]], 1.0, 0.7, 0.4, clearance=0.05)
    assert ok[0] and not hit[0]
    # a box above the body height never collides (e.g. a door lintel)
    high = BoxSet.from_boxes([Box(name="lintel", center=(0, 0, 2.5), size=(2, 2, 0.5))])
    assert high.footprints_clear([[0, 0, 0.3]], 1.0, 0.7, 0.4)[0]


def test_footprint_sat_agrees_with_point_sampling() -> None:
    """The separating-axis test against a brute-force sampled footprint, over random poses."""
    rng = np.random.default_rng(0)
    boxes = [Box(name=f"b{i}", center=(float(x), float(y), 0.3), size=(float(sx), float(sy), 0.6), yaw=float(yw))
             for i, (x, y, sx, sy, yw) in enumerate(zip(rng.uniform(-2, 2, 6), rng.uniform(-2, 2, 6),
                                                        rng.uniform(0.2, 1, 6), rng.uniform(0.2, 1, 6),
                                                        rng.uniform(-3, 3, 6)))]
    bs = BoxSet.from_boxes(boxes)
    poses = np.column_stack([rng.uniform(-2.5, 2.5, 300), rng.uniform(-2.5, 2.5, 300), rng.uniform(-3, 3, 300)])
    sat = bs.footprints_clear(poses, 1.0, 0.7, 0.4)
    gx, gy = np.meshgrid(np.linspace(-0.5, 0.5, 41), np.linspace(-0.35, 0.35, 29))
    for pose, clear in zip(poses, sat):
        c, s = math.cos(pose[2]), math.sin(pose[2])
        pts = np.column_stack([pose[0] + c * gx.ravel() - s * gy.ravel(), pose[1] + s * gx.ravel() + c * gy.ravel(),
                               np.full(gx.size, 0.2)])
        sampled_clear = bs.points_clear(pts, 0.0).all()
        if sampled_clear != clear:
            # only grazing contacts may differ (sampling misses them): the margin must be tiny
            assert bs.distance(pts).min() < 0.03


def test_bounds_and_corners() -> None:
    assert in_bounds([[0, 0, 1], [5, 0, 1]], [-1, -1, 0], [1, 1, 2]).tolist() == [True, False]
    assert in_bounds([[0.95, 0, 1]], [-1, -1, 0], [1, 1, 2], margin=0.1).tolist() == [False]
    c = footprint_corners([[1.0, 1.0, math.pi / 2]], 1.0, 0.5)[0]
    np.testing.assert_allclose(sorted(c[:, 0]), [0.75, 0.75, 1.25, 1.25])
    np.testing.assert_allclose(sorted(c[:, 1]), [0.5, 0.5, 1.5, 1.5])


def test_boxset_from_builtin_worlds() -> None:
    assert len(BoxSet.from_world(load_world("studio"))) == 0
    cl = BoxSet.from_world(load_world("cluttered"))
    assert "door_lintel" in cl.names
    # the doorway centre is free, the divider is not
    assert cl.points_clear([[0.0, 0.0, 1.0]], 0.3)[0]
    assert not cl.points_clear([[0.0, 1.5, 1.0]], 0.0)[0]
    assert np.isinf(BoxSet.from_world(room()).distance([[0, 0, 0]])[0])


def test_large_batches_agree_with_the_exact_distance() -> None:
    """Many points take the per-box pre-filtered path; it must agree with the distance table."""
    from tether_planner.problems import random_world

    bs = BoxSet.from_world(random_world(9))
    pts = np.random.default_rng(2).uniform([-4, -4, 0], [4, 4, 3], (5000, 3))
    for clearance in (0.0, 0.05, 0.3):
        np.testing.assert_array_equal(bs.points_clear(pts, clearance), bs.distance(pts) > clearance)
