"""Exactness: known geometry -> readings -> position, and hand-computed values of the equations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tether_localizer import METHODS, LocalizerParams, Status, estimate, paper_correction
from tether_localizer.synthetic import lean_quaternion, readings_from_geometry, studio_readings

P = LocalizerParams()
RG = 0.0061 * 9.81


def _grid():
    rng = np.random.default_rng(7)
    n = 4000
    span = rng.uniform(0.05, 8.0, n)
    rise = rng.uniform(-3.0, 8.0, n)
    az = rng.uniform(-np.pi, np.pi, n)
    h = np.exp(rng.uniform(np.log(0.05), np.log(1e9), n))
    yaw = rng.uniform(-np.pi, np.pi, n)
    return readings_from_geometry(span, rise, az, h, P, yaw)


@pytest.mark.parametrize("use_tension", [False, True])
def test_catenary_recovers_built_catenaries(use_tension):
    r = _grid()
    est = estimate("catenary", r.length, r.elevation, r.azimuth, r.quat,
                   tension=r.tension if use_tension else None)
    # lean-only is singular for extremely taut tethers (beta -> theta): flagged, straight fallback;
    # with the reel tension those readings still get the catenary (flag kept as a warning)
    ok = (est.status & Status.FALLBACK_STRAIGHT) == 0
    assert ok.mean() > (0.999 if use_tension else 0.97)
    # weak_tension is a warning about the covariance of the slack ones (position unchanged)
    if use_tension:
        assert ((est.status[ok] & ~(Status.SINGULAR_TENSION | Status.WEAK_TENSION)) == 0).all()
    else:
        assert ((est.status[ok] & ~Status.WEAK_TENSION) == 0).all()
        assert (est.status[~ok] == Status.SINGULAR_TENSION | Status.FALLBACK_STRAIGHT).all()
    err = np.linalg.norm(est.position[ok] - r.position[ok], axis=1)
    assert err.max() < 1e-9
    assert np.isfinite(est.position).all()  # the rest fell back, never NaN


def test_catenary_taut_limit_huge_parameter():
    """a from 1e3 to 1e15 m: no cancellation, exact against the built geometry, tends to straight."""
    h = np.geomspace(1e2, 1e14, 60)
    r = readings_from_geometry(2.0, 1.5, 0.4, h, P)
    est = estimate("catenary", r.length, r.elevation, r.azimuth, r.quat, tension=r.tension)
    assert ((est.status & ~Status.SINGULAR_TENSION) == 0).all()
    assert np.abs(est.position - r.position).max() < 1e-9
    straight = estimate("straight", r.length, r.elevation, r.azimuth)
    assert np.abs(est.position[-1] - straight.position[-1]).max() < 1e-12
    assert np.isfinite(est.covariance).all()


def test_catenary_vertex_at_reel_and_vertex_between():
    # rise chosen so the lowest point is at the reel (u0 = 0) and well between reel and UAV
    a = 2.0
    xb = 1.3
    r = readings_from_geometry(xb, a * (math.cosh(xb / a) - 1.0), 0.0, a * RG, P)
    assert abs(math.atan(math.sinh(xb / a)) - r.elevation[0]) < 1e-14
    est = estimate("catenary", float(r.length[0]), float(r.elevation[0]), 0.0, tuple(r.quat[0]))
    assert np.abs(est.position - r.position[0]).max() < 1e-12
    r2 = readings_from_geometry(3.0, 0.2, 1.0, 0.3, P)  # sagging below the reel level
    est2 = estimate("catenary", r2.length, r2.elevation, r2.azimuth, r2.quat, tension=r2.tension)
    assert np.abs(est2.position - r2.position).max() < 1e-9


def test_straight_hand_computed():
    est = estimate("straight", 2.0, math.radians(30), math.radians(45))
    s = math.sqrt(3.0) / 2.0 * math.sqrt(0.5) * 2.0  # 2 cos30 cos45
    np.testing.assert_allclose(est.position, [s, s, 1.0], atol=1e-15)
    assert est.status == 0
    # along the axes
    np.testing.assert_allclose(estimate("straight", 3.0, 0.0, 0.0).position, [3, 0, 0], atol=1e-15)
    np.testing.assert_allclose(estimate("straight", 3.0, 0.0, math.pi / 2).position, [0, 3, 0], atol=1e-15)
    np.testing.assert_allclose(estimate("straight", 3.0, math.pi / 2, 0.0).position, [0, 0, 3], atol=1e-15)


def test_paper_hand_computed():
    """theta = 30 deg, beta = 75 deg: T = 6 cos75/sin45 = 3(sqrt3 - 1), T0 = T cos30,
    Lx = a asinh(tan30) = a ln(sqrt3), Ly = a (sec30 - 1) = a (2/sqrt3 - 1)."""
    th, b, ph = math.radians(30), math.radians(75), math.radians(45)
    t = 3.0 * (math.sqrt(3.0) - 1.0)
    assert abs(t - 2.1961524227066316) < 1e-15
    a = t * math.sqrt(3.0) / 2.0 / RG
    lx = a * math.log(math.sqrt(3.0))
    ly = a * (2.0 / math.sqrt(3.0) - 1.0)
    q = tuple(lean_quaternion(b, ph, yaw=0.3))
    est = estimate("paper", 2.0, th, ph, q)
    # the model's own arc, S = a tan(30 deg) = 18.35 m, is not the 2 m paid out: the estimate is
    # the published one, with the warning model_mismatch
    assert est.status_words() == "model_mismatch"
    np.testing.assert_allclose(est.position, [lx * math.sqrt(0.5), lx * math.sqrt(0.5), ly], rtol=1e-13)
    s_model = a * math.tan(th)
    consistent = estimate("paper", s_model, th, ph, q)
    assert consistent.status == 0
    np.testing.assert_allclose(consistent.position, est.position, rtol=1e-13)
    batch = estimate("paper", np.array([2.0, s_model]), np.full(2, th), np.full(2, ph), np.array([q, q]))
    assert batch.status_words() == ["model_mismatch", "ok"]
    np.testing.assert_allclose(batch.position[0], est.position, rtol=1e-12)
    # numbers as printed in the README
    np.testing.assert_allclose([a, lx, ly], [31.78295464057559, 17.45857226915873, 4.916840194180372],
                               rtol=1e-12)
    # the measured length plays no part in the published model
    np.testing.assert_array_equal(estimate("paper", 7.0, th, ph, q).position, est.position)


def test_paper_reproduces_eq17_18_on_independent_case():
    """Start from a vertex catenary y = a cosh(x/a) - a and its end point B; read the angle there
    and the lean from the force balance; Eq. 17 must give B's chord and Eq. 18 the arc length."""
    a, xb = 1.7, 2.2
    yb = a * math.cosh(xb / a) - a
    arc = a * math.sinh(xb / a)
    theta = math.atan(math.sinh(xb / a))
    h = a * RG
    beta = math.atan2(h * math.tan(theta) + P.uav_weight_n, h)
    lr, thr, s = paper_correction(theta, beta, P)
    assert abs(lr - math.hypot(xb, yb)) < 1e-12
    assert abs(thr - math.atan2(yb, xb)) < 1e-12
    assert abs(s - arc) < 1e-12
    est = estimate("paper", arc, theta, -0.785, tuple(lean_quaternion(beta, -0.785)))
    np.testing.assert_allclose(est.position, [xb * math.cos(-0.785), xb * math.sin(-0.785), yb],
                               atol=1e-12)
    # and in that regime (reel at the vertex, L = S) the general catenary agrees
    cat = estimate("catenary", arc, theta, -0.785, tuple(lean_quaternion(beta, -0.785)))
    np.testing.assert_allclose(cat.position, est.position, atol=1e-12)


