"""A reel frame that is not level (mount roll/pitch, carrier on a slope): ``reel_attitude``."""

from __future__ import annotations

import numpy as np
import pytest

from tether_localizer import estimate
from tether_localizer.frames import quat_multiply, quat_to_matrix
from tether_localizer.synthetic import readings_from_geometry


def _rpy_quat(roll: float, pitch: float, yaw: float) -> np.ndarray:
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    return np.array([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy])


def _tilted(level, att):
    """Re-express level-frame readings as a reel tilted by ``att`` measures them."""
    R = quat_to_matrix(att)                      # reel -> level
    c = np.cos(level.elevation)
    t_level = np.stack([c * np.cos(level.azimuth), c * np.sin(level.azimuth),
                        np.sin(level.elevation)], -1)
    t_reel = t_level @ R                         # R^T t for each row
    el = np.arcsin(t_reel[:, 2])
    az = np.arctan2(t_reel[:, 1], t_reel[:, 0])
    inv = att * np.array([-1.0, -1.0, -1.0, 1.0])
    q_reel = quat_multiply(np.broadcast_to(inv, level.quat.shape), level.quat)
    return el, az, q_reel, level.position @ R


@pytest.mark.parametrize("rpy", [(0.0, 0.15, 0.0), (0.15, 0.0, 0.0), (-0.1, 0.2, 0.4)])
@pytest.mark.parametrize("with_tension", [False, True])
def test_catenary_is_exact_for_a_tilted_reel(rpy, with_tension):
    level = readings_from_geometry(span=np.array([1.0, 2.0, 2.5]), rise=np.array([1.2, 0.8, 1.5]),
                                   azimuth=np.array([0.3, -0.8, 2.0]),
                                   h_tension=np.array([0.4, 1.0, 3.0]))
    att = _rpy_quat(*rpy)
    el, az, q_reel, truth_reel = _tilted(level, att)
    est = estimate("catenary", level.length, el, az, q_reel,
                   level.tension if with_tension else None, reel_attitude=att)
    # 0.4 N from the lean alone under the default noise: sigma_H / H > 0.1 and the position
    # sensitive to H, a covariance warning only (the reel tension makes it well known)
    assert est.status_words() == (["ok"] * 3 if with_tension else ["weak_tension", "ok", "ok"])
    np.testing.assert_allclose(est.position, truth_reel, atol=1e-9)
    cov = est.covariance
    np.testing.assert_allclose(cov, np.swapaxes(cov, 1, 2), atol=1e-15)
    assert (np.linalg.eigvalsh(cov) > -1e-15).all()
    # ignoring the tilt is measurably wrong: the reason the argument exists
    naive = estimate("catenary", level.length, el, az, q_reel)
    assert np.abs(naive.position - truth_reel).max() > 1e-3


def test_identity_attitude_changes_nothing_and_scalars_stay_scalars():
    level = readings_from_geometry(span=np.array([2.0]), rise=np.array([1.0]),
                                   azimuth=np.array([0.5]), h_tension=np.array([0.8]))
    args = (float(level.length[0]), float(level.elevation[0]), float(level.azimuth[0]),
            level.quat[0])
    plain = estimate("catenary", *args)
    tilted = estimate("catenary", *args, reel_attitude=(0.0, 0.0, 0.0, 1.0))
    assert tilted.position.shape == (3,) and tilted.covariance.shape == (3, 3)
    assert isinstance(tilted.status, int)
    np.testing.assert_allclose(tilted.position, plain.position, atol=1e-12)
    np.testing.assert_allclose(tilted.covariance, plain.covariance, atol=1e-15)


@pytest.mark.parametrize("att", [(0.0, 0.0, 0.0, 2.0), (np.nan, 0.0, 0.0, 1.0)])
def test_unusable_reel_attitude_is_a_status_not_a_level_guess(att):
    est = estimate("straight", 2.0, 0.5, 0.3, reel_attitude=att)
    assert est.status_words() == "bad_reel_attitude"
    assert np.isnan(est.position).all()
