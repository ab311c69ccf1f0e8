"""The controller is a pure function of state (no physics)."""

from __future__ import annotations

import numpy as np

from marsupial_sim.config import ControllerGains
from marsupial_sim.uav_controller import (QuadrotorParams, UavState, compute_rotor_thrusts,
                                          initial_memory, mixer_matrix)

PARAMS = QuadrotorParams(mass_kg=0.61, inertia_diag=(0.0042, 0.0042, 0.0078), arm_length_m=0.15,
                         yaw_moment_coeff_m=0.016, max_rotor_thrust_n=4.0)


def _state(pos=(0, 0, 1), vel=(0, 0, 0), q=(0, 0, 0, 1), w=(0, 0, 0)):
    return UavState(np.array(pos, float), np.array(vel, float), np.array(q, float), np.array(w, float))


def test_hover_at_set_point_gives_equal_thrusts_carrying_the_weight():
    f, mem = compute_rotor_thrusts(_state(), np.array([0, 0, 1.0]), np.zeros(3), 0.0, initial_memory(),
                                   ControllerGains(), PARAMS, 1 / 60)
    assert np.allclose(f, f[0])
    assert f.sum() == np.float64(f.sum())
    assert abs(f.sum() - 0.61 * 9.81) < 1e-9
    assert np.allclose(mem.integral, 0.0)


def test_position_error_tilts_the_thrust_toward_the_target():
    f, _ = compute_rotor_thrusts(_state(), np.array([1.0, 0, 1.0]), np.zeros(3), 0.0, initial_memory(),
                                 ControllerGains(), PARAMS, 1 / 60)
    wrench = mixer_matrix(0.15, 0.016) @ f
    # to accelerate toward +x the body must pitch nose-down: positive torque about +y
    assert wrench[2] > 0
    assert np.all((f >= 0) & (f <= 4.0))


def test_non_finite_state_returns_safe_hover_thrust_and_keeps_memory():
    mem = initial_memory()
    f, mem2 = compute_rotor_thrusts(_state(pos=(np.nan, 0, 1)), np.array([0, 0, 1.0]), np.zeros(3), 0.0,
                                    mem, ControllerGains(), PARAMS, 1 / 60)
    assert np.all(np.isfinite(f))
    assert abs(f.sum() - 0.61 * 9.81) < 1e-9
    assert mem2 is mem


def test_far_set_point_is_approached_at_limited_speed_without_winding_up():
    gains = ControllerGains()
    far, mem_far = compute_rotor_thrusts(_state(), np.array([10.0, 0, 1.0]), np.zeros(3), 0.0,
                                         initial_memory(), gains, PARAMS, 1 / 60)
    farther, _ = compute_rotor_thrusts(_state(), np.array([20.0, 0, 1.0]), np.zeros(3), 0.0,
                                       initial_memory(), gains, PARAMS, 1 / 60)
    assert np.allclose(far, farther)           # both saturated at max_speed_m_s
    assert np.allclose(mem_far.integral, 0.0)  # far from the set point: no integration
    # already flying toward it at the speed limit: no further push
    cruise, _ = compute_rotor_thrusts(_state(vel=(gains.max_speed_m_s, 0, 0)), np.array([10.0, 0, 1.0]),
                                      np.zeros(3), 0.0, initial_memory(), gains, PARAMS, 1 / 60)
    assert np.allclose(cruise, cruise[0], atol=1e-9)
