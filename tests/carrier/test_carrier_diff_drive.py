"""cmd_vel -> wheel speeds: kinematics, limits, timeout, bad input."""

from __future__ import annotations

import math

import pytest

from ugv_carrier.diff_drive import (CommandStatus, DiffDriveController, DiffDriveLimits,
                                    twist_from_wheel_speeds, wheel_speeds_from_twist)
from ugv_carrier.odometry import DiffDriveParams

P = DiffDriveParams(wheel_radius=0.2, track_width=0.5)
FAST = DiffDriveLimits(max_linear_accel=1e6, max_angular_accel=1e6, max_wheel_speed=1e6)


def test_inverse_kinematics_round_trip() -> None:
    left, right = wheel_speeds_from_twist(1.0, 0.5, P)
    assert left == pytest.approx((1.0 - 0.125) / 0.2)
    assert right == pytest.approx((1.0 + 0.125) / 0.2)
    assert twist_from_wheel_speeds(left, right, P) == pytest.approx((1.0, 0.5))
    assert wheel_speeds_from_twist(0.0, 1.0, P) == pytest.approx((-1.25, 1.25))


def _run(ctrl: DiffDriveController, t0: float, t1: float, dt: float):
    out = []
    t = t0
    while t <= t1 + 1e-9:
        out.append((t, ctrl.step(t)))
        t += dt
    return out


def test_no_command_means_stop() -> None:
    ctrl = DiffDriveController(P)
    c = ctrl.step(0.0)
    assert c.status is CommandStatus.NO_COMMAND and c.left == 0.0 and c.right == 0.0


def test_speed_limits_clip() -> None:
    ctrl = DiffDriveController(P, FAST)
    ctrl.step(0.0)
    ctrl.set_command(0.0, 5.0, -9.0)
    c = ctrl.step(0.01)
    assert c.v == pytest.approx(1.0) and c.w == pytest.approx(-2.0) and c.limited


def test_acceleration_limit_ramps() -> None:
    lim = DiffDriveLimits(max_linear_accel=0.5, max_angular_accel=1.0, cmd_timeout=10.0)
    ctrl = DiffDriveController(P, lim)
    ctrl.step(0.0)
    ctrl.set_command(0.0, 1.0, 1.0)
    steps = _run(ctrl, 0.1, 3.0, 0.1)
    vs = [c.v for _, c in steps]
    ws = [c.w for _, c in steps]
    assert vs[0] == pytest.approx(0.05) and ws[0] == pytest.approx(0.1)
    assert all(b - a <= 0.05 + 1e-12 for a, b in zip(vs, vs[1:]))
    assert vs[-1] == pytest.approx(1.0) and ws[-1] == pytest.approx(1.0)
    assert steps[-1][1].status is CommandStatus.OK and not steps[-1][1].limited


def test_wheel_speed_limit_keeps_curvature() -> None:
    lim = DiffDriveLimits(max_linear_accel=1e6, max_angular_accel=1e6, max_wheel_speed=4.0)
    ctrl = DiffDriveController(P, lim)
    ctrl.step(0.0)
    ctrl.set_command(0.0, 1.0, 1.0)   # right wheel would be 6.25 rad/s
    c = ctrl.step(0.01)
    assert max(abs(c.left), abs(c.right)) == pytest.approx(4.0)
    assert c.w / c.v == pytest.approx(1.0)
    assert twist_from_wheel_speeds(c.left, c.right, P) == pytest.approx((c.v, c.w))


def test_timeout_stops_the_base() -> None:
    lim = DiffDriveLimits(max_linear_accel=2.0, max_angular_accel=1e6, cmd_timeout=0.5)
    ctrl = DiffDriveController(P, lim)
    ctrl.step(0.0)
    ctrl.set_command(0.0, 1.0, 0.0)
    steps = dict(_run(ctrl, 0.1, 2.0, 0.1))
    ok = [c for t, c in steps.items() if t <= 0.5 + 1e-9]
    stale = [(t, c) for t, c in steps.items() if t > 0.5 + 1e-9]
    assert all(c.status is CommandStatus.OK for c in ok)
    assert all(c.status is CommandStatus.STALE for _, c in stale)
    # 1 m/s ramps down at 2 m/s^2: stopped 0.5 s after the timeout, stays stopped
    assert all(c.v == 0.0 and c.left == 0.0 and c.right == 0.0 for t, c in stale if t >= 1.1)
    # a fresh command resumes
    ctrl.set_command(2.0, 0.5, 0.0)
    assert ctrl.step(2.1).status is CommandStatus.OK


def test_hard_stop_on_timeout() -> None:
    ctrl = DiffDriveController(P, DiffDriveLimits(cmd_timeout=0.2, hard_stop_on_timeout=True,
                                                  max_linear_accel=1e6))
    ctrl.step(0.0)
    ctrl.set_command(0.0, 1.0, 0.0)
    assert ctrl.step(0.1).v == pytest.approx(1.0)
    c = ctrl.step(0.3)
    assert c.status is CommandStatus.STALE and c.v == 0.0 and c.left == 0.0


def test_invalid_command_is_ignored_and_times_out() -> None:
    ctrl = DiffDriveController(P, DiffDriveLimits(cmd_timeout=0.5, max_linear_accel=1e6))
    ctrl.step(0.0)
    assert ctrl.set_command(0.0, 0.5, 0.0)
    assert not ctrl.set_command(0.1, float("nan"), 0.0)
    c = ctrl.step(0.2)
    assert c.status is CommandStatus.INVALID and c.v == pytest.approx(0.5)
    assert ctrl.step(0.7).status is CommandStatus.STALE
    assert not ctrl.set_command(0.8, "x", 0.0)  # type: ignore[arg-type]


def test_clock_reset_and_nan_time() -> None:
    ctrl = DiffDriveController(P, DiffDriveLimits(max_linear_accel=1e6))
    ctrl.step(10.0)
    ctrl.set_command(10.0, 0.5, 0.0)
    assert ctrl.step(10.1).v == pytest.approx(0.5)
    c = ctrl.step(0.0)   # sim restarted: command is from the old clock -> stale
    assert c.status is CommandStatus.STALE
    c = ctrl.step(float("nan"))
    assert math.isfinite(c.left) and math.isfinite(c.right)


def test_bad_limits_raise() -> None:
    with pytest.raises(ValueError, match="cmd_timeout"):
        DiffDriveLimits(cmd_timeout=0.0)
