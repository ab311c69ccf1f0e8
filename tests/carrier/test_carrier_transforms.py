"""Quaternion / rpy / SE(3) helpers."""

from __future__ import annotations

import numpy as np
import pytest

from ugv_carrier import transforms as tf


def _random_rpy(rng: np.random.Generator, n: int) -> np.ndarray:
    return np.column_stack([rng.uniform(-np.pi, np.pi, n), rng.uniform(-1.5, 1.5, n),
                            rng.uniform(-np.pi, np.pi, n)])


def test_rpy_quat_matrix_round_trip() -> None:
    rng = np.random.default_rng(1)
    rpy = _random_rpy(rng, 200)
    r = tf.rpy_to_matrix(rpy)
    q = tf.rpy_to_quat(rpy)
    np.testing.assert_allclose(tf.quat_to_matrix(q), r, atol=1e-12)
    np.testing.assert_allclose(tf.matrix_to_rpy(r), rpy, atol=1e-9)
    q2 = tf.matrix_to_quat(r)
    # same rotation (q and -q are the same)
    np.testing.assert_allclose(np.abs(np.sum(q2 * q, axis=1)), 1.0, atol=1e-12)
    assert np.all(q2[:, 3] >= 0)


def test_yaw_90_rotates_x_to_y() -> None:
    q = tf.rpy_to_quat([0.0, 0.0, np.pi / 2])
    np.testing.assert_allclose(q, [0, 0, np.sqrt(0.5), np.sqrt(0.5)], atol=1e-15)
    np.testing.assert_allclose(tf.quat_to_matrix(q) @ [1, 0, 0], [0, 1, 0], atol=1e-15)


def test_compose_and_invert() -> None:
    rng = np.random.default_rng(2)
    t1, t2 = rng.normal(size=3), rng.normal(size=3)
    q1, q2 = tf.rpy_to_quat(_random_rpy(rng, 1)[0]), tf.rpy_to_quat(_random_rpy(rng, 1)[0])
    t, q = tf.compose(t1, q1, t2, q2)
    p = rng.normal(size=3)
    np.testing.assert_allclose(tf.transform_points(t, q, p),
                               tf.transform_points(t1, q1, tf.transform_points(t2, q2, p)), atol=1e-12)
    ti, qi = tf.invert(t, q)
    t0, q0 = tf.compose(t, q, ti, qi)
    np.testing.assert_allclose(t0, 0.0, atol=1e-12)
    np.testing.assert_allclose(tf.quat_to_matrix(q0), np.eye(3), atol=1e-12)


def test_rpy_derivatives_match_finite_differences() -> None:
    rng = np.random.default_rng(3)
    rpy = _random_rpy(rng, 1)[0]
    d = tf.rpy_matrix_derivatives(rpy)
    h = 1e-6
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        fd = (tf.rpy_to_matrix(rpy + e) - tf.rpy_to_matrix(rpy - e)) / (2 * h)
        np.testing.assert_allclose(d[k], fd, atol=1e-8)


def test_bad_quaternions_raise_clear_errors() -> None:
    with pytest.raises(ValueError, match="zero norm"):
        tf.quat_to_matrix([0, 0, 0, 0])
    with pytest.raises(ValueError, match="non-finite"):
        tf.quat_to_matrix([np.nan, 0, 0, 1])
    with pytest.raises(ValueError, match="4 components"):
        tf.quat_normalize([0, 0, 1])


def test_wrap_angle() -> None:
    np.testing.assert_allclose(tf.wrap_angle([3 * np.pi, -3 * np.pi / 2, 0.1]), [-np.pi, np.pi / 2, 0.1])


@pytest.mark.parametrize("rpy", [[np.pi, 0, 0], [0, np.pi, 0], [0, 0, np.pi], [np.pi / 2, 0, np.pi],
                                 [0, 0, 0]])
def test_matrix_to_quat_on_half_turns(rpy) -> None:
    r = tf.rpy_to_matrix(rpy)
    np.testing.assert_allclose(tf.quat_to_matrix(tf.matrix_to_quat(r)), r, atol=1e-12)
