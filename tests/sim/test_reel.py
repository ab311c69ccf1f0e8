"""Reel length and tension modes track their commands; a 1 cm command shows in the encoder."""

from __future__ import annotations

import numpy as np

from marsupial_sim import MarsupialSim, SimConfig


def _mean_encoder(sim: MarsupialSim, samples: int = 30) -> float:
    values = []
    for _ in range(samples):
        sim.step()
        values.append(sim.read_sensors().tether_length)
    return float(np.mean(values))


def test_length_mode_tracks_a_1_cm_step(client):
    sim = MarsupialSim(client, SimConfig())
    sim.run_for(1.0)
    before = _mean_encoder(sim)
    start = sim.reel_length
    sim.set_reel_length_cmd(start + 0.01)
    sim.run_for(0.5)
    after = _mean_encoder(sim)
    assert abs((after - before) - 0.01) < 0.002, after - before
    assert abs(sim.ground_truth().tether_length - (start + 0.01)) <= 0.0011
    # a larger move is rate limited, then reached
    sim.set_reel_length_cmd(start + 0.5)
    sim.run_for(0.5)
    assert sim.reel_length < start + 0.5 - 0.2           # 0.5 m/s limit
    sim.run_for(1.5)
    assert abs(sim.reel_length - (start + 0.5)) < 1e-9
    assert abs(sim.ground_truth().tether_length - (start + 0.5)) <= 0.0011
    # limits are enforced
    sim.set_reel_length_cmd(1e6)
    assert sim._length_cmd == sim.config.tether.max_length_m  # noqa: SLF001


def test_tension_mode_holds_its_set_point(client):
    sim = MarsupialSim(client, SimConfig())
    sim.run_for(1.0)
    sim.set_reel_tension_cmd(1.2)
    assert sim.reel_mode == "tension"
    sim.run_for(6.0)
    tensions = []
    for _ in range(120):
        sim.step()
        tensions.append(sim.ground_truth().tension_reel)
    assert abs(float(np.mean(tensions)) - 1.2) < 0.15, np.mean(tensions)
    # the chain is really pulled: reel length settled near the reel-to-UAV distance
    gt = sim.ground_truth()
    chord = np.linalg.norm(np.array(gt.uav_position_reel))
    assert sim.reel_length - chord < 0.05
    # sensor reading agrees with the truth within its noise
    readings = [sim.read_sensors().tension for _ in range(50)]
    assert abs(float(np.mean(readings)) - sim.ground_truth().tension_reel) < 0.05


def test_non_finite_commands_are_ignored(client):
    sim = MarsupialSim(client, SimConfig())
    length = sim.reel_length
    target = sim.uav_setpoint
    sim.set_reel_length_cmd(float("nan"))
    sim.set_uav_setpoint([float("nan"), 0.0, 1.0])
    sim.set_ugv_cmd(float("inf"), 0.0)
    sim.run_for(0.5)
    assert sim.reel_length == length
    assert np.allclose(sim.uav_setpoint, target)
    assert np.linalg.norm(sim.ground_truth().ugv_linear_velocity) < 0.05


def test_paying_out_slack_tether_does_not_push_the_uav(client):
    cfg = SimConfig(world="hall")
    sim = MarsupialSim(client, cfg)
    sim.run_for(1.0)
    target = sim.uav_setpoint
    sim.set_reel_length_cmd(3.5)                  # 1.75 m -> 3.5 m at 0.5 m/s, segment count grows
    worst = 0.0
    for _ in range(int(4.0 / sim.control_period)):
        sim.step()
        worst = max(worst, float(np.linalg.norm(np.array(sim.ground_truth().uav_position) - target)))
    assert abs(sim.reel_length - 3.5) < 1e-9
    assert abs(sim.ground_truth().tether_length - 3.5) <= 0.0011
    assert len(sim.tether_points()) == 15        # 3.5 m / 0.25 m segments + 1
    assert worst < 0.15, worst
