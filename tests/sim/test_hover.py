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


def test_hover_holds_in_a_gusty_wind(client):
    cfg = SimConfig(seed=3)
    cfg.gusts.enabled = True
    cfg.gusts.mean_wind_m_s = (2.0, 1.0, 0.0)
    cfg.gusts.turbulence_std_m_s = 1.0
    sim = MarsupialSim(client, cfg)
    target = sim.uav_setpoint
    errors = []
    for _ in range(int(8.0 / sim.control_period)):
        sim.step()
        errors.append(float(np.linalg.norm(np.array(sim.ground_truth().uav_position) - target)))
    assert max(errors) < 0.3                     # blown about, but held
    assert max(errors[-120:]) < 0.15
    assert max(errors) > 0.01                    # the wind does act


def test_pre_roll_starts_the_clock_with_the_tether_at_rest(client):
    """``pre_roll``: the world runs with the UAV holding its start, then the clock restarts at 0.
    A chain built nearly taut along the chord is not in equilibrium; after the pre-roll its reel
    tension and its nodes are much stiller over the first half second than in a fresh sim."""
    from dataclasses import replace

    import pybullet
    import pytest
    from pybullet_utils import bullet_client

    cfg = SimConfig()
    chord = float(np.linalg.norm(np.add(cfg.uav.start_offset_reel_m, cfg.uav.tether_attach_body_m)))
    cfg = replace(cfg, tether=replace(cfg.tether, initial_length_m=chord * 1.002))

    def first_half_second(sim) -> tuple[float, float]:
        tension, speed = [], []
        for _ in range(30):
            a = sim.tether_points()
            sim.step()
            speed.append(float(np.abs(sim.tether_points() - a).max()) / sim.control_period)
            tension.append(sim.ground_truth().tension_reel)
        return float(np.std(tension)), float(np.median(speed))

    fresh = first_half_second(MarsupialSim(client, cfg))
    c2 = bullet_client.BulletClient(connection_mode=pybullet.DIRECT)
    try:
        sim = MarsupialSim(c2, cfg)
        sim.pre_roll(2.0)
        assert sim.time == 0.0
        rolled = first_half_second(sim)
        assert sim.time == pytest.approx(30 * sim.control_period)
        assert rolled[0] < 0.25 * fresh[0] and rolled[1] < 0.5 * fresh[1], (rolled, fresh)
        with pytest.raises(ValueError, match="pre_roll"):
            sim.pre_roll(float("nan"))
    finally:
        c2.disconnect()


def test_pre_roll_with_a_reel_tension_takes_up_the_slack(client):
    """``pre_roll(seconds, reel_tension_n)``: a length-mode reel paid out with slack winches at
    that tension while the world settles, then holds the settled length, back in length mode."""
    from dataclasses import replace

    import pytest

    cfg = SimConfig()
    chord = float(np.linalg.norm(np.add(cfg.uav.start_offset_reel_m, cfg.uav.tether_attach_body_m)))
    cfg = replace(cfg, tether=replace(cfg.tether, initial_length_m=chord * 1.03),
                  reel=replace(cfg.reel, mode="length"))
    slack = MarsupialSim(client, cfg)
    slack.pre_roll(2.0)
    t_slack = slack.ground_truth().tension_reel
    sim = MarsupialSim(client, cfg)
    sim.pre_roll(2.0, reel_tension_n=0.8)
    team = sim.teams[0]
    assert team.reel_mode == "length" and team.reel_length < chord * 1.03 - 0.01
    settled = team.reel_length
    for _ in range(20):
        sim.step()
    assert team.reel_length == pytest.approx(settled, abs=1e-9)   # held, not winched on
    assert sim.ground_truth().tension_reel > 3.0 * t_slack, (sim.ground_truth().tension_reel, t_slack)
    with pytest.raises(ValueError, match="reel_tension_n"):
        sim.pre_roll(0.0, reel_tension_n=-1.0)
