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


@lru_cache(maxsize=16)
def _mixer_inverse_cached(arm_length_m: float, yaw_moment_coeff_m: float) -> tuple[tuple[float, ...], ...]:
    """Rows of the mixer's inverse: rotor thrusts from ``[T, tau_x, tau_y, tau_z]``."""
    return tuple(tuple(row) for row in np.linalg.inv(mixer_matrix(arm_length_m, yaw_moment_coeff_m)).tolist())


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

    The arithmetic is in plain floats, one axis at a time (it runs once per team per control
    period; numpy's per-call overhead on 3-vectors was most of its 140 us). The same formulas
    as the module docstring's; ``tests/sim/test_uav_controller.py`` keeps the numpy version and
    compares them.
    """
    m, g = params.mass_kg, params.gravity_m_s2
    pos, vel, w = _vec3(state.position), _vec3(state.velocity), _vec3(state.angular_velocity_body)
    qx, qy, qz, qw = (float(v) for v in state.quaternion)
    tp, tv = _vec3(target_position), _vec3(target_velocity)
    if not (all(math.isfinite(v) for v in (*pos, *vel, *w, qx, qy, qz, qw, *tp, *tv))
            and math.isfinite(target_yaw)):
        hover = np.full(4, min(m * g / 4.0, params.max_rotor_thrust_n))
        return hover, memory
    kp, kd, ki = _gain3(gains.pos_kp), _gain3(gains.pos_kd), _gain3(gains.pos_ki)
    clip, lim, dt = gains.integral_error_clip_m, gains.integral_limit_m_s2, float(dt)
    integral, approach = [], []
    for i, prev in enumerate(_vec3(memory.integral)):
        e = tp[i] - pos[i]
        acc_i = prev + (e if abs(e) < clip else 0.0) * dt          # conditional integration
        bound = lim / max(ki[i], 1e-12) if ki[i] > 0 else 0.0         # anti-windup clamp
        integral.append(min(max(acc_i, -bound), bound))
        approach.append((kp[i] / max(kd[i], 1e-12) if kd[i] > 0 else 0.0) * e)
    speed = math.sqrt(approach[0] ** 2 + approach[1] ** 2 + approach[2] ** 2)
    if speed > gains.max_speed_m_s:
        f = gains.max_speed_m_s / speed
        approach = [a * f for a in approach]
    ax, ay, az = (kd[i] * (tv[i] + approach[i] - vel[i]) + ki[i] * integral[i] for i in range(3))
    hn = math.sqrt(ax * ax + ay * ay)
    if hn > gains.max_accel_m_s2:
        f = gains.max_accel_m_s2 / hn
        ax, ay = ax * f, ay * f
    az = max(az + g, 0.2 * g)
    tilt_max = math.tan(gains.max_tilt_rad)                           # tilt limit
    hn = math.sqrt(ax * ax + ay * ay)
    if hn > tilt_max * az:
        f = tilt_max * az / hn
        ax, ay = ax * f, ay * f
    fx, fy, fz = m * ax, m * ay, m * az
    # R's columns r0, r1, r2 (body axes in map); the desired axes d0, d1, d2
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = quat_to_matrix((qx, qy, qz, qw)).tolist()
    collective = fx * r02 + fy * r12 + fz * r22
    fn = math.sqrt(fx * fx + fy * fy + fz * fz)
    d2 = (fx / fn, fy / fn, fz / fn)
    xc = (math.cos(target_yaw), math.sin(target_yaw), 0.0)
    d1 = _cross3(d2, xc)
    n1 = math.sqrt(d1[0] ** 2 + d1[1] ** 2 + d1[2] ** 2)
    d1 = (d1[0] / n1, d1[1] / n1, d1[2] / n1)
    d0 = _cross3(d1, d2)
    r0, r1, r2 = (r00, r10, r20), (r01, r11, r21), (r02, r12, r22)
    # e_R = 1/2 vee(Rd^T R - R^T Rd): (Rd^T R)_ij = d_i . r_j
    e = (0.5 * (_dot3(d2, r1) - _dot3(r2, d1)), 0.5 * (_dot3(d0, r2) - _dot3(r0, d2)),
         0.5 * (_dot3(d1, r0) - _dot3(r1, d0)))
    inertia = _vec3(params.inertia_diag)
    k_att = (gains.att_kp, gains.att_kp, gains.yaw_kp)
    k_rate = (gains.att_kd, gains.att_kd, gains.yaw_kd)
    jw = (inertia[0] * w[0], inertia[1] * w[1], inertia[2] * w[2])
    gyro = _cross3(w, jw)
    torque = [inertia[i] * (-k_att[i] * e[i] - k_rate[i] * w[i]) + gyro[i] for i in range(3)]
    inv = _mixer_inverse_cached(float(params.arm_length_m), float(params.yaw_moment_coeff_m))
    wrench = (max(collective, 0.0), *torque)
    top = params.max_rotor_thrust_n
    thrusts = [min(max(row[0] * wrench[0] + row[1] * wrench[1] + row[2] * wrench[2] + row[3] * wrench[3], 0.0),
                   top) for row in inv]
    return np.array(thrusts), ControllerMemory(integral=np.array(integral))


def _vec3(v) -> tuple[float, float, float]:
    a, b, c = (float(x) for x in v)
    return a, b, c


def _gain3(v) -> tuple[float, float, float]:
    """A per-axis gain: a 3-sequence, or one number for every axis."""
    if isinstance(v, (int, float)):
        return float(v), float(v), float(v)
    return _vec3(v)


def _dot3(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross3(a, b) -> tuple[float, float, float]:
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]
