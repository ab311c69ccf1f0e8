"""The quadrotor holds a hover point with the tether attached, and leans against its pull."""

from __future__ import annotations

import math

import numpy as np

from marsupial_sim import MarsupialSim, SimConfig
from marsupial_sim.geometry import quat_to_matrix


def test_hover_within_5_cm_in_still_air(client):
    sim = MarsupialSim(client, SimConfig())
    target = sim.uav_setpoint
    sim.run_for(2.0)
    worst = 0.0
    for _ in range(int(4.0 / sim.control_period)):
        sim.step()
        gt = sim.ground_truth()
        worst = max(worst, float(np.linalg.norm(np.array(gt.uav_position) - target)))
    assert worst < 0.05, worst
    gt = sim.ground_truth()
    assert gt.tension_uav > 0.02          # the tether hangs on the UAV
    assert abs(gt.tether_length - sim.reel_length) < 1e-3


def test_uav_leans_against_a_taut_tether(client):
    sim = MarsupialSim(client, SimConfig())
    sim.set_reel_tension_cmd(1.5)
    sim.run_for(8.0)
    gt = sim.ground_truth()
    frame = sim.read_sensors()
    n = quat_to_matrix(np.array(frame.imu_orientation))[:, 2]   # thrust axis in the reel frame
    lean = math.degrees(math.asin(n[2]))
    # UAV is ahead of the reel (+x): the thrust axis must tilt away from the reel, and
    # the tilt must be what holding ~1.5 N of horizontal-ish pull takes (several degrees)
    assert n[0] > 0.05, n
    assert 70.0 < lean < 88.0, lean
    assert np.linalg.norm(np.array(gt.uav_position) - sim.uav_setpoint) < 0.15
