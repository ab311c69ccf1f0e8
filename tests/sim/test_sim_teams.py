"""Several teams in one PyBullet world: a one-team list is the default run, two teams' tethers
touch each other and an obstacle (PyBullet contact points), every team has its own readings."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from marsupial_sim import MarsupialSim, SimConfig, TeamConfig

CROSSING_WORLD = """name: crossing
bounds: {min: [-4, -4, 0], max: [6, 4, 3]}
ground: true
ugv_start: {x: 0.0, y: 0.0, yaw: 0.0}
obstacles:
  - {name: crate, kind: debris, center: [1.0, 0.0, 0.15], size: [0.3, 0.8, 0.3]}
"""


def _run(client, cfg: SimConfig, steps: int = 90):
    sim = MarsupialSim(client, cfg)
    sim.set_ugv_cmd(0.3, 0.2)
    sim.set_reel_length_cmd(sim.reel_length + 0.05)
    frames = []
    for _ in range(steps):
        sim.step()
        frames.append(sim.read_sensors())
    return frames, sim.ground_truth(), sim.tether_points()


def test_a_one_team_list_is_the_default_run():
    import pybullet
    from pybullet_utils import bullet_client

    runs = []
    for teams in (None, [TeamConfig(name="team1")]):
        cfg = SimConfig(seed=4, teams=teams)
        cfg.gusts.enabled = True
        c = bullet_client.BulletClient(connection_mode=pybullet.DIRECT)
        try:
            runs.append(_run(c, cfg))
        finally:
            c.disconnect()
    (fa, ga, pa), (fb, gb, pb) = runs
    assert fa == fb and ga == gb and np.array_equal(pa, pb)


def _crossing_config(tmp_path) -> SimConfig:
    world = tmp_path / "crossing.yaml"
    world.write_text(CROSSING_WORLD)
    cfg = SimConfig(world=str(world), seed=1)
    team1 = TeamConfig("team1", uav=replace(cfg.uav, start_offset_reel_m=(2.5, 0.0, 0.6)),
                       tether=replace(cfg.tether, initial_length_m=3.1))
    # team2's carrier stands beside team1's tether, facing across it (+y)
    team2 = TeamConfig("team2", start=(1.8, -2.5, math.pi / 2),
                       uav=replace(cfg.uav, start_offset_reel_m=(1.0, 0.0, 1.2)),
                       tether=replace(cfg.tether, initial_length_m=4.6))
    cfg.teams = [team1, team2]
    return cfg


def test_two_teams_tethers_touch_each_other_and_an_obstacle(tmp_path, client):
    sim = MarsupialSim(client, _crossing_config(tmp_path))
    a, b = sim.teams
    assert (a.name, b.name) == ("team1", "team2") and sim.team("team2") is b
    assert a.tether_body != b.tether_body
    sim.run_for(2.0)
    # team1's slack tether rests on the crate (and the floor beyond it), not through it
    crate = sim.tether_obstacle_contacts(0)
    assert crate and all(k == 0 for k, *_ in crate)
    assert sum(fn for _, _, fn, _ in crate) > 0.0
    assert not sim.tether_contacts(0, 1)
    # team2's UAV flies over team1's tether to the far side, then comes down: its tether drapes
    # over team1's
    b.set_uav_setpoint((1.8, 1.5, 1.6))
    sim.run_for(6.0)
    b.set_uav_setpoint((1.8, 1.5, 0.5))
    sim.run_for(3.0)
    touching = 0
    for _ in range(60):
        sim.step()
        touching += bool(sim.tether_contacts(0, 1))
    assert touching >= 54, touching                          # a lasting contact, not a graze
    pts = client.getContactPoints(bodyA=a.tether_body, bodyB=b.tether_body)
    chain_pts = [c for c in pts if c[3] != a.uav_link and c[4] != b.uav_link]
    assert chain_pts
    assert min(c[8] for c in chain_pts) > -0.003            # no tether passes through the other
    # the contact normal on team2's tether points down to team1's: team2's lies on top
    assert np.mean([c[7][2] for c in chain_pts]) < -0.5
    assert sum(c[9] for c in chain_pts) > 0.0
    # a chain never touches itself
    assert not client.getContactPoints(bodyA=a.tether_body, bodyB=a.tether_body)
    # both UAVs hold their set points; each team's readings are its own
    for t in (a, b):
        assert np.linalg.norm(t.uav_state()[0] - t.uav_setpoint) < 0.06
    ra, rb = a.read_sensors(), b.read_sensors()
    assert ra.stamp == rb.stamp == pytest.approx(sim.time)
    assert abs(ra.tether_length - 3.1) < 0.004 and abs(rb.tether_length - 4.6) < 0.004
    ga, gb = a.ground_truth(), b.ground_truth()
    assert np.allclose(ga.ugv_position[:2], (0.0, 0.0), atol=0.05)
    assert np.allclose(gb.ugv_position[:2], (1.8, -2.5), atol=0.05)
    # team2's reel frame faces +y: its UAV is 4 m ahead of its own reel
    assert np.allclose(gb.uav_position_reel[:2], (4.0, 0.0), atol=0.08)


def test_team_config_errors_name_the_team_and_field(client):
    def cfg(*teams):
        return SimConfig(world="hall", teams=list(teams))

    with pytest.raises(ValueError, match=r"SimConfig.teams\[1\].start: required"):
        MarsupialSim(client, cfg(TeamConfig("a"), TeamConfig("b")))
    with pytest.raises(ValueError, match=r"SimConfig.teams\[1\].name: 'a' is used"):
        MarsupialSim(client, cfg(TeamConfig("a"), TeamConfig("a", start=(2, 0, 0))))
    with pytest.raises(ValueError, match=r"SimConfig.teams\[0\].name"):
        MarsupialSim(client, cfg(TeamConfig("1st")))
    base = SimConfig()
    bad = TeamConfig("b", start=(2, 0, 0), tether=replace(base.tether, segment_length_m=-1.0))
    with pytest.raises(ValueError, match=r"SimConfig.teams\[1\].tether.segment_length_m"):
        MarsupialSim(client, cfg(TeamConfig("a"), bad))
    with pytest.raises(ValueError, match=r"SimConfig.teams: expected a non-empty list"):
        MarsupialSim(client, cfg())
    sim = MarsupialSim(client, cfg(TeamConfig("a"), TeamConfig("b", start=(0.0, 3.0, 0.0))))
    with pytest.raises(KeyError, match="teams: \\['a', 'b'\\]"):
        sim.team("c")


def test_each_team_draws_its_own_noise(client):
    cfg = SimConfig(world="hall", seed=2, teams=[TeamConfig("a"), TeamConfig("b", start=(0.0, 4.0, 0.0))])
    sim = MarsupialSim(client, cfg)
    sim.run_for(1.0)
    a, b = sim.teams
    ra, rb = a.read_sensors(), b.read_sensors()
    # the same pose relative to each reel, different noise
    ga, gb = a.ground_truth(), b.ground_truth()
    assert np.allclose(ga.uav_position_reel, gb.uav_position_reel, atol=0.01)
    assert ra.tether_elevation != rb.tether_elevation
    # reading one team's sensors does not draw from the other's stream
    b2 = [b.read_sensors() for _ in range(3)]
    assert len({r.tension for r in b2}) == 3
