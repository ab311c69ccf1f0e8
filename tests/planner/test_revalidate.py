"""The dense independent re-check: it passes planned paths and catches what touches."""

from __future__ import annotations

import math

import numpy as np

from marsupial_sim.world_file import Box, load_world
from tether_planner.geometry import BoxSet
from tether_planner.model import TeamChecker, TeamModel, TetherOptions
from tether_planner.revalidate import footprints_touch, revalidate_path

from planner_worlds import room


def test_tether_through_wall_is_a_failure(wall_world) -> None:
    c = TeamChecker(wall_world, TeamModel(), check_ugv=False)
    g = np.zeros((2, 3))
    ok = revalidate_path(c, g, np.array([[3.0, -1.5, 1.5], [3.0, -2.0, 1.5]]))
    assert ok.ok and ok.checked_states > 10
    bad = revalidate_path(c, g, np.array([[3.0, -1.5, 1.5], [3.0, 1.5, 1.5]]))
    assert not bad.ok and "tether touches 'wall'" in bad.reason and "segment 0" in bad.reason


def test_thin_bar_sweep_is_a_failure(bar_world) -> None:
    c = TeamChecker(bar_world, TeamModel(), check_ugv=False)
    r = revalidate_path(c, np.zeros((2, 3)), np.array([[3.0, 0.0, 2.5], [3.0, 0.0, 0.6]]))
    assert not r.ok and "bar" in r.reason


def test_reach_floor_uav_and_ugv_failures(wall_world) -> None:
    c = TeamChecker(wall_world, TeamModel(tether=TetherOptions(max_length=3.0)))
    g = np.zeros((2, 3))
    r = revalidate_path(c, g, np.array([[-1.0, 0.0, 1.5], [-3.5, 0.0, 1.5]]))
    assert not r.ok and "max 3.00 m" in r.reason
    r = revalidate_path(c, g, np.array([[1.0, 0.0, 1.5], [2.5, 0.0, 1.5]]))
    assert not r.ok and "UAV touches 'wall'" in r.reason
    r = revalidate_path(c, np.array([[0.0, 0.0, 0.0], [1.6, 0.0, 0.0]]), np.array([[0.0, -1.0, 1.5], [0.0, -1.0, 1.5]]))
    assert not r.ok and "UGV touches" in r.reason
    sag = TeamChecker(wall_world, TeamModel(tether=TetherOptions(slack=3.0, max_length=40.0)))
    r = revalidate_path(sag, g, np.array([[-1.0, 0.0, 1.5], [-3.0, 0.0, 0.5]]))
    assert not r.ok and "floor" in r.reason


def test_malformed_paths() -> None:
    c = TeamChecker(load_world("studio"))
    assert not revalidate_path(c, np.zeros((0, 3)), np.zeros((0, 3))).ok
    assert not revalidate_path(c, np.zeros((2, 3)), np.array([[0, 0, 1.5], [np.nan, 0, 1]])).ok


def test_polygon_footprint_test_agrees_with_sat_at_zero_clearance() -> None:
    rng = np.random.default_rng(5)
    boxes = [Box(name=f"b{i}", center=(float(x), float(y), 0.3), size=(float(a), float(b), 0.6), yaw=float(t))
             for i, (x, y, a, b, t) in enumerate(zip(rng.uniform(-2, 2, 8), rng.uniform(-2, 2, 8),
                                                     rng.uniform(0.1, 1.0, 8), rng.uniform(0.1, 1.0, 8),
                                                     rng.uniform(-math.pi, math.pi, 8)))]
    world = room(*boxes)
    c = TeamChecker(world, TeamModel())
    poses = np.column_stack([rng.uniform(-3, 3, 500), rng.uniform(-3, 3, 500), rng.uniform(-math.pi, math.pi, 500)])
    touch = footprints_touch(c, poses)
    sat_clear = BoxSet.from_world(world).footprints_clear(poses, 1.0, 0.7, 0.4, clearance=0.0)
    assert (touch == ~sat_clear).all()  # two exact tests written differently must agree
    assert touch.any() and (~touch).any()
