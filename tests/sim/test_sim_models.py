"""The sim's pure models, without PyBullet: the reel's winch, the gusts and the sensors."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from marsupial_sim.config import GustConfig, ReelConfig, SensorNoise, TetherConfig, UavConfig
from marsupial_sim.gust_model import drag_force, turbulence_step
from marsupial_sim.reel_model import filter_tension, reel_length_step
from marsupial_sim.sensor_model import noisy_readings


def test_reel_length_mode_speed_limit_and_tension_mode_direction():
    reel, tether = ReelConfig(), TetherConfig()
    dt = 0.01
    # length mode: toward the command, no faster than max_speed
    new = reel_length_step(2.0, dt, "length", 3.0, 0.0, 0.0, reel, tether)
    assert new == pytest.approx(2.0 + reel.max_speed_m_s * dt)
    assert reel_length_step(2.0, dt, "length", 2.0 + 1e-6, 0.0, 0.0, reel, tether) == pytest.approx(2.0 + 1e-6)
    # tension mode: more pull than commanded pays out, less reels in
    assert reel_length_step(2.0, dt, "tension", 0.0, 1.0, 0.5, reel, tether) > 2.0
    assert reel_length_step(2.0, dt, "tension", 0.0, 0.2, 0.5, reel, tether) < 2.0
    # never past the tether's limits
    assert reel_length_step(tether.max_length_m, 1.0, "length", 1e3, 0.0, 0.0, reel, tether) == tether.max_length_m
    # the load cell's filter moves toward the truth by dt / (tau + dt)
    f = filter_tension(0.0, 1.0, 0.1, replace(reel, tension_filter_tau_s=0.9))
    assert f == pytest.approx(0.1)


def test_turbulence_is_stationary_and_drag_opposes_the_relative_wind():
    g = replace(GustConfig(), turbulence_std_m_s=0.5, turbulence_time_constant_s=0.5)
    rng = np.random.default_rng(3)
    x = np.zeros(3)
    xs = []
    for _ in range(40000):
        x = turbulence_step(x, 0.02, g, rng)
        xs.append(x)
    assert np.std(np.array(xs)[2000:], axis=0) == pytest.approx([0.5] * 3, rel=0.08)
    d = drag_force(np.array([2.0, 0.0, 0.0]), np.zeros(3), g, UavConfig())
    assert d[0] > 0 and d[1] == 0 and d[2] == 0
    assert np.allclose(drag_force(np.ones(3), np.ones(3), g, UavConfig()), 0.0)


def test_sensors_without_noise_read_the_truth_and_quantise():
    quiet = SensorNoise(reel_encoder_noise_m=0.0, reel_encoder_resolution_m=0.0, angle_noise_rad=0.0,
                        elevation_bias_rad=0.0, azimuth_bias_rad=0.0, tension_noise_n=0.0,
                        imu_attitude_noise_rad=0.0, gyro_noise_rad_s=0.0, wheel_angle_noise_rad=0.0,
                        wheel_ticks_per_rev=0)
    rng = np.random.default_rng(0)
    yaw = 0.3
    reel = (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
    length, el, az, t, q, gyro, wheels = noisy_readings(rng, quiet, 2.5, 0.6, -3.5, 0.4, reel, reel,
                                                        np.array([0.0, 0.0, 0.2]), np.array([1.0, 2.0]))
    assert (length, el, t) == (2.5, 0.6, 0.4)
    assert az == pytest.approx(-3.5 + 2 * math.pi)        # wrapped into [-pi, pi)
    np.testing.assert_allclose(np.abs(q), [0, 0, 0, 1], atol=1e-12)   # UAV aligned with the reel
    np.testing.assert_allclose(gyro, [0.0, 0.0, 0.2], atol=1e-12)
    np.testing.assert_allclose(wheels, [1.0, 2.0])
    ticks = replace(quiet, reel_encoder_resolution_m=0.01, wheel_ticks_per_rev=100)
    length, *_, wheels = noisy_readings(rng, ticks, 2.5049, 0.6, 0.0, 0.4, reel, reel, np.zeros(3),
                                        np.array([0.031, 0.0]))
    assert length == pytest.approx(2.5) and wheels[0] == pytest.approx(2 * math.pi / 100 * round(0.031 / (2 * math.pi / 100)))
