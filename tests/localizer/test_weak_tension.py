"""Weakly tensioned tether: the covariance stays honest (NEES) and ``weak_tension`` is set.

First-order propagation in the horizontal tension ``H`` is invalid when ``sigma_H / H`` is large
(a slack length-mode reel, a nearly level UAV); ``catenary`` then takes the estimate and its
covariance from the posterior over ``H`` (:mod:`tether_localizer.posterior`). These tests measure the normalized estimation error squared
``e^T C^-1 e`` (mean 3 for a consistent 3-D covariance) on noisy synthetic readings.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from tether_localizer import SensorNoise, Status, estimate
from tether_localizer.synthetic import add_noise, studio_readings

#: the project's simulation noise (reel encoder, tether angle sensor, attitude, reel tension)
SIM_NOISE = SensorNoise(length_m=0.001, elevation_rad=0.005, azimuth_rad=0.005, lean_rad=0.0035,
                        tension_n=0.02)
FIRST_ORDER = replace(SIM_NOISE, weak_tension_rel=math.inf)


def _readings(h_tension, seed=1, n=4000):
    rng = np.random.default_rng(seed)
    truth = studio_readings(n, rng, h_tension=h_tension)
    return truth, add_noise(truth, SIM_NOISE, rng)


def _nees(est, truth):
    err = est.position - truth.position
    return np.einsum("ni,ni->n", err, np.linalg.solve(est.covariance, err[..., None])[..., 0])


@pytest.mark.parametrize("use_tension", [True, False])
def test_low_tension_covariance_is_consistent_and_flagged(use_tension):
    truth, m = _readings((0.1, 0.2))
    T = m.tension if use_tension else None
    est = estimate("catenary", m.length, m.elevation, m.azimuth, m.quat, tension=T, noise=SIM_NOISE)
    fo = estimate("catenary", m.length, m.elevation, m.azimuth, m.quat, tension=T,
                  noise=FIRST_ORDER)
    use = (est.status & Status.FALLBACK_STRAIGHT) == 0
    assert use.mean() > 0.99
    weak = (est.status & Status.WEAK_TENSION) != 0
    assert weak[use].mean() > (0.15 if use_tension else 0.9)
    before = _nees(fo, truth)[use].mean()
    nees = _nees(est, truth)
    after = nees[use].mean()
    assert before > 25.0  # first order is overconfident here (measured: about 45 / 37)
    assert 1.5 < after < 4.5  # measured: 2.5 / 1.9 (slightly conservative lean-only)
    # readings reported ok more than 5 sigma (NEES 25) from the truth: only those whose inputs
    # carry a 3.5-4 sigma noise draw (measured: at most 1 in 4000, NEES up to 41)
    assert ((est.status == 0) & (nees > 25.0)).mean() < 1e-3
    cov = est.covariance[weak]
    np.testing.assert_allclose(cov, np.swapaxes(cov, 1, 2), rtol=1e-12, atol=1e-15)
    assert np.linalg.eigvalsh(cov).min() >= -1e-15


def test_well_tensioned_readings_are_unchanged():
    truth, m = _readings((1.0, 3.0))
    for T in (m.tension, None):
        est = estimate("catenary", m.length, m.elevation, m.azimuth, m.quat, tension=T,
                       noise=SIM_NOISE)
        fo = estimate("catenary", m.length, m.elevation, m.azimuth, m.quat, tension=T,
                      noise=FIRST_ORDER)
        assert (est.status == 0).all()
        # first order holds: untouched, except the few readings whose lean and reel tension
        # disagree by 4 sigma, which the posterior reconciles
        same = (est.covariance == fo.covariance).all(axis=(1, 2)) & (
            est.position == fo.position).all(axis=1)
        assert same.mean() > 0.995
        assert 2.5 < _nees(est, truth).mean() < 3.5


@pytest.mark.parametrize("use_tension", [True, False])
def test_scalar_matches_vector_on_weak_readings(use_tension):
    truth, m = _readings((0.03, 0.5), seed=3, n=300)
    T = m.tension if use_tension else None
    vec = estimate("catenary", m.length, m.elevation, m.azimuth, m.quat, tension=T,
                   noise=SIM_NOISE)
    assert ((vec.status & Status.WEAK_TENSION) != 0).sum() > 50
    for i in range(len(truth)):
        one = estimate("catenary", float(m.length[i]), float(m.elevation[i]), float(m.azimuth[i]),
                       tuple(m.quat[i]), None if T is None else float(T[i]), noise=SIM_NOISE)
        assert one.status == vec.status[i], (i, one.status_words(), vec.status_words()[i])
        np.testing.assert_allclose(one.position, vec.position[i], rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(one.covariance, vec.covariance[i], rtol=1e-9, atol=1e-15,
                                   err_msg=f"reading {i}")


def test_huge_relative_uncertainty_stays_finite():
    """sigma_H / H of thousands: the sigma points reach the straight and the slack limits."""
    truth, m = _readings((0.2, 0.3), n=50)
    noise = replace(SIM_NOISE, tension_n=1e3, lean_rad=1.0)
    for vec in (True, False):
        if vec:
            est = estimate("catenary", m.length, m.elevation, m.azimuth, m.quat, m.tension,
                           noise=noise)
            covs, sts = est.covariance, est.status
        else:
            ones = [estimate("catenary", float(m.length[i]), float(m.elevation[i]),
                             float(m.azimuth[i]), tuple(m.quat[i]), float(m.tension[i]),
                             noise=noise) for i in range(len(truth))]
            covs = np.array([o.covariance for o in ones])
            sts = np.array([o.status for o in ones])
        use = (sts & Status.FALLBACK_STRAIGHT) == 0
        assert ((sts[use] & Status.WEAK_TENSION) != 0).all()
        assert np.isfinite(covs).all()
        assert np.linalg.eigvalsh(covs).min() >= -1e-12 * np.abs(covs).max()



def test_nees_command_json(capsys):
    import json

    from marsupial.cli import main

    assert main(["bench", "localizer-nees", "-n", "300", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [(r["h_lo"], r["h_hi"]) for r in rows][2] == (0.1, 0.2)
    assert all(r["n"] > 250 for r in rows)
    assert rows[2]["nees_first_order"] > rows[2]["nees"]
    assert 2.0 < rows[-1]["nees"] < 4.5 and rows[-1]["weak_fraction"] == 0.0
    assert main(["bench", "localizer-nees", "-n", "0"]) == 2


def test_width_across_the_azimuth_holds_an_uncertain_span():
    """A slack reading whose span may be anywhere from 0 to a metre: the posterior's variance
    across the azimuth is E[X^2] sigma_phi^2, so the error across it is about one sigma (first
    order, X_hat^2 sigma_phi^2 with X_hat near 0, gave a mean of 2.7 and single readings of 300)."""
    noise = SensorNoise()
    rng = np.random.default_rng(1)
    truth = studio_readings(2000, rng, None, h_tension=(0.03, 0.06))
    m = add_noise(truth, noise, rng)
    e = estimate("catenary", m.length, m.elevation, m.azimuth, m.quat, tension=None, noise=noise)
    post = ((np.asarray(e.status) & Status.WEAK_TENSION) != 0) & (truth.length <= 10)
    assert post.sum() > 1000
    across = np.stack([-np.sin(m.azimuth), np.cos(m.azimuth), np.zeros_like(m.azimuth)], axis=1)
    err = np.einsum("ni,ni->n", e.position - truth.position, across)
    var = np.einsum("ni,nij,nj->n", across, e.covariance, across)
    ratio = (err * err / var)[post]
    assert ratio.mean() < 2.0 and ratio.max() < 100.0, (ratio.mean(), ratio.max())


def test_ok_readings_hold_the_tails_of_h():
    """A reading reported ``ok`` from a narrow posterior holds the 4-sigma ends of its likelihood
    interval of H: sim noise, reel tension on, 0.06-0.2 N, where a 4-sigma reel tension used to
    be reported ok at NEES 46 (6.8 sigma)."""
    from tether_localizer.consistency import SIM_NOISE, nees_by_band

    for row in nees_by_band(SIM_NOISE, True, bands=((0.06, 0.1), (0.1, 0.2))):
        assert row["nees_ok_max"] <= 25.0
        assert 2.0 <= row["nees"] <= 4.5


def test_ok_readings_hold_a_lean_and_an_elevation_error_together():
    """Sim noise, no reel tension, 0.2-0.5 N: a +2.7 sigma lean and a -2.6 sigma elevation error
    push H the same way; the ring over the elevation error and H jointly holds it (it was
    reported ok at NEES 26.8 with the ends of H's interval alone)."""
    from tether_localizer.consistency import SIM_NOISE, nees_by_band

    (row,) = nees_by_band(SIM_NOISE, False, bands=((0.2, 0.5),))
    assert row["nees_ok_max"] <= 25.0, row
    assert 2.0 <= row["nees"] <= 4.5, row


@pytest.mark.parametrize("floor_z", [None, -0.45])
def test_lean_only_slack_bands_are_consistent(floor_z):
    """Default noise, no reel tension: at 0.03-0.06 N the lean says almost nothing about H and
    the prior decides. Flat in H it left slack truths in the posterior's thin tail (mean NEES
    5.04 / 5.09) and made 0.1-0.2 N too wide (1.85); the room prior puts both in 2-4.5."""
    from tether_localizer.consistency import nees_by_band

    rows = nees_by_band(SensorNoise(), False, bands=((0.03, 0.06), (0.1, 0.2)), floor_z=floor_z)
    for row in rows:
        assert 2.0 <= row["nees"] <= 4.5, row


@pytest.mark.parametrize("floor", [False, True])
def test_prior_is_the_density_of_readings_of_each_position(floor):
    """The prior of each H is |d(X, Z)/d(L, theta)| at fixed H (the UAV anywhere in the room),
    times exp(-H / G), per cell of log H: checked against central differences of the shape."""
    from tether_localizer.posterior import PRIOR_SCALE, _cells, _log_prior, _shapes_vec
    from tether_localizer.shape import tether_xz_vec

    rg, G = 0.0061 * 9.81, 6.0
    H = np.array([0.02, 0.05, 0.1, 0.3, 1.0, 3.0])
    n = H.size
    L, th = np.full(n, 2.4), np.full(n, 0.9)
    h = np.full(n, 0.3 if floor else np.inf)

    def xz(dl, dt):
        return tether_xz_vec(L + dl, np.cos(th + dt), np.sin(th + dt), (L + dl) * rg / H, h)

    e = 1e-6
    xlp, zlp, _ = xz(e, 0.0)
    xlm, zlm, _ = xz(-e, 0.0)
    xtp, ztp, _ = xz(0.0, e)
    xtm, ztm, _ = xz(0.0, -e)
    jac = np.abs((xlp - xlm) * (ztp - ztm) - (xtp - xtm) * (zlp - zlm)) / (4.0 * e * e)
    gr = xz(0.0, 0.0)[2]
    assert gr.any() == floor
    x, z, got = _shapes_vec(L, np.cos(th), np.sin(th), L * rg / H, h, gr)
    np.testing.assert_allclose(got, jac, rtol=1e-5)
    np.testing.assert_array_equal(np.stack([x, z]), np.stack(xz(0.0, 0.0)[:2]))
    u = np.log(H)[None, :]
    np.testing.assert_allclose(_log_prior(u, got[None, :], G)[0],
                               np.log(_cells(u)[0]) + np.log(jac) - H / (PRIOR_SCALE * G),
                               rtol=1e-5, atol=1e-6)
