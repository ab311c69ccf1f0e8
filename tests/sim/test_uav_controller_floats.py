"""The controller's plain-float arithmetic against the numpy version it replaced (kept here as the
reference): the same thrusts and memory on random states, set points, gains and the fallbacks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marsupial_sim.config import ControllerGains
from marsupial_sim.geometry import quat_to_matrix
from marsupial_sim.uav_controller import (ControllerMemory, QuadrotorParams, UavState, compute_rotor_thrusts,
                                          mixer_matrix)


def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def reference_rotor_thrusts(state, target_position, target_velocity, target_yaw, memory, gains, params, dt):
    """The numpy implementation before the plain-float one (2026-12-22), unchanged."""
    m, g = params.mass_kg, params.gravity_m_s2
    inputs = (state.position, state.velocity, state.quaternion, state.angular_velocity_body,
              target_position, target_velocity)
    if not all(np.all(np.isfinite(v)) for v in inputs) or not math.isfinite(target_yaw):
        hover = np.full(4, min(m * g / 4.0, params.max_rotor_thrust_n))
        return hover, memory
    kp, kd, ki = (np.asarray(v, dtype=float) for v in (gains.pos_kp, gains.pos_kd, gains.pos_ki))
    err = np.asarray(target_position, float) - state.position
    clip = gains.integral_error_clip_m
    integral = memory.integral + np.where(np.abs(err) < clip, err, 0.0) * dt   # conditional integration
    # anti-windup: clamp the integral's contribution
    lim = gains.integral_limit_m_s2
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = np.where(ki > 0, lim / np.maximum(ki, 1e-12), 0.0)
    integral = np.clip(integral, -bound, bound)
    approach = np.where(kd > 0, kp / np.maximum(kd, 1e-12), 0.0) * err
    speed = float(np.linalg.norm(approach))
    if speed > gains.max_speed_m_s:
        approach *= gains.max_speed_m_s / speed
    v_cmd = np.asarray(target_velocity, float) + approach
    acc = kd * (v_cmd - state.velocity) + ki * integral
    horiz = acc[:2]
    hn = float(np.linalg.norm(horiz))
    if hn > gains.max_accel_m_s2:
        acc[:2] = horiz * (gains.max_accel_m_s2 / hn)
    acc[2] = max(acc[2] + g, 0.2 * g)
    # tilt limit
    tilt_max = math.tan(gains.max_tilt_rad)
    hn = float(np.linalg.norm(acc[:2]))
    if hn > tilt_max * acc[2]:
        acc[:2] *= tilt_max * acc[2] / hn
    force = m * acc
    rot = quat_to_matrix(state.quaternion)
    z_body = rot[:, 2]
    collective = float(force @ z_body)
    z_des = force / np.linalg.norm(force)
    x_c = np.array([math.cos(target_yaw), math.sin(target_yaw), 0.0])
    y_des = _cross(z_des, x_c)
    y_des /= np.linalg.norm(y_des)
    x_des = _cross(y_des, z_des)
    rot_des = np.column_stack([x_des, y_des, z_des])
    e_mat = 0.5 * (rot_des.T @ rot - rot.T @ rot_des)
    e_rot = np.array([e_mat[2, 1], e_mat[0, 2], e_mat[1, 0]])
    w = np.asarray(state.angular_velocity_body, float)
    inertia = np.asarray(params.inertia_diag, float)
    k_att = np.array([gains.att_kp, gains.att_kp, gains.yaw_kp])
    k_rate = np.array([gains.att_kd, gains.att_kd, gains.yaw_kd])
    torque = inertia * (-k_att * e_rot - k_rate * w) + _cross(w, inertia * w)
    mix = mixer_matrix(float(params.arm_length_m), float(params.yaw_moment_coeff_m))
    wrench = np.array([max(collective, 0.0), *torque])
    thrusts = np.linalg.solve(mix, wrench)
    thrusts = np.clip(thrusts, 0.0, params.max_rotor_thrust_n)
    return thrusts, ControllerMemory(integral=integral)


PARAMS = QuadrotorParams(mass_kg=0.61, inertia_diag=(0.0042, 0.0042, 0.0078), arm_length_m=0.15,
                         yaw_moment_coeff_m=0.016, max_rotor_thrust_n=4.0)


def _random_case(rng):
    q = rng.normal(size=4) * np.array([0.2, 0.2, 1.0, 1.0])
    q /= np.linalg.norm(q)
    state = UavState(rng.uniform(-3, 3, 3), rng.normal(0, 1.0, 3), q, rng.normal(0, 2.0, 3))
    target = state.position + rng.normal(0, rng.choice([0.05, 0.5, 5.0]), 3)
    memory = ControllerMemory(integral=rng.normal(0, 0.5, 3))
    return state, target, rng.normal(0, 0.5, 3), float(rng.uniform(-math.pi, math.pi)), memory


@pytest.mark.parametrize("gains", [ControllerGains(),
                                   ControllerGains(pos_kp=5.0, pos_kd=(4.0, 0.0, 5.0), pos_ki=(0.0, 2.0, 3.0),
                                                   max_speed_m_s=0.5, max_accel_m_s2=2.0,
                                                   max_tilt_rad=math.radians(15.0))])
def test_plain_floats_equal_the_numpy_reference(gains) -> None:
    rng = np.random.default_rng(7)
    worst_f = worst_i = 0.0
    for _ in range(3000):
        state, target, tvel, yaw, memory = _random_case(rng)
        f, mem = compute_rotor_thrusts(state, target, tvel, yaw, memory, gains, PARAMS, 1 / 60)
        f_ref, mem_ref = reference_rotor_thrusts(state, target, tvel, yaw, memory, gains, PARAMS, 1 / 60)
        assert f.shape == (4,) and mem.integral.shape == (3,)
        worst_f = max(worst_f, float(np.abs(f - f_ref).max()))
        worst_i = max(worst_i, float(np.abs(mem.integral - mem_ref.integral).max()))
    assert worst_f < 1e-9 and worst_i < 1e-12


def test_fallbacks_equal_the_reference() -> None:
    good = UavState(np.zeros(3), np.zeros(3), np.array([0, 0, 0, 1.0]), np.zeros(3))
    memory = ControllerMemory(integral=np.zeros(3))
    for bad_state, target, yaw in ((UavState(np.array([np.nan, 0, 1]), good.velocity, good.quaternion, good.angular_velocity_body),
                                    np.ones(3), 0.0),
                                   (good, np.array([0, np.inf, 1.0]), 0.0), (good, np.ones(3), math.nan)):
        f, mem = compute_rotor_thrusts(bad_state, target, np.zeros(3), yaw, memory, ControllerGains(), PARAMS, 1 / 60)
        f_ref, _ = reference_rotor_thrusts(bad_state, target, np.zeros(3), yaw, memory, ControllerGains(), PARAMS,
                                           1 / 60)
        assert np.array_equal(f, f_ref) and mem is memory
