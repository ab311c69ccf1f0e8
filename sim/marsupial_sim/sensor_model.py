"""What the sensors make of the truth (pure): noise, bias and quantisation of the reel encoder,
the tether angle sensor, the load cell, the IMU and the wheel encoders.

Draws from the sim's one seeded stream, in a fixed order, so a run is reproducible for its seed.
"""

from __future__ import annotations

import math

import numpy as np
from marsupial_core.transforms import (quat_conjugate, quat_from_rotvec, quat_multiply, quat_to_matrix,
                                       wrap_angle)

from marsupial_sim.config import SensorNoise


def noisy_readings(rng: np.random.Generator, n: SensorNoise, length_m: float, elevation_rad: float,
                   azimuth_rad: float, tension_n: float, reel_orn, uav_orn, uav_angvel_map,
                   wheel_angles_rad: np.ndarray):
    """Measured values from true ones.

    Args:
        rng: the sim's seeded generator.
        n: the noise figures.
        length_m, elevation_rad, azimuth_rad, tension_n: true paid-out length [m], tether angles in
            the reel frame [rad] and reel tension [N].
        reel_orn, uav_orn: reel and UAV orientations in ``map`` (x, y, z, w).
        uav_angvel_map: the UAV's angular velocity in ``map`` [rad/s] (3,).
        wheel_angles_rad: the wheels' encoder angles before noise (true angle x scale + slip) [rad].

    Returns:
        ``(length, elevation, azimuth, tension, q_reel_uav, gyro_body, wheels)``: the UAV attitude
        relative to the reel frame (x, y, z, w) and body rates [rad/s] as arrays, wheels (2,).
    """
    res = n.reel_encoder_resolution_m
    length = length_m + rng.normal(0.0, n.reel_encoder_noise_m)
    if res > 0:
        length = round(length / res) * res
    elev = float(np.clip(elevation_rad + n.elevation_bias_rad + rng.normal(0.0, n.angle_noise_rad),
                         -math.pi / 2, math.pi / 2))
    azim = wrap_angle(azimuth_rad + n.azimuth_bias_rad + rng.normal(0.0, n.angle_noise_rad))
    tension = tension_n + rng.normal(0.0, n.tension_noise_n)
    q_rel = quat_multiply(quat_conjugate(reel_orn), uav_orn)
    q_rel = quat_multiply(q_rel, quat_from_rotvec(rng.normal(0.0, n.imu_attitude_noise_rad, size=3)))
    q_rel /= np.linalg.norm(q_rel)
    gyro = quat_to_matrix(uav_orn).T @ uav_angvel_map + rng.normal(0.0, n.gyro_noise_rad_s, size=3)
    wheels = wheel_angles_rad + rng.normal(0.0, n.wheel_angle_noise_rad, size=2)
    if n.wheel_ticks_per_rev > 0:
        tick = 2.0 * math.pi / n.wheel_ticks_per_rev
        wheels = np.round(wheels / tick) * tick
    return float(length), elev, azim, float(tension), q_rel, gyro, wheels
