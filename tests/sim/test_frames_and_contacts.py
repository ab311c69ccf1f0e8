"""Frames the localizer relies on, the reel riding on the UGV, and tether-world contact."""

from __future__ import annotations

import math

import numpy as np

from marsupial_sim import MarsupialSim, SimConfig
from marsupial_sim.geometry import quat_conjugate, quat_multiply, quat_to_matrix


def test_angles_and_imu_are_in_the_reel_frame_of_a_turned_ugv(tmp_path, client):
    world = tmp_path / "turned.yaml"
    world.write_text("name: turned\nbounds: {min: [-3, -3, 0], max: [3, 3, 3]}\n"
                     "ugv_start: {x: 0.5, y: -0.5, yaw: 0.6}\n")
    cfg = SimConfig(world=str(world))
    cfg.uav.start_offset_reel_m = (1.2, 0.5, 1.0)
    sim = MarsupialSim(client, cfg)
    sim.set_reel_tension_cmd(1.5)                       # taut: the tangent is close to the chord
    sim.run_for(8.0)
    gt = sim.ground_truth()
    # reel frame = UGV base frame shifted by the mount (turned by the UGV's yaw)
    r_ugv = quat_to_matrix(np.array(gt.ugv_orientation))
    assert np.allclose(gt.reel_position, np.array(gt.ugv_position) + r_ugv @ np.array(cfg.reel.mount_xyz_m),
                       atol=0.005)
    rel = np.array(gt.uav_position_reel)
    chord_az = math.atan2(rel[1], rel[0])
    chord_el = math.atan2(rel[2], math.hypot(rel[0], rel[1]))
    assert abs(gt.tether_azimuth - chord_az) < math.radians(1.0)
    assert 0.0 < gt.tether_elevation - chord_el < math.radians(4.0)   # sag: end tangent above chord
    readings = [sim.read_sensors() for _ in range(200)]
    assert abs(np.mean([r.tether_azimuth for r in readings]) - gt.tether_azimuth) < 0.003
    assert abs(np.mean([r.tether_elevation for r in readings]) - gt.tether_elevation) < 0.003
    # IMU attitude is the UAV's attitude relative to the reel frame
    q_rel = quat_multiply(quat_conjugate(np.array(gt.reel_orientation)), np.array(gt.uav_orientation))
    q_imu = np.array(readings[0].imu_orientation)
    assert min(np.linalg.norm(q_imu - q_rel), np.linalg.norm(q_imu + q_rel)) < 0.02
    n = quat_to_matrix(q_imu)[:, 2]
    horizontal = n[:2] / np.linalg.norm(n[:2])
    assert horizontal @ (rel[:2] / np.linalg.norm(rel[:2])) > 0.9      # leans away from the reel


def test_slack_tether_lies_on_the_floor_not_through_it(client):
    cfg = SimConfig()
    cfg.tether.initial_length_m = 4.0
    sim = MarsupialSim(client, cfg)
    sim.run_for(5.0)
    pts = sim.tether_points()
    assert pts[:, 2].min() > -0.004                      # capsule radius 2 mm, contact slop
    assert pts[:, 2].min() < 0.01                        # it does reach the floor
    err = np.linalg.norm(np.array(sim.ground_truth().uav_position) - sim.uav_setpoint)
    assert err < 0.05
