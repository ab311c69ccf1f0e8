"""Wheel odometry: exact integration, covariance growth, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ugv_carrier.odometry import (DiffDriveParams, OdometryNoise, OdometryOptions, OdomStatus,
                                  WheelOdometry)

P = DiffDriveParams(wheel_radius=0.2, track_width=0.5)


def _drive(odo: WheelOdometry, rate_l: float, rate_r: float, duration: float, dt: float,
           t0: float = 0.0, a0: tuple[float, float] = (0.0, 0.0)):
    n = int(round(duration / dt))
    st = None
    for i in range(n + 1):
        t = t0 + i * dt
        st = odo.update(t, a0[0] + rate_l * i * dt, a0[1] + rate_r * i * dt)
    return st


def test_defaults_match_the_sim_husky_urdf() -> None:
    p = DiffDriveParams()
    assert p.wheel_radius == pytest.approx(0.17775)
    assert p.track_width == pytest.approx(2 * 0.2854)


def test_straight_line_is_exact() -> None:
    odo = WheelOdometry(P)
    st = _drive(odo, 5.0, 5.0, 2.0, 0.1)       # 5 rad/s * 0.2 m = 1 m/s for 2 s
    assert st.status is OdomStatus.OK
    assert st.x == pytest.approx(2.0, abs=1e-12)
    assert st.y == pytest.approx(0.0, abs=1e-12)
    assert st.yaw == pytest.approx(0.0, abs=1e-12)
    assert st.v == pytest.approx(1.0)
    assert st.w == pytest.approx(0.0, abs=1e-12)
    assert st.distance == pytest.approx(2.0)


def test_circle_is_exact_with_coarse_steps() -> None:
    """A constant-curvature arc is integrated exactly even with huge steps (not Euler)."""
    # v = 1 m/s, w = 0.5 rad/s -> radius 2 m. Wheel speeds (v -+ w b/2)/r.
    v, w = 1.0, 0.5
    wl, wr = (v - w * 0.25) / 0.2, (v + w * 0.25) / 0.2
    for dt in (0.01, 0.5, 1.0):
        odo = WheelOdometry(P, options=OdometryOptions(max_wheel_rate=100.0))
        t_end = 2.0
        st = _drive(odo, wl, wr, t_end, dt)
        th = w * t_end
        assert st.x == pytest.approx(2.0 * math.sin(th), abs=1e-12)
        assert st.y == pytest.approx(2.0 * (1 - math.cos(th)), abs=1e-12)
        assert st.yaw == pytest.approx(th, abs=1e-12)
        assert st.w == pytest.approx(w)
    # full circle returns to the start
    odo = WheelOdometry(P, options=OdometryOptions(max_wheel_rate=100.0))
    st = _drive(odo, wl, wr, 2 * math.pi / w, 2 * math.pi / w / 7)
    assert (st.x, st.y) == pytest.approx((0.0, 0.0), abs=1e-12)
    assert st.yaw == pytest.approx(0.0, abs=1e-9) or abs(abs(st.yaw) - 2 * math.pi) < 1e-9


def test_spin_in_place() -> None:
    odo = WheelOdometry(P)
    # right forward, left backward: w = r (wr - wl) / b = 0.2 * 2 / 0.5 = 0.8 rad/s
    st = _drive(odo, -1.0, 1.0, 1.0, 0.05)
    assert (st.x, st.y) == pytest.approx((0.0, 0.0), abs=1e-12)
    assert st.yaw == pytest.approx(0.8)
    assert st.v == pytest.approx(0.0, abs=1e-12)
    assert st.w == pytest.approx(0.8)
    # heading uncertainty grows although the position does not move
    assert st.covariance[2, 2] > 0
    assert st.distance == pytest.approx(0.0, abs=1e-12)


def test_initial_pose_and_reverse() -> None:
    odo = WheelOdometry(P, x0=1.0, y0=2.0, yaw0=math.pi / 2)
    st = _drive(odo, -5.0, -5.0, 1.0, 0.1)     # 1 m backwards while facing +y
    assert (st.x, st.y) == pytest.approx((1.0, 1.0), abs=1e-12)
    assert st.v == pytest.approx(-1.0)


def test_covariance_grows_with_distance_and_matches_noise_model() -> None:
    noise = OdometryNoise(k_left=1e-3, k_right=1e-3)
    odo = WheelOdometry(P, noise)
    st1 = _drive(odo, 5.0, 5.0, 1.0, 0.01)
    c1 = st1.covariance.copy()
    st2 = _drive(odo, 5.0, 5.0, 1.0, 0.01, t0=1.01, a0=(5.05, 5.05))
    c2 = st2.covariance
    assert np.all(np.linalg.eigvalsh(c1) >= -1e-15)
    assert c2[0, 0] > c1[0, 0] and c2[1, 1] > c1[1, 1] and c2[2, 2] > c1[2, 2]
    # Straight line of length d: var(x) = k d / 2 (two wheels averaged), var(yaw) = 2 k d / b^2
    d = st1.distance
    assert c1[0, 0] == pytest.approx(1e-3 * d / 2, rel=1e-9)
    assert c1[2, 2] == pytest.approx(2 * 1e-3 * d / 0.25, rel=1e-9)
    # lateral variance grows ~ d^3 (heading error times lever): grows faster than linearly
    assert c2[1, 1] / c1[1, 1] > 4.0


def test_covariance_monte_carlo() -> None:
    """The first-order covariance matches sampled wheel noise on a curved path."""
    noise = OdometryNoise(k_left=2e-4, k_right=3e-4)
    rng = np.random.default_rng(7)
    dt, n_steps = 0.1, 40
    wl, wr = 3.0, 5.0
    ref = WheelOdometry(P, noise, OdometryOptions(max_wheel_rate=100))
    for i in range(n_steps + 1):
        st = ref.update(i * dt, wl * i * dt, wr * i * dt)
    n_mc = 3000
    finals = np.empty((n_mc, 3))
    dl, dr = P.wheel_radius * wl * dt, P.wheel_radius * wr * dt
    for m in range(n_mc):
        odo = WheelOdometry(P, noise, OdometryOptions(max_wheel_rate=100))
        al = ar = 0.0
        odo.update(0.0, 0.0, 0.0)
        nl = rng.normal(0, math.sqrt(noise.k_left * dl), n_steps) / P.wheel_radius
        nr = rng.normal(0, math.sqrt(noise.k_right * dr), n_steps) / P.wheel_radius
        for i in range(n_steps):
            al += wl * dt + nl[i]
            ar += wr * dt + nr[i]
            s = odo.update((i + 1) * dt, al, ar)
        # yaw about pi here: compare the wrapped difference to the reference
        finals[m] = (s.x, s.y, (s.yaw - st.yaw + math.pi) % (2 * math.pi) - math.pi)
    emp = np.cov(finals.T)
    std = np.sqrt(np.diag(st.covariance))
    np.testing.assert_allclose(emp / np.outer(std, std), st.covariance / np.outer(std, std), atol=0.08)


def test_bad_input_never_crashes() -> None:
    odo = WheelOdometry(P)
    assert odo.state().status is OdomStatus.NO_DATA
    assert odo.update(float("nan"), 0, 0).status is OdomStatus.NON_FINITE_INPUT
    assert odo.update(0.0, 0.0, 0.0).status is OdomStatus.INITIALIZED
    st = odo.update(0.1, 0.5, 0.5)
    assert st.status is OdomStatus.OK
    x = st.x
    assert odo.update(0.2, float("inf"), 0.6).status is OdomStatus.NON_FINITE_INPUT
    assert odo.update(0.2, "abc", 0.6).status is OdomStatus.NON_FINITE_INPUT  # type: ignore[arg-type]
    # duplicate stamp: ignored, counted with the next reading
    assert odo.update(0.1, 0.7, 0.7).status is OdomStatus.DUPLICATE_STAMP
    st = odo.update(0.2, 1.0, 1.0)
    assert st.status is OdomStatus.OK and st.x == pytest.approx(x + 0.5 * 0.2)
    x = st.x
    # huge jump (encoder reset): rejected, re-based, pose kept
    st = odo.update(0.3, 1000.0, -500.0)
    assert st.status is OdomStatus.JUMP_REJECTED and st.x == x and not st.valid
    st = odo.update(0.4, 1000.5, -499.5)
    assert st.status is OdomStatus.OK and st.x == pytest.approx(x + 0.1)
    x = st.x
    # time backwards (sim restart): re-based, pose kept
    st = odo.update(0.0, 0.0, 0.0)
    assert st.status is OdomStatus.TIME_BACKWARDS and st.x == x
    st = odo.update(0.1, 0.5, 0.5)
    assert st.status is OdomStatus.OK and st.x == pytest.approx(x + 0.1)
    assert st.rejected == 5
    assert np.all(np.isfinite(st.covariance))


def test_invalid_parameters_raise() -> None:
    with pytest.raises(ValueError, match="wheel_radius"):
        DiffDriveParams(wheel_radius=0.0)
    with pytest.raises(ValueError, match="track_width"):
        DiffDriveParams(track_width=float("nan"))
    with pytest.raises(ValueError, match="k_left"):
        OdometryNoise(k_left=-1.0)
    with pytest.raises(ValueError, match="yaw0"):
        WheelOdometry(yaw0=float("nan"))


def test_to_pose3d_layout() -> None:
    odo = WheelOdometry(P, OdometryNoise(sigma_z=0.01, sigma_roll_pitch=0.02))
    st = _drive(odo, 3.0, 5.0, 1.0, 0.1)
    pose = st.to_pose3d()
    assert pose.position.tolist() == pytest.approx([st.x, st.y, 0.0])
    assert pose.rpy[2] == pytest.approx(st.yaw)
    c = pose.covariance
    assert c[0, 0] == st.covariance[0, 0] and c[0, 5] == st.covariance[0, 2] and c[5, 5] == st.covariance[2, 2]
    assert c[2, 2] == pytest.approx(1e-4) and c[3, 3] == pytest.approx(4e-4) and c[4, 4] == pytest.approx(4e-4)
    assert len(pose.covariance_flat()) == 36
    tw = st.twist_covariance_6x6()
    assert tw[0, 0] == st.twist_covariance[0, 0] and tw[5, 5] == st.twist_covariance[1, 1]


def test_absurd_increments_over_absurd_gaps_do_not_overflow() -> None:
    odo = WheelOdometry(P)
    odo.update(0.0, 0.0, 0.0)
    for k in range(1, 6):
        st = odo.update(1e300 * k, 1e300 * k, -1e300 * k)
        assert np.all(np.isfinite(st.covariance)) and math.isfinite(st.x) and math.isfinite(st.yaw)
    st = odo.update(1e307, 1e308, 1e308)
    assert math.isfinite(st.x) and np.all(np.isfinite(st.covariance))
