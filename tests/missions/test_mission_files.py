"""The demo, patrol and station-keeping missions parse (helper E's schema) and are geometrically sane."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import marsupial

MISSIONS = Path(marsupial.__file__).parent / "missions"
NAMES = ("demo", "patrol", "station_keeping")


def _box_distance(p: np.ndarray, box) -> float:
    """Distance [m] from point p to a yawed box (0 inside)."""
    d = p - np.asarray(box.center)
    c, s = math.cos(-box.yaw), math.sin(-box.yaw)
    local = np.array([c * d[0] - s * d[1], s * d[0] + c * d[1], d[2]])
    q = np.maximum(np.abs(local) - np.asarray(box.half_extents), 0.0)
    return float(np.linalg.norm(q))


@pytest.mark.parametrize("name", NAMES)
def test_mission_parses_and_keeps_clear_of_obstacles(name):
    import marsupial.mission as mission_mod
    from marsupial_sim import world_file
    m = mission_mod.load_mission(MISSIONS / f"{name}.yaml")
    assert m.name == name
    world = world_file.load_world(m.world)
    start = world.ugv_start
    lo, hi = np.asarray(world.bounds_min), np.asarray(world.bounds_max)
    for wp in m.ugv.route:            # UGV footprint: a 0.6 m circle around base_link
        p = np.array([wp[0], wp[1], 0.2])
        assert min(_box_distance(p, b) for b in world.obstacles) > 0.6, (name, wp)
    for tgt in m.targets:
        if tgt.frame == "reel":
            continue                  # moves with the carrier
        p = np.asarray(tgt.position, float)
        if tgt.frame == "odom":       # odom starts at the carrier's start pose
            c, s = math.cos(start.yaw), math.sin(start.yaw)
            p = np.array([start.x + c * p[0] - s * p[1], start.y + s * p[0] + c * p[1], p[2]])
        assert np.all(p > lo + 0.3) and np.all(p < hi - 0.3), (name, p)
        assert min(_box_distance(p, b) for b in world.obstacles) > 0.3, (name, p)


def test_demo_passes_the_doorway_under_the_lintel():
    import marsupial.mission as mission_mod
    from marsupial_sim import world_file
    m = mission_mod.load_mission(MISSIONS / "demo.yaml")
    riding = m.targets[0]
    assert riding.frame == "reel" and abs(riding.position[1]) < 0.5
    assert riding.position[2] + m.reel_mount.xyz[2] < 2.1 - 0.3   # UAV under the 2.1 m lintel
    # the inspection point beyond the door is a PLANNED goal, out of tether reach from room A:
    # the plan must drive the carrier through the doorway (the dividing wall is at x = 0)
    assert m.planned and m.uses_navigation and not m.ugv.route
    inspect = [g for g in m.goals if g.frame == "map" and g.position[0] > 1.0]
    assert inspect
    start = world_file.load_world(m.world).ugv_start
    reel0 = np.array([start.x, start.y, m.reel_mount.xyz[2]])
    assert np.linalg.norm(np.asarray(inspect[0].position) - reel0) > m.planner.max_tether_length
    # the reel pays out and in: a later target close above the carrier
    assert any(t.t > inspect[0].t and t.frame == "reel" for t in m.targets)
