"""The ground-station setup: the reel fixed on the floor, no UGV, the tether in physical contact
with the floor (real PyBullet contacts with friction)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from marsupial_sim.config import GroundStationConfig, SimConfig
from marsupial_sim.simulation import MarsupialSim


def _station(friction: float = 0.5, **gs) -> SimConfig:
    cfg = SimConfig(world="studio", seed=1)
    cfg.ground_station = GroundStationConfig(enabled=True, **gs)
    cfg.tether = replace(cfg.tether, initial_length_m=2.0, lateral_friction=friction)
    cfg.uav = replace(cfg.uav, start_offset_reel_m=(0.8, 0.0, 0.55))   # close, low: 1 m+ of tether lies down
    return cfg


def test_ground_station_config_is_validated():
    cfg = _station(exit_height_m=-0.1)
    with pytest.raises(ValueError, match="ground_station.exit_height_m"):
        cfg.validate()
    cfg = _station(exit_height_m=0.001)                  # below the tether's radius: inside the floor
    with pytest.raises(ValueError, match="ground_station.exit_height_m"):
        cfg.validate()
    cfg = _station()
    cfg.ground_station = GroundStationConfig(enabled="yes")
    with pytest.raises(ValueError, match="ground_station.enabled"):
        cfg.validate()
    assert _station().reel_exit_height_m == pytest.approx(0.002)
    assert SimConfig().reel_exit_height_m is None


def test_reel_on_the_floor_and_the_tether_lies_on_it_with_friction(client):
    sim = MarsupialSim(client, _station())
    gt = sim.ground_truth()
    start = sim.world.ugv_start
    np.testing.assert_allclose(gt.reel_position, (start.x, start.y, 0.002), atol=1e-6)
    sim.set_ugv_cmd(0.5, 0.2)                              # no UGV: ignored, nothing moves
    sim.run_for(2.0)
    gt2 = sim.ground_truth()
    np.testing.assert_allclose(gt2.reel_position, gt.reel_position, atol=1e-6)
    assert sim.read_sensors().wheel_left_angle == 0.0
    pts = sim.tether_points()
    assert pts[0, 2] == pytest.approx(0.002, abs=1e-4)   # the exit at floor height
    assert pts[:, 2].min() > -0.002                       # nothing sinks into the floor
    contacts = sim.tether_floor_contacts()
    assert len({c[0] for c in contacts}) >= 3            # several segments lie on the floor
    normal = sum(c[1] for c in contacts)
    weight = sim.config.tether.linear_density_kg_m * 9.81 * sim.reel_length
    assert 0.3 * weight < normal < 1.05 * weight          # the floor carries the lying part's weight
    # friction: PyBullet's pair coefficient is the product (0.5 x the ground's 1.0)
    info = client.getDynamicsInfo(sim._chain.body, 0)
    assert info[1] == pytest.approx(0.5)
    assert all(c[2] <= math.sqrt(2) * 0.5 * c[1] + 1e-9 for c in contacts)   # inside the friction pyramid
    friction_with = sum(c[2] for c in contacts)
    assert friction_with > 0.0
    sim.close()


def test_a_frictionless_floor_has_no_friction_force(client):
    sim = MarsupialSim(client, _station(friction=0.0))
    sim.run_for(2.0)
    contacts = sim.tether_floor_contacts()
    assert contacts and sum(c[2] for c in contacts) == pytest.approx(0.0, abs=1e-9)
    sim.close()
