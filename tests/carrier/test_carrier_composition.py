"""Composition odom ∘ mount ∘ reel estimate, with first-order covariance (hand-checked + Monte Carlo)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ugv_carrier.composition import compose_position, compose_position_arrays
from ugv_carrier.mount import ReelMount
from ugv_carrier.pose import Pose3D
from ugv_carrier.transforms import rpy_to_matrix, rpy_to_quat


def _odom(x=0.0, y=0.0, z=0.0, roll=0.0, pitch=0.0, yaw=0.0, cov=None) -> Pose3D:
    return Pose3D(np.array([x, y, z]), rpy_to_quat([roll, pitch, yaw]),
                  np.zeros((6, 6)) if cov is None else cov)


def test_identity_chain_adds_mount() -> None:
    p, c = compose_position(_odom(), ReelMount(), [1.0, 2.0, 3.0], np.eye(3) * 0.01)
    np.testing.assert_allclose(p, [1.0, 2.0, 3.45])
    np.testing.assert_allclose(c, np.eye(3) * 0.01)


def test_yaw_90_known_lever_arm() -> None:
    """Base at (1, 2) facing +y; mount 0.3 m ahead, 0.5 m up; UAV 2 m ahead of the reel, 1 m up."""
    mount = ReelMount.from_rpy([0.3, 0.0, 0.5])
    p, c = compose_position(_odom(1.0, 2.0, yaw=math.pi / 2), mount, [2.0, 0.0, 1.0])
    # lever in base_link = (2.3, 0, 1.5); rotated by +90 deg: (0, 2.3, 1.5)
    np.testing.assert_allclose(p, [1.0, 4.3, 1.5], atol=1e-12)
    np.testing.assert_allclose(c, 0.0, atol=1e-15)


def test_yaw_variance_gives_tangential_sigma2_lever2() -> None:
    s2 = 0.01  # yaw variance [rad^2]
    cov = np.zeros((6, 6))
    cov[5, 5] = s2
    mount = ReelMount.from_rpy([0.3, 0.0, 0.5])
    p, c = compose_position(_odom(1.0, 2.0, yaw=math.pi / 2, cov=cov), mount, [2.0, 0.0, 1.0])
    lever_xy = 2.3
    # tangent of the rotated lever (0, 2.3) under yaw is -x: all variance along x, none along y, z.
    expected = np.zeros((3, 3))
    expected[0, 0] = s2 * lever_xy ** 2
    np.testing.assert_allclose(c, expected, atol=1e-15)


def test_roll_and_pitch_variance_act_on_the_height() -> None:
    """Pitch tilts the 1 m high reel forward/back, roll sideways: sigma^2 * h^2 along x / y."""
    mount = ReelMount.from_rpy([0.0, 0.0, 1.0])
    cov = np.diag([0.0, 0.0, 0.0, 0.04, 0.09, 0.0])
    _, c = compose_position(_odom(cov=cov), mount, [0.0, 0.0, 0.0])
    np.testing.assert_allclose(c, np.diag([0.09, 0.04, 0.0]), atol=1e-15)


def test_translation_covariance_passes_through_and_reel_cov_is_rotated() -> None:
    cov = np.zeros((6, 6))
    cov[:3, :3] = np.diag([0.1, 0.2, 0.3])
    reel_cov = np.diag([0.04, 0.0, 0.0])  # along the reel x axis
    _, c = compose_position(_odom(yaw=math.pi / 2, cov=cov), ReelMount(), [0, 0, 0], reel_cov)
    # reel x is odom +y after the yaw
    np.testing.assert_allclose(c, np.diag([0.1, 0.2 + 0.04, 0.3]), atol=1e-15)


def test_cross_covariance_translation_yaw() -> None:
    """Correlated x and yaw (as odometry produces) enter through J S J^T, not only the diagonal."""
    cov = np.zeros((6, 6))
    cov[1, 1], cov[5, 5], cov[1, 5] = 0.01, 0.01, 0.008
    cov[5, 1] = cov[1, 5]
    _, c = compose_position(_odom(cov=cov), ReelMount.from_rpy([0, 0, 0]), [1.0, 0.0, 0.0])
    # y_uav = y + yaw * 1 m -> var = 0.01 + 0.01 + 2 * 0.008
    assert c[1, 1] == pytest.approx(0.036)


def test_rotated_mount() -> None:
    mount = ReelMount.from_rpy([0.0, 0.0, 0.5], [0.0, 0.0, math.pi])  # reel facing backwards
    p, _ = compose_position(_odom(), mount, [1.0, 0.0, 0.0])
    np.testing.assert_allclose(p, [-1.0, 0.0, 0.5], atol=1e-12)


def test_vectorized_matches_loop() -> None:
    rng = np.random.default_rng(4)
    n = 50
    cov6 = np.diag([0.01, 0.02, 0.001, 1e-4, 2e-4, 0.003])
    odom = _odom(0.5, -1.0, 0.0, 0.02, -0.01, 1.0, cov6)
    mount = ReelMount.from_rpy([0.1, 0.0, 0.45], [0.0, 0.0, 0.2])
    pts = rng.normal(size=(n, 3))
    covs = np.array([np.diag(rng.uniform(0.001, 0.01, 3)) for _ in range(n)])
    pv, cv = compose_position(odom, mount, pts, covs)
    assert pv.shape == (n, 3) and cv.shape == (n, 3, 3)
    for i in range(n):
        p1, c1 = compose_position(odom, mount, pts[i], covs[i])
        np.testing.assert_allclose(pv[i], p1, atol=1e-12)
        np.testing.assert_allclose(cv[i], c1, atol=1e-15)
    # one covariance broadcast to N points
    _, cb = compose_position(odom, mount, pts, covs[0])
    np.testing.assert_allclose(cb[3], compose_position(odom, mount, pts[3], covs[0])[1], atol=1e-15)


def test_vectorized_over_odometry_poses_too() -> None:
    rpy = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, math.pi / 2]])
    p, c = compose_position_arrays(np.zeros((2, 3)), rpy, np.zeros((2, 6, 6)), [0, 0, 0], np.eye(3),
                                   [1.0, 0.0, 0.0], np.zeros((3, 3)))
    np.testing.assert_allclose(p, [[1, 0, 0], [0, 1, 0]], atol=1e-12)
    assert c.shape == (2, 3, 3)


def test_monte_carlo_agrees_with_first_order() -> None:
    rng = np.random.default_rng(11)
    n = 200_000
    mean_rpy = np.array([0.05, -0.03, 0.7])
    mean_t = np.array([2.0, -1.0, 0.0])
    a = rng.normal(size=(6, 6)) * 0.3
    s = a @ a.T * 1e-3 + np.diag([1e-3, 2e-3, 1e-4, 3e-4, 3e-4, 2e-3])   # SPD, realistic sizes
    mount = ReelMount.from_rpy([0.2, 0.05, 0.45], [0.0, 0.05, 0.1])
    p_reel = np.array([1.5, 0.7, 1.8])
    c_reel = np.array([[0.01, 0.002, 0.0], [0.002, 0.02, 0.001], [0.0, 0.001, 0.005]])
    odom = Pose3D(mean_t, rpy_to_quat(mean_rpy), s)
    p_lin, c_lin = compose_position(odom, mount, p_reel, c_reel)

    d6 = rng.multivariate_normal(np.zeros(6), s, size=n)
    dp = rng.multivariate_normal(np.zeros(3), c_reel, size=n)
    r = rpy_to_matrix(mean_rpy + d6[:, 3:])
    lever = mount.to_base(p_reel + dp)
    samples = mean_t + d6[:, :3] + np.einsum("nij,nj->ni", r, lever)
    emp = np.cov(samples.T)
    np.testing.assert_allclose(samples.mean(axis=0), p_lin, atol=5e-3)
    np.testing.assert_allclose(emp, c_lin, rtol=0.03, atol=2e-4)


def test_bad_inputs_raise_naming_the_argument() -> None:
    with pytest.raises(ValueError, match="p_reel"):
        compose_position(_odom(), ReelMount(), [np.nan, 0, 0])
    with pytest.raises(ValueError, match="cov_reel"):
        compose_position(_odom(), ReelMount(), [0, 0, 0], np.full((3, 3), np.inf))
    with pytest.raises(ValueError, match="p_reel"):
        compose_position(_odom(), ReelMount(), [0, 0])
    with pytest.raises(ValueError, match="covariance"):
        Pose3D(np.zeros(3), [0, 0, 0, 1], np.zeros(5))
