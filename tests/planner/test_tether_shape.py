"""Catenary and straight tether shapes: analytic cases, degenerate input, vectorization."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tether_planner.tether_shape import (catenary_shapes, polyline_length, solve_catenary_parameter,
                                         straight_shapes)


def test_parameter_solves_sinhc_over_many_decades() -> None:
    r = 1.0 + np.logspace(-10, 12, 200)
    a = solve_catenary_parameter(r)
    assert np.allclose(np.sinh(a) / a / r, 1.0, rtol=1e-9, atol=0) or np.allclose(
        np.log(np.sinh(a) / a), np.log(r), rtol=1e-9)


def test_parameter_edge_values() -> None:
    out = solve_catenary_parameter(np.array([1.0, 0.5, np.nan]))
    assert out[0] == 0.0 and out[1] == 0.0 and math.isnan(out[2])


def test_symmetric_catenary_matches_closed_form() -> None:
    # Ends at equal height, span 2 m, length 2.5 m: sag = a (cosh(h / 2a) - 1) with 2 a sinh(1 / a) = 2.5
    s = catenary_shapes([0.0, 0.0, 1.0], [2.0, 0.0, 1.0], 2.5, 401)
    a = 1.0 / solve_catenary_parameter(np.array([1.25]))[0]
    assert 2 * a * math.sinh(1 / a) == pytest.approx(2.5, rel=1e-12)
    sag = a * (math.cosh(1 / a) - 1)
    assert s.lowest_z[0] == pytest.approx(1.0 - sag, abs=1e-9)
    assert s.points[0, :, 2].min() == pytest.approx(1.0 - sag, abs=1e-4)
    assert polyline_length(s.points)[0] == pytest.approx(2.5, rel=1e-4)
    np.testing.assert_allclose(s.points[0, 0], [0, 0, 1])
    np.testing.assert_allclose(s.points[0, -1], [2, 0, 1])
    # the curve stays in the vertical plane through the ends
    assert np.abs(s.points[0, :, 1]).max() < 1e-12


def test_uneven_ends_and_arc_length_spacing() -> None:
    s = catenary_shapes([0, 0, 0.45], [3.0, 1.0, 2.0], 4.0, 201)
    seg = np.linalg.norm(np.diff(s.points[0], axis=0), axis=1)
    assert seg.max() == pytest.approx(4.0 / 200, rel=1e-3)  # uniform in arc length
    assert polyline_length(s.points)[0] == pytest.approx(4.0, rel=1e-4)
    assert not s.taut[0] and s.valid[0]


def test_taut_and_short_tethers_are_straight() -> None:
    s = catenary_shapes([0, 0, 0], [3, 4, 0], [5.0], 11)
    assert s.taut[0]
    np.testing.assert_allclose(s.points[0], straight_shapes([0, 0, 0], [3, 4, 0], 11).points[0])
    s2 = catenary_shapes([0, 0, 0], [3, 4, 0], [1.0], 11)  # shorter than the chord
    assert s2.taut[0] and s2.length[0] == pytest.approx(5.0)


def test_vertical_tether_hangs_as_a_u() -> None:
    s = catenary_shapes([0, 0, 0.45], [0, 0, 1.45], 1.2, 301)
    assert s.valid[0]
    assert s.lowest_z[0] == pytest.approx(0.45 - 0.1, abs=1e-3)
    assert np.abs(s.points[0, :, :2]).max() < 1e-3


def test_non_finite_input_is_flagged_not_raised() -> None:
    s = catenary_shapes([[0, 0, 0], [0, 0, 0]], [[1, 0, 1], [np.nan, 0, 1]], [2.0, 2.0], 10)
    assert s.valid.tolist() == [True, False]
    assert np.isnan(s.points[1]).all()


def test_batch_equals_one_by_one() -> None:
    rng = np.random.default_rng(3)
    p0 = rng.uniform(-1, 1, (50, 3))
    p1 = rng.uniform(-3, 3, (50, 3))
    L = np.linalg.norm(p1 - p0, axis=1) * rng.uniform(0.9, 1.6, 50)
    batch = catenary_shapes(p0, p1, L, 64)
    for i in range(0, 50, 7):
        one = catenary_shapes(p0[i], p1[i], L[i], 64)
        np.testing.assert_allclose(batch.points[i], one.points[0], atol=1e-12)


def test_wrong_shapes_raise_clear_error() -> None:
    with pytest.raises(ValueError, match="3 coordinates"):
        catenary_shapes([0, 0], [1, 1], 2.0, 5)
