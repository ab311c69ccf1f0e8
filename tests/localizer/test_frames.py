"""The paper's y-up frame -> REP-103 mapping."""

from __future__ import annotations

import numpy as np

from tether_localizer import estimate
from tether_localizer._common import lean_vec
from tether_localizer.frames import (PAPER_TO_REP103, lean_angle_paper_frame, paper_to_rep103_point,
                                     paper_to_rep103_quat, quat_to_matrix, straight_paper_frame)


def _random_quats(rng, n):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_mapping_is_a_proper_rotation_with_up_to_up():
    assert np.allclose(PAPER_TO_REP103 @ PAPER_TO_REP103.T, np.eye(3))
    assert np.isclose(np.linalg.det(PAPER_TO_REP103), 1.0)
    np.testing.assert_array_equal(PAPER_TO_REP103 @ [0, 1, 0], [0, 0, 1])  # up stays up
    np.testing.assert_array_equal(PAPER_TO_REP103 @ [0, 0, 1], [1, 0, 0])  # azimuth 0 -> +x
    np.testing.assert_array_equal(PAPER_TO_REP103 @ [1, 0, 0], [0, 1, 0])  # azimuth 90 -> +y


def test_eq1_in_paper_frame_maps_to_rep103_straight():
    rng = np.random.default_rng(1)
    L = rng.uniform(0, 10, 200)
    th = rng.uniform(-1.5, 1.5, 200)
    ph = rng.uniform(-3, 3, 200)
    mapped = paper_to_rep103_point(straight_paper_frame(L, th, ph))
    ours = estimate("straight", L, th, ph).position
    np.testing.assert_allclose(mapped, ours, atol=1e-12)


def test_quaternion_mapping_and_lean_angle():
    rng = np.random.default_rng(2)
    qp = _random_quats(rng, 300)
    qr = paper_to_rep103_quat(qp)
    M = PAPER_TO_REP103
    np.testing.assert_allclose(quat_to_matrix(qr), M @ quat_to_matrix(qp) @ M.T, atol=1e-12)
    beta_paper = lean_angle_paper_frame(qp)
    # ours is signed toward the tether azimuth; with the azimuth of the lean itself it equals
    # the paper's asin(n_up / |n|)
    n = quat_to_matrix(qr)[:, :, 2]
    az = np.arctan2(n[:, 1], n[:, 0])
    beta_ours, ok = lean_vec(qr, np.cos(az), np.sin(az))
    assert ok.all()
    np.testing.assert_allclose(beta_ours, beta_paper, atol=1e-9)