def test_paper_far_off_when_reel_is_not_the_vertex():
    """A property to report, not hide: the published model ignores L."""
    r = studio_readings(500, np.random.default_rng(3))
    est = estimate("paper", r.length, r.elevation, r.azimuth, r.quat)
    err = np.linalg.norm(est.position - r.position, axis=1)
    assert np.nanmedian(err) > 0.5


@pytest.mark.parametrize("method", METHODS)
def test_zero_length_is_the_reel_point(method):
    q = tuple(lean_quaternion(1.2, 0.0))
    est = estimate(method, 0.0, 0.5, 0.0, q)
    if method == "paper":  # never uses the length, but says that its own arc is not 0 m
        assert est.status_words() == "model_mismatch" and np.all(np.isfinite(est.position))
    else:
        np.testing.assert_allclose(est.position, 0.0, atol=1e-15)


def test_stable_form_matches_textbook_form_in_every_sign_case():
    """X = a (asinh u1 - asinh u0), Z = a (sqrt(1+u1^2) - sqrt(1+u0^2)) evaluated naively (fine
    for moderate a) agrees with the cancellation-free form: u0 > 0, u0 < 0 < u1, u1 < 0, u0 = 0."""
    from tether_localizer.catenary import catenary_xz_vec

    L = np.array([2.0, 2.0, 2.0, 2.0, 3.0, 0.5])
    a = np.array([1.5, 0.7, 2.0, 4.0, 3.0 / math.tan(0.8), 0.01])
    th = np.array([1.2, 0.6, -0.4, -1.3, 0.8, 0.1])
    u1 = np.tan(th)
    u0 = u1 - L / a
    x_ref = a * (np.arcsinh(u1) - np.arcsinh(u0))
    z_ref = a * (np.sqrt(1 + u1 ** 2) - np.sqrt(1 + u0 ** 2))
    x, z, *_ = catenary_xz_vec(L, np.cos(th), np.sin(th), L / a)
    np.testing.assert_allclose(x, x_ref, rtol=1e-11)
    np.testing.assert_allclose(z, z_ref, rtol=1e-11, atol=1e-12)
    # at a = 1e12 the naive form has lost most digits; ours still equals the straight limit
    x, z, *_ = catenary_xz_vec(np.array([2.0]), np.cos([0.5]), np.sin([0.5]), np.array([2e-12]))
    np.testing.assert_allclose([x[0], z[0]], [2 * math.cos(0.5), 2 * math.sin(0.5)], rtol=1e-11)
