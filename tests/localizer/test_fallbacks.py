"""Bad and degenerate readings: status words, NaN or fallback, inflated covariance."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tether_localizer import SensorNoise, Status, estimate, parse_status_word, status_word
from tether_localizer.synthetic import lean_quaternion, readings_from_geometry

GOOD_Q = tuple(lean_quaternion(1.2, 0.3))
LEVEL = (0.0, 0.0, 0.0, 1.0)


def test_status_words_round_trip():
    assert status_word(0) == "ok"
    code = Status.BAD_QUATERNION | Status.FALLBACK_STRAIGHT
    assert status_word(code) == "bad_quaternion+fallback_straight"
    assert parse_status_word(status_word(code)) == code
    for flag in Status:
        if flag:
            assert flag.word == flag.name.lower()
            assert parse_status_word(flag.word) == flag
    with pytest.raises(ValueError):
        parse_status_word("nonsense")


@pytest.mark.parametrize("method", ["straight", "paper", "catenary"])
@pytest.mark.parametrize("args, word", [
    ((math.nan, 0.5, 0.3), "nan_input"),
    ((2.0, math.inf, 0.3), "nan_input"),
    ((-0.5, 0.5, 0.3), "negative_length"),
    ((1e300, 0.5, 0.3), "length_out_of_range"),
    ((2.0, 1.7, 0.3), "elevation_out_of_range"),
])
def test_unusable_angles_give_nan(method, args, word):
    est = estimate(method, *args, GOOD_Q)
    assert est.status_words() == word
    assert np.isnan(est.position).all() and np.isnan(est.covariance).all()
    assert not est.valid


@pytest.mark.parametrize("vectorized", [False, True])
def test_huge_reel_tension_is_rejected_without_poisoning_the_covariance(vectorized):
    """A reel tension so large its squares overflow is ``bad_tension``; the lean figure is used."""
    args = (3.0, 0.7, 0.2, GOOD_Q, 1e200)
    if vectorized:
        args = tuple(np.array([a]) if np.isscalar(a) else np.array([a]) for a in args)
    est = estimate("catenary", *args)
    assert "bad_tension" in np.atleast_1d(est.status_words())[0]
    assert np.isfinite(est.position).all() and np.isfinite(est.covariance).all()


def test_catenary_falls_back_with_inflated_covariance():
    noise = SensorNoise()
    straight = estimate("straight", 2.0, 0.5, 0.3, noise=noise)
    cases = {
        LEVEL: "fallback_straight+slack_tether",
        (0.0, 0.0, 0.0, 2.0): "bad_quaternion+fallback_straight",
        tuple(lean_quaternion(1.2, 0.3 + math.pi)): "singular_tension+fallback_straight",
        tuple(lean_quaternion(0.5, 0.3)): "singular_tension+fallback_straight",
    }
    for q, word in cases.items():
        est = estimate("catenary", 2.0, 0.5, 0.3, q)
        assert est.status_words() == word
        np.testing.assert_allclose(est.position, straight.position, rtol=1e-14)
        extra = (noise.fallback_rel * 2.0) ** 2
        np.testing.assert_allclose(est.covariance, straight.covariance + extra * np.eye(3), rtol=1e-12)


def test_vertical_tether():
    est = estimate("catenary", 2.0, math.pi / 2, 0.3, GOOD_Q)
    assert est.status == Status.VERTICAL_TETHER | Status.FALLBACK_STRAIGHT
    np.testing.assert_allclose(est.position, [0, 0, 2], atol=1e-12)
    s = estimate("straight", 2.0, math.pi / 2, 0.3)
    assert s.status == Status.VERTICAL_TETHER and s.valid
    p = estimate("paper", 2.0, math.pi / 2, 0.3, GOOD_Q)
    assert p.status & Status.VERTICAL_TETHER and not p.valid


def test_reel_tension_rescues_bad_attitude_and_bad_tension_falls_back_to_lean():
    r = readings_from_geometry(1.8, 1.2, 0.3, 0.8)
    L, th, ph, T = float(r.length[0]), float(r.elevation[0]), float(r.azimuth[0]), float(r.tension[0])
    exact = r.position[0]
    est = estimate("catenary", L, th, ph, (0.0, 0.0, 0.0, 3.0), T)
    assert est.status == Status.BAD_QUATERNION  # a warning: the position is the catenary's
    np.testing.assert_allclose(est.position, exact, atol=1e-12)
    # a broken sensor (10 sigma below zero, infinite): bad_tension, the lean's figure is used
    for bad_t in (-1.0, math.inf):
        est = estimate("catenary", L, th, ph, tuple(r.quat[0]), bad_t)
        assert est.status == Status.BAD_TENSION
        np.testing.assert_allclose(est.position, exact, atol=1e-12)
    # about zero: a slack tether by the reel, a taut one by the lean; nothing tells which is wrong
    # (the sensor, or a UAV out of the hover balance), so the estimate spans both, flagged
    for weak_t in (0.0, 1e-3):
        est = estimate("catenary", L, th, ph, tuple(r.quat[0]), weak_t)
        assert est.status & Status.BAD_TENSION and not est.status & Status.FALLBACK_STRAIGHT
        err = np.linalg.norm(est.position - exact)
        assert err < 3.0 * math.sqrt(np.trace(est.covariance)), weak_t
    est = estimate("catenary", L, th, ph, tuple(r.quat[0]), math.nan)  # not measured
    assert est.status == 0


def test_paper_statuses():
    assert estimate("paper", 2.0, -0.2, 0.0, GOOD_Q).status_words() == "nonpositive_elevation"
    assert estimate("paper", 2.0, 0.0, 0.0, GOOD_Q).status_words() == "nonpositive_elevation"
    assert estimate("paper", 2.0, 0.5, 0.0, LEVEL).status_words() == "slack_tether"
    assert estimate("paper", 2.0, 0.5, 0.0, None).status_words() == "bad_quaternion"


def test_two_catenaries_fit_the_reel_tension():
    """T_reel below the tether weight: two catenaries; the lean picks the nearer, else the
    taut one with a flag."""
    r = readings_from_geometry(2.5, 0.3, 0.0, 0.05)  # very slack: reel tension < tether weight
    L, th, T = float(r.length[0]), float(r.elevation[0]), float(r.tension[0])
    assert T < 0.0061 * 9.81 * L
    est = estimate("catenary", L, th, 0.0, tuple(r.quat[0]), T)
    assert est.status == Status.WEAK_TENSION  # 0.05 N: the covariance warning, position exact
    np.testing.assert_allclose(est.position, r.position[0], atol=1e-9)
    est2 = estimate("catenary", L, th, 0.0, None, T)
    assert est2.status & Status.TENSION_AMBIGUOUS and est2.valid


def test_fusion_weights_follow_noise():
    r = readings_from_geometry(1.8, 1.2, 0.3, 0.8)
    L, th, ph = float(r.length[0]), float(r.elevation[0]), float(r.azimuth[0])
    wrong_t = float(r.tension[0]) * 1.5
    lean_only = estimate("catenary", L, th, ph, tuple(r.quat[0]))
    trust_reel = estimate("catenary", L, th, ph, tuple(r.quat[0]), wrong_t,
                          noise=SensorNoise(tension_n=1e-6, lean_rad=0.1, elevation_rad=1e-6, length_m=1e-6))
    trust_lean = estimate("catenary", L, th, ph, tuple(r.quat[0]), wrong_t,
                          noise=SensorNoise(tension_n=100.0, lean_rad=1e-6, elevation_rad=1e-6))
    reel_only = estimate("catenary", L, th, ph, None, wrong_t)
    np.testing.assert_allclose(trust_lean.position, lean_only.position, atol=1e-6)
    np.testing.assert_allclose(trust_reel.position, reel_only.position, atol=1e-6)
    assert np.abs(trust_reel.position - lean_only.position).max() > 1e-3
