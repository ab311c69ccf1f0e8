"""The analytic catenary solver the sim is validated against (pure, no pybullet)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marsupial_sim.catenary_reference import CatenaryError, solve_catenary


def _arc_length(points: np.ndarray) -> float:
    return float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))


def test_symmetric_catenary_matches_closed_form():
    cat = solve_catenary([0, 0, 1], [2, 0, 1], 3.0)
    # 2 a sinh(X / 2a) = L with X = 2, L = 3
    assert 2 * cat.a * math.sinh(1.0 / cat.a) == pytest.approx(3.0, rel=1e-9)
    assert cat.x_vertex == pytest.approx(1.0, abs=1e-9)
    mid = cat.point_at_arc_length(1.5)
    assert mid[0] == pytest.approx(1.0, abs=1e-9)
    assert mid[2] == pytest.approx(1.0 - cat.a * (math.cosh(1.0 / cat.a) - 1.0), abs=1e-9)


@pytest.mark.parametrize("p0,p1,length", [
    ((0, 0, 0.45), (4.0, 0, 2.4), 5.0),
    ((1, 2, 0), (-1, 0.5, -1.5), 4.0),
    ((0, 0, 0), (3, 4, 0.05), 5.001),    # nearly taut
    ((0, 0, 0), (0.5, 0, 3.0), 6.0),      # steep, slack
])
def test_curve_passes_through_both_ends_with_the_given_length(p0, p1, length):
    cat = solve_catenary(p0, p1, length)
    assert np.allclose(cat.point_at_arc_length(0.0), p0, atol=1e-9)
    assert np.allclose(cat.point_at_arc_length(length), p1, atol=1e-7)
    dense = cat.point_at_arc_length(np.linspace(0.0, length, 20001))
    assert _arc_length(dense) == pytest.approx(length, rel=1e-6)
    # tangent is the derivative of the curve
    s = 0.7 * length
    h = 1e-6
    fd = (cat.point_at_arc_length(s + h) - cat.point_at_arc_length(s - h)) / (2 * h)
    assert np.allclose(cat.tangent_at_arc_length(s), fd / np.linalg.norm(fd), atol=1e-6)


def test_horizontal_tension_is_a_rho_g():
    cat = solve_catenary([0, 0, 0], [3, 0, 0], 3.5)
    assert cat.horizontal_tension(0.0061) == pytest.approx(cat.a * 0.0061 * 9.81)


@pytest.mark.parametrize("p0,p1,length,match", [
    ((0, 0, 0), (3, 0, 0), 2.9, "must exceed the chord"),
    ((0, 0, 0), (3, 0, 0), 3.0, "must exceed the chord"),
    ((0, 0, 0), (0, 0, 2), 3.0, "vertical chord"),
    ((0, 0, float("nan")), (3, 0, 0), 4.0, "finite"),
    ((0, 0, 0), (3, 0, 0), float("inf"), "finite"),
])
def test_degenerate_geometry_is_a_clear_error(p0, p1, length, match):
    with pytest.raises(CatenaryError, match=match):
        solve_catenary(p0, p1, length)
