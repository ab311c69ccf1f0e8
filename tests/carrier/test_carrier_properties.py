"""Property tests (hypothesis) for the carrier cores."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from ugv_carrier.composition import compose_position
from ugv_carrier.mount import ReelMount
from ugv_carrier.odometry import DiffDriveParams, OdomStatus, WheelOdometry
from ugv_carrier.pose import Pose3D
from ugv_carrier.transforms import rpy_to_quat

finite = st.floats(-10.0, 10.0, allow_nan=False)
angle = st.floats(-math.pi, math.pi, allow_nan=False)
small_angle = st.floats(-0.3, 0.3, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(st.lists(finite, min_size=3, max_size=3), small_angle, small_angle, angle,
       st.lists(finite, min_size=3, max_size=3), st.integers(0, 2**31 - 1))
def test_composed_covariance_is_symmetric_psd(t, roll, pitch, yaw, p_reel, seed) -> None:
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(6, 6))
    b = rng.normal(size=(3, 3))
    odom = Pose3D(np.array(t), rpy_to_quat([roll, pitch, yaw]), a @ a.T * 1e-3)
    p, c = compose_position(odom, ReelMount(), p_reel, b @ b.T * 1e-3)
    assert np.all(np.isfinite(p))
    np.testing.assert_allclose(c, c.T, atol=1e-15)
    assert np.linalg.eigvalsh(c).min() > -1e-12


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-3, 3), st.floats(-3, 3)), min_size=2, max_size=30))
def test_mirrored_wheels_mirror_the_path(rates) -> None:
    """Swapping left and right wheel motions mirrors the pose about the x axis."""
    p = DiffDriveParams()
    a, b = WheelOdometry(p), WheelOdometry(p)
    al = ar = 0.0
    for i, (rl, rr) in enumerate(rates):
        al += 0.05 * rl
        ar += 0.05 * rr
        sa = a.update(0.05 * i, al, ar)
        sb = b.update(0.05 * i, ar, al)
    assert sa.status in (OdomStatus.OK, OdomStatus.INITIALIZED)
    assert math.isclose(sa.x, sb.x, abs_tol=1e-12) and math.isclose(sa.y, -sb.y, abs_tol=1e-12)
    assert math.isclose(sa.yaw, -sb.yaw, abs_tol=1e-12) or math.isclose(abs(sa.yaw), math.pi, abs_tol=1e-9)
    assert np.linalg.eigvalsh(sa.covariance).min() > -1e-12


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.one_of(st.floats(), st.integers(-10, 10)),
                          st.one_of(st.floats(), st.just(float("nan"))), st.floats()), max_size=20))
def test_odometry_never_crashes_on_garbage(readings) -> None:
    odo = WheelOdometry()
    for t, l, r in readings:
        s = odo.update(t, l, r)
        assert math.isfinite(s.x) and math.isfinite(s.y) and math.isfinite(s.yaw)
        assert np.all(np.isfinite(s.covariance)) and math.isfinite(s.v) and math.isfinite(s.w)
