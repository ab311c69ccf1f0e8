"""Cascaded position -> attitude controller of the quadrotor: a pure function of state.

The controller never touches the physics: the sim reads the UAV state, calls
:func:`compute_rotor_thrusts` at the control rate and applies the returned rotor thrusts at the
rotors on every physics sub-step (the gym-pybullet-drones split).

Outer loop (position): commanded acceleration
``a = kd (v_c - v) + ki integral(p* - p) + g z`` with ``v_c = v* + clip(kp/kd (p* - p), max_speed)``,
i.e. ``kp (p* - p) + kd (v* - v) + ...`` near the set point and a speed-limited approach far from
it; the thrust vector ``m a`` gives the
desired body z axis (tilt clamped) and the collective thrust. The integral term is what lets the
UAV lean against the steady pull of the tether. Inner loop (attitude): geometric SO(3) error
``e_R = 1/2 vee(Rd^T R - R^T Rd)``, torque ``J (-att_kp e_R - att_kd w) + w x J w``. A mixer turns
collective thrust and body torques into four rotor thrusts (X configuration).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from marsupial_sim.config import ControllerGains
from marsupial_sim.geometry import quat_to_matrix


@dataclass(frozen=True)
class UavState:
    """Rigid-body state of the UAV.

    Attributes:
        position: centre of mass in ``map`` [m] (3,).
        velocity: linear velocity in ``map`` [m/s] (3,).
        quaternion: orientation body -> map, (x, y, z, w).
        angular_velocity_body: body rates in the body frame [rad/s] (3,).
    """

    position: np.ndarray
    velocity: np.ndarray
    quaternion: np.ndarray
    angular_velocity_body: np.ndarray


@dataclass(frozen=True)
class QuadrotorParams:
    """Physical figures the controller needs.

    Attributes:
        mass_kg: mass [kg]; inertia_diag: body inertia diagonal [kg m^2] (3,);
        arm_length_m: centre-to-rotor distance [m]; yaw_moment_coeff_m: reaction torque per
        newton of thrust [m]; max_rotor_thrust_n: per-rotor limit [N]; gravity_m_s2 [m/s^2].
    """

    mass_kg: float
    inertia_diag: tuple[float, float, float]
    arm_length_m: float
    yaw_moment_coeff_m: float
    max_rotor_thrust_n: float
    gravity_m_s2: float = 9.81


@dataclass(frozen=True)
class ControllerMemory:
    """State the controller carries between calls: position error integral [m s] (3,)."""

    integral: np.ndarray


def initial_memory() -> ControllerMemory:
    """Zero integral."""
    return ControllerMemory(integral=np.zeros(3))


def rotor_positions_body(arm_length_m: float) -> np.ndarray:
    """Rotor centres in the body frame [m], shape (4, 3): front-left, rear-left, rear-right,
    front-right (X configuration)."""
    d = arm_length_m / math.sqrt(2.0)
    return np.array([[d, d, 0.0], [-d, d, 0.0], [-d, -d, 0.0], [d, -d, 0.0]])


#: Spin direction of each rotor (+1 counter-clockwise seen from above: reaction torque -z).
ROTOR_SPIN = np.array([1.0, -1.0, 1.0, -1.0])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors: the same arithmetic as ``np.cross``, without its
    general-shape overhead (the controller runs once per team per control period)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


@lru_cache(maxsize=16)
def _mixer_cached(arm_length_m: float, yaw_moment_coeff_m: float) -> np.ndarray:
    mix = mixer_matrix(arm_length_m, yaw_moment_coeff_m)
    mix.setflags(write=False)
    return mix


def mixer_matrix(arm_length_m: float, yaw_moment_coeff_m: float) -> np.ndarray:
    """Matrix A with ``[T, tau_x, tau_y, tau_z] = A @ f`` for rotor thrusts ``f`` [N]."""
    r = rotor_positions_body(arm_length_m)
    return np.vstack([
        np.ones(4),
        r[:, 1],
        -r[:, 0],
        -ROTOR_SPIN * yaw_moment_coeff_m,
    ])


def compute_rotor_thrusts(state: UavState, target_position: np.ndarray, target_velocity: np.ndarray,
                          target_yaw: float, memory: ControllerMemory, gains: ControllerGains,
                          params: QuadrotorParams, dt: float) -> tuple[np.ndarray, ControllerMemory]:
    """One control update.

    Args:
        state: current UAV state.
        target_position: position set point in ``map`` [m] (3,).
        target_velocity: velocity set point (feed-forward) in ``map`` [m/s] (3,).
        target_yaw: heading set point [rad].
        memory: integral state from the previous call.
        gains: controller gains.
        params: quadrotor figures.
        dt: control period [s].

    Returns:
        rotor thrusts [N] (4,), each in ``[0, max_rotor_thrust_n]``, and the new memory.
        A non-finite state or set point returns equal thrusts that carry the weight, with the
        memory unchanged (a safe fallback, not a controller output).
    """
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
    mix = _mixer_cached(float(params.arm_length_m), float(params.yaw_moment_coeff_m))
    wrench = np.array([max(collective, 0.0), *torque])
    thrusts = np.linalg.solve(mix, wrench)
    thrusts = np.clip(thrusts, 0.0, params.max_rotor_thrust_n)
    return thrusts, ControllerMemory(integral=integral)
