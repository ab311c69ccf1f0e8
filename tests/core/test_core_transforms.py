"""marsupial_core.transforms: the one set of rigid-transform helpers (batch, scalar, NaN rule)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marsupial_core import transforms as tf


def _random_quats(rng, n):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_scalar_path_matches_batch_path() -> None:
    rng = np.random.default_rng(0)
    qs = _random_quats(rng, 50)
    batch = tf.quat_to_matrix(qs)
    for q, r in zip(qs, batch):
        np.testing.assert_allclose(tf.quat_to_matrix(q), r, atol=1e-14)
        np.testing.assert_allclose(tf.quat_to_matrix(list(q)), r, atol=1e-14)
    prod = tf.quat_multiply(qs[:-1], qs[1:])
    for a, b, p in zip(qs[:-1], qs[1:], prod):
        np.testing.assert_allclose(tf.quat_multiply(tuple(a), tuple(b)), p, atol=1e-15)
    yaws = tf.yaw_of(qs)
    for q, y in zip(qs, yaws):
        assert tf.yaw_of(q) == pytest.approx(float(y), abs=1e-14)
    np.testing.assert_allclose(tf.quat_conjugate(qs)[3], tf.quat_conjugate(qs[3]))


def test_matrix_is_rotation_and_product_composes() -> None:
    rng = np.random.default_rng(1)
    a, b = _random_quats(rng, 2)
    ra, rb = tf.quat_to_matrix(a), tf.quat_to_matrix(b)
    np.testing.assert_allclose(ra @ ra.T, np.eye(3), atol=1e-14)
    np.testing.assert_allclose(tf.quat_to_matrix(tf.quat_multiply(a, b)), ra @ rb, atol=1e-14)
    np.testing.assert_allclose(tf.quat_to_matrix(tf.quat_conjugate(a)), ra.T, atol=1e-14)
    # a non-unit quaternion is the rotation it points at
    np.testing.assert_allclose(tf.quat_to_matrix(3.0 * a), ra, atol=1e-14)


def test_yaw_helpers() -> None:
    for yaw in (-3.0, -1.0, 0.0, 0.7, 3.1):
        q = tf.quat_from_yaw(yaw)
        assert tf.yaw_of(q) == pytest.approx(yaw)
        np.testing.assert_allclose(q, tf.quat_from_rpy(0.0, 0.0, yaw), atol=1e-15)
        np.testing.assert_allclose(q, tf.rpy_to_quat([0.0, 0.0, yaw]), atol=1e-15)
    np.testing.assert_allclose(tf.yaw_of(tf.quat_from_yaw(np.array([0.1, 0.2]))), [0.1, 0.2])
    assert tf.yaw_of(tf.quat_from_rpy(0.3, -0.2, 1.1)) == pytest.approx(1.1)


def test_wrap_angle() -> None:
    assert tf.wrap_angle(3 * math.pi) == pytest.approx(-math.pi)
    assert isinstance(tf.wrap_angle(1.0), float)
    np.testing.assert_allclose(tf.wrap_angle([3 * np.pi, -3 * np.pi / 2, 0.1]), [-np.pi, np.pi / 2, 0.1])
    assert math.isnan(tf.wrap_angle(math.nan))


def test_nan_in_nan_out_and_explicit_validation() -> None:
    bad = [math.nan, 0.0, 0.0, 1.0]
    assert np.all(np.isnan(tf.quat_to_matrix(bad)))
    assert np.all(np.isnan(tf.quat_to_matrix([0.0, 0.0, 0.0, 0.0])))
    batch = tf.quat_to_matrix(np.array([[0.0, 0.0, 0.0, 1.0], bad, [0.0, 0.0, 0.0, 0.0]]))
    np.testing.assert_allclose(batch[0], np.eye(3))
    assert np.all(np.isnan(batch[1])) and np.all(np.isnan(batch[2]))
    assert math.isnan(tf.yaw_of(bad))
    assert np.all(np.isnan(tf.quat_multiply(bad, [0, 0, 0, 1])))
    with pytest.raises(ValueError, match="non-finite"):
        tf.quat_to_matrix(bad, check=True)
    with pytest.raises(ValueError, match="zero norm"):
        tf.quat_normalize([0, 0, 0, 0])
    with pytest.raises(ValueError, match="4 components"):
        tf.quat_to_matrix(np.zeros((2, 3)))


def test_se3_compose_invert_batch_and_single() -> None:
    rng = np.random.default_rng(2)
    t1, t2 = rng.normal(size=(2, 5, 3))
    q1, q2 = _random_quats(rng, 5), _random_quats(rng, 5)
    t, q = tf.compose(t1, q1, t2, q2)
    assert np.all(q[:, 3] >= 0)
    p = rng.normal(size=3)
    for i in range(5):
        ts, qs = tf.compose(t1[i], q1[i], t2[i], q2[i])
        np.testing.assert_allclose(ts, t[i], atol=1e-14)
        np.testing.assert_allclose(qs, q[i], atol=1e-14)
        np.testing.assert_allclose(tf.transform_point(ts, qs, p),
                                   tf.transform_point(t1[i], q1[i], tf.transform_point(t2[i], q2[i], p)), atol=1e-12)
        ti, qi = tf.invert(ts, qs)
        t0, q0 = tf.compose(ts, qs, ti, qi)
        np.testing.assert_allclose(t0, 0.0, atol=1e-12)
        np.testing.assert_allclose(tf.quat_to_matrix(q0), np.eye(3), atol=1e-12)
    ti, qi = tf.invert(t, q)
    np.testing.assert_allclose(tf.compose(t, q, ti, qi)[0], 0.0, atol=1e-12)
    # one transform, many points
    pts = rng.normal(size=(7, 3))
    np.testing.assert_allclose(tf.transform_points(t1[0], q1[0], pts)[3], tf.transform_point(t1[0], q1[0], pts[3]))


def test_se2_compose_invert() -> None:
    a, b = (1.0, -2.0, 0.7), (0.3, 0.4, -1.2)
    c = tf.se2_compose(a, b)
    t, q = tf.compose([a[0], a[1], 0], tf.quat_from_yaw(a[2]), [b[0], b[1], 0], tf.quat_from_yaw(b[2]))
    assert c[:2] == pytest.approx(tuple(t[:2]))
    assert tf.wrap_angle(c[2]) == pytest.approx(tf.yaw_of(q))
    e = tf.se2_compose(a, tf.se2_invert(a))
    assert e == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    assert tf.se2_transform_point(a, *b[:2]) == pytest.approx(c[:2])
