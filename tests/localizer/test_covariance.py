"""Covariance: analytic first-order propagation vs finite differences and vs Monte Carlo."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from tether_localizer import SensorNoise, Status, estimate
from tether_localizer.synthetic import add_noise, lean_quaternion, readings_from_geometry

NOISE = SensorNoise(length_m=0.02, elevation_rad=0.015, azimuth_rad=0.01, lean_rad=0.01, tension_n=0.05)
#: the same noise with the weak-tension correction off: the pure first-order covariance
NOISE_FO = replace(NOISE, weak_tension_rel=math.inf)


def _fd_cov(f, x0, sig, rel=1e-6):
    x0 = np.asarray(x0, float)
    cols = []
    for i in range(len(x0)):
        h = rel * max(1.0, abs(x0[i]))
        xp, xm = x0.copy(), x0.copy()
        xp[i] += h
        xm[i] -= h
        cols.append((f(xp) - f(xm)) / (2 * h))
    J = np.stack(cols, axis=1)
    return J @ np.diag(np.asarray(sig) ** 2) @ J.T


CASES = [(1.8, 1.2, 0.3, 0.8), (2.5, 0.4, -2.0, 0.2), (0.7, 2.2, 1.0, 3.0), (3.0, -0.5, 0.5, 0.4),
         (2.0, 1.0, 0.1, 50.0)]


@pytest.mark.parametrize("span, rise, az, h", CASES)
@pytest.mark.parametrize("use_t", [False, True])
def test_catenary_covariance_matches_finite_differences(span, rise, az, h, use_t):
    r = readings_from_geometry(span, rise, az, h)
    x0 = [r.length[0], r.elevation[0], r.azimuth[0], r.lean[0], r.tension[0]]

    def f(x):
        q = tuple(lean_quaternion(x[3], az))
        return estimate("catenary", x[0], x[1], x[2], q, x[4] if use_t else None, noise=NOISE).position

    # the azimuth of a direction measured to azimuth_rad across its vertical plane: / cos(theta)
    sig = [NOISE.length_m, NOISE.elevation_rad, NOISE.azimuth_rad / math.cos(x0[1]),
           NOISE.lean_rad, NOISE.tension_n if use_t else 0.0]
    args = (*x0[:3], tuple(r.quat[0]), x0[4] if use_t else None)
    est = estimate("catenary", *args, noise=NOISE_FO)
    assert est.status == 0
    fd = _fd_cov(f, x0, sig)
    np.testing.assert_allclose(est.covariance, fd, rtol=1e-4, atol=1e-10 * np.abs(fd).max())
    np.testing.assert_array_equal(est.covariance, est.covariance.T)
    assert np.linalg.eigvalsh(est.covariance).min() > -1e-12
    # with the posterior on (the default) a noise-free reading keeps its position (the
    # maximum-likelihood H is the true one) and gets a symmetric PSD covariance
    full = estimate("catenary", *args, noise=NOISE)
    np.testing.assert_allclose(full.position, est.position, atol=1e-9)
    assert full.status in (0, int(Status.WEAK_TENSION))
    np.testing.assert_array_equal(full.covariance, full.covariance.T)
    assert np.linalg.eigvalsh(full.covariance).min() > -1e-12


def test_paper_covariance_matches_finite_differences():
    th, b, ph = 0.6, 1.3, 0.4

    def f(x):
        return estimate("paper", 2.0, x[0], x[1], tuple(lean_quaternion(x[2], ph)), noise=NOISE).position

    est = estimate("paper", 2.0, th, ph, tuple(lean_quaternion(b, ph)), noise=NOISE)
    fd = _fd_cov(f, [th, ph, b], [NOISE.elevation_rad, NOISE.azimuth_rad / math.cos(th), NOISE.lean_rad])
    np.testing.assert_allclose(est.covariance, fd, rtol=1e-4, atol=1e-12)


def test_straight_covariance_matches_finite_differences():
    est = estimate("straight", 2.5, 0.7, -1.1, noise=NOISE)
    fd = _fd_cov(lambda x: estimate("straight", *x).position, [2.5, 0.7, -1.1],
                 [NOISE.length_m, NOISE.elevation_rad, NOISE.azimuth_rad / math.cos(0.7)])
    np.testing.assert_allclose(est.covariance, fd, rtol=1e-5, atol=1e-14)


def test_catenary_covariance_matches_monte_carlo_scatter():
    n = 20000
    truth = readings_from_geometry(np.full(n, 1.8), 1.2, 0.3, 0.8)
    meas = add_noise(truth, NOISE, np.random.default_rng(5))
    est = estimate("catenary", meas.length, meas.elevation, meas.azimuth, meas.quat,
                   tension=meas.tension, noise=NOISE)
    # a reel tension more than 4 sigma from what the lean allows is dropped (bad_tension): about
    # 1 in 10,000 of these Gaussian readings
    assert (est.status == 0).mean() > 0.999
    emp = np.cov((est.position - truth.position).T)
    pred = est.covariance.mean(axis=0)
    # first-order prediction within 15 % on the diagonal
    np.testing.assert_allclose(np.diag(emp), np.diag(pred), rtol=0.15)
