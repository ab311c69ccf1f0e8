"""A tether partly lying on the floor: the touchdown shape, exactness, status, consistency."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tether_localizer import SensorNoise, Status, estimate
from tether_localizer.consistency import SIM_NOISE, nees_by_band
from tether_localizer.shape import grounded_xz_vec, tether_xz_vec
from tether_localizer.synthetic import add_noise, readings_from_geometry, studio_readings

RG = 0.0061 * 9.81


@pytest.mark.parametrize("floor_z", [0.0, -0.45])
@pytest.mark.parametrize("use_tension", [False, True])
def test_noise_free_grounded_readings_are_exact(floor_z, use_tension):
    rng = np.random.default_rng(4)
    r = studio_readings(3000, rng, h_tension=(0.02, 1.0), rise=(0.05, 2.5), floor_z=floor_z)
    assert 0.03 < r.grounded.mean() < 0.6
    est = estimate("catenary", r.length, r.elevation, r.azimuth, r.quat,
                   tension=r.tension if use_tension else None, floor_z=floor_z)
    err = np.linalg.norm(est.position - r.position, axis=1)
    assert err.max() < 1e-9
    st = np.asarray(est.status)
    # grounded ones say so; nothing is an error (weak_tension is the covariance warning)
    assert ((st[r.grounded] & Status.GROUNDED) != 0).all()
    assert ((st & ~(Status.GROUNDED | Status.WEAK_TENSION)) == 0).all()
    # without the floor the same readings are far off: the free catenary cannot lie down
    free = estimate("catenary", r.length, r.elevation, r.azimuth, r.quat,
                    tension=r.tension if use_tension else None)
    assert np.linalg.norm(free.position - r.position, axis=1)[r.grounded].mean() > 0.1


def test_grounded_shape_hand_values():
    """Reel on the floor, H = 0.1 N, elevation 45 deg: rise a (sec - 1), span L + a (asinh 1 - 1)."""
    a = 0.1 / RG
    L = 3.0
    th = math.radians(45.0)
    x, z, *_ = grounded_xz_vec(np.array([L]), np.cos([th]), np.sin([th]), np.array([a]),
                               np.array([0.0]))
    assert z[0] == pytest.approx(a * (math.sqrt(2.0) - 1.0), rel=1e-12)
    assert x[0] == pytest.approx(L + a * (math.asinh(1.0) - 1.0), rel=1e-12)
    # the free and touchdown shapes meet where the free vertex just touches the floor
    from tether_localizer.shape import dip_vec, free_xz_vec
    r = readings_from_geometry(2.0, 0.3, 0.0, 0.05)
    c, s = np.cos(r.elevation), np.sin(r.elevation)
    k = r.length * RG / 0.05
    xf, zf, w, q, _ = free_xz_vec(r.length, c, s, k)
    depth = dip_vec(r.length, c, s, k, w, q)
    assert depth[0] > 0.01  # this tether sags below the reel
    xg, zg, *_ = grounded_xz_vec(r.length, c, s, r.length / k, depth)
    np.testing.assert_allclose([xg[0], zg[0]], [xf[0], zf[0]], atol=1e-12)
    x2, z2, down = tether_xz_vec(r.length, c, s, k, 0.5 * depth)
    assert down[0] and x2[0] > xf[0]  # with the floor higher, the tether lies on it


def test_scalar_matches_vector_with_a_floor():
    rng = np.random.default_rng(7)
    truth = studio_readings(200, rng, h_tension=(0.05, 1.0), rise=(0.1, 2.0), floor_z=-0.3)
    m = add_noise(truth, SIM_NOISE, rng)
    vec = estimate("catenary", m.length, m.elevation, m.azimuth, m.quat, tension=m.tension,
                   noise=SIM_NOISE, floor_z=-0.3)
    assert ((np.asarray(vec.status) & Status.GROUNDED) != 0).sum() > 10
    for i in range(len(truth)):
        one = estimate("catenary", float(m.length[i]), float(m.elevation[i]), float(m.azimuth[i]),
                       tuple(m.quat[i]), float(m.tension[i]), noise=SIM_NOISE, floor_z=-0.3)
        assert one.status == vec.status[i]
        np.testing.assert_allclose(one.position, vec.position[i], rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(one.covariance, vec.covariance[i], rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize("floor_z", [0.0, -0.45])
def test_grounded_covariance_is_consistent(floor_z):
    rows = nees_by_band(SIM_NOISE, True, n_per_band=1500, floor_z=floor_z,
                        bands=((0.03, 0.06), (0.06, 0.1), (0.1, 0.2)))
    assert max(row["grounded_fraction"] for row in rows) > 0.15
    for row in rows:
        assert 2.0 < row["nees"] < 4.5, row


def test_floor_z_is_checked():
    with pytest.raises(ValueError, match="floor_z"):
        estimate("catenary", 2.0, 0.5, 0.0, (0.0, 0.0, 0.0, 1.0), floor_z=0.2)
    with pytest.raises(ValueError, match="floor_z"):
        estimate("catenary", [2.0], [0.5], [0.0], floor_z=np.array([0.1]))
    # NaN = no floor: the same as None
    a = estimate("catenary", 2.0, 0.5, 0.0, (0.0, 0.0, 0.0, 1.0), floor_z=math.nan)
    b = estimate("catenary", 2.0, 0.5, 0.0, (0.0, 0.0, 0.0, 1.0))
    np.testing.assert_array_equal(a.position, b.position)
    assert a.status == b.status


def test_sideways_tilt_does_not_bias_the_lean_tension():
    """Wind from the side: the UAV tilts its thrust out of the tether plane and keeps the in-plane
    balance (thrust along n = (cos beta, p, sin beta) in along/side/up). catenary's in-plane lean
    stays exact; the total tilt (the paper's Eq. 20, kept in ``paper``) reads a larger tension."""
    from tether_localizer.synthetic import lean_quaternion
    az = 0.4
    r = readings_from_geometry(2.0, 1.0, az, 0.3)
    beta = float(r.lean[0])
    p = math.tan(math.radians(3.0))  # 3 deg sideways
    n = np.array([math.cos(beta), p, math.sin(beta)])
    n /= np.linalg.norm(n)
    q = tuple(np.atleast_2d(lean_quaternion(math.asin(n[2]), az + math.atan2(n[1], n[0])))[0])
    tight = SensorNoise(lean_rad=1e-4, elevation_rad=1e-4, length_m=1e-4)
    est = estimate("catenary", float(r.length[0]), float(r.elevation[0]), az, q, noise=tight)
    np.testing.assert_allclose(est.position, r.position[0], atol=1e-9)
    level = estimate("catenary", float(r.length[0]), float(r.elevation[0]), az,
                     tuple(r.quat[0]), noise=tight)
    paper_tilted = estimate("paper", float(r.length[0]), float(r.elevation[0]), az, q)
    paper_level = estimate("paper", float(r.length[0]), float(r.elevation[0]), az,
                           tuple(r.quat[0]))
    np.testing.assert_allclose(level.position, est.position, atol=1e-9)
    assert np.linalg.norm(paper_tilted.position - paper_level.position) > 1e-3


@pytest.mark.parametrize("floor_z", [0.0, -0.45])
def test_reel_tension_too_weak_for_a_free_tether_goes_to_the_floor_model(floor_z):
    """A reel tension below what any free catenary of that length needs says the tether lies on
    the floor. Seen in the ground-station flights: a UAV tilting to manoeuvre makes the lean read a
    taut tether (or none: singular); the estimate must not take the lean's free shape with a tight
    covariance (it did: 1.4 m off at sd 0.03 m), nor fall back to straight."""
    rng = np.random.default_rng(11)
    r = studio_readings(4000, rng, h_tension=(0.02, 0.3), rise=(0.3, 2.0), floor_z=floor_z)
    rg_len = RG * r.length
    c = np.cos(r.elevation)
    weak = r.grounded & (r.tension < c * rg_len)         # the free reel-tension quadratic has no root
    assert weak.sum() > 50
    i = np.flatnonzero(weak)
    for lean in ("taut", "toward_reel"):
        # the UAV tilted (1.75 lean sigmas of the default noise): 1 deg from level away from the
        # reel (a taut figure for these tensions) or 1 deg toward the reel (singular)
        tilt = math.radians(1.0) if lean == "taut" else -math.radians(1.0)
        beta = math.pi / 2 - tilt
        alpha = math.pi / 2 - beta
        az = r.azimuth[i]
        q = np.stack([-np.sin(az) * math.sin(alpha / 2), np.cos(az) * math.sin(alpha / 2),
                      np.zeros(i.size), np.full(i.size, math.cos(alpha / 2))], axis=1)
        est = estimate("catenary", r.length[i], r.elevation[i], r.azimuth[i], q,
                       tension=r.tension[i], floor_z=floor_z)
        st = np.asarray(est.status)
        assert ((st & Status.FALLBACK_STRAIGHT) == 0).all(), lean
        err = np.linalg.norm(est.position - r.position[i], axis=1)
        sd = np.sqrt(np.trace(est.covariance, axis1=1, axis2=2))
        # never confidently wrong: every error within 5 sigma (3-D), most readings on the floor model
        assert (err < 5.0 * sd + 1e-6).all(), (lean, float((err / sd).max()))
        if lean == "toward_reel":
            # the lean says nothing (singular): the reel tension alone gives the touchdown shape,
            # exact on these noise-free tensions (before: straight fallback, up to 2.7 m off)
            assert ((st & Status.GROUNDED) != 0).all()
            assert err.max() < 1e-6
        # and the scalar path agrees with the vector one
        for j in range(0, i.size, max(1, i.size // 10)):
            one = estimate("catenary", float(r.length[i][j]), float(r.elevation[i][j]),
                           float(r.azimuth[i][j]), tuple(q[j]), tension=float(r.tension[i][j]),
                           floor_z=floor_z)
            np.testing.assert_allclose(one.position, est.position[j], atol=1e-9)


@pytest.mark.parametrize("floor_z", [None, -0.45])
@pytest.mark.parametrize("h", [0.01, 0.03, 0.06])
def test_slack_tether_reel_near_zero_is_read_as_slack_not_straight(floor_z, h):
    """The end of make demo's return: the reel reels in, its tension reads about zero (noise makes
    it negative) and the UAV leans toward the reel as it brakes. The closed forms have nothing
    (bad_tension, singular lean); the straight fallback put the UAV 0.5-0.76 m off at sd 0.2 m.
    The posterior reads the near-zero tension as a sagging tether, with a covariance that holds
    the truth. A tension far below zero is a broken sensor: bad_tension and the fallback."""
    r = readings_from_geometry(0.9, 0.75, 0.3, h, floor_z=floor_z)
    noise = SensorNoise()
    alpha = -math.radians(2.0)                         # leaning toward the reel (braking)
    az = float(r.azimuth[0])
    q = (-math.sin(az) * math.sin(alpha / 2), math.cos(az) * math.sin(alpha / 2), 0.0,
         math.cos(alpha / 2))
    args = (float(r.length[0]), float(r.elevation[0]), az, q)
    for t_read in (-0.01, 0.0, 0.02):
        est = estimate("catenary", *args, tension=t_read, noise=noise, floor_z=floor_z)
        assert not est.status & Status.FALLBACK_STRAIGHT, t_read
        err = float(np.linalg.norm(np.asarray(est.position) - r.position[0]))
        sd = math.sqrt(float(np.trace(np.asarray(est.covariance))))
        assert err < 3.0 * sd, (t_read, err, sd)
        vec = estimate("catenary", *(np.array([v]) for v in args[:3]), np.array([q]),
                       tension=np.array([t_read]), noise=noise, floor_z=floor_z)
        np.testing.assert_allclose(vec.position[0], est.position, atol=1e-12)
    broken = estimate("catenary", *args, tension=-5.0, noise=noise, floor_z=floor_z)
    assert broken.status & Status.BAD_TENSION and broken.status & Status.FALLBACK_STRAIGHT
