"""Validity rules of team states and motions, tether included."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tether_planner.world import load_world
from tether_planner.model import Reason, TeamChecker, TeamModel, TetherOptions, interpolate_states

PARKED = np.array([0.0, 0.0, 0.0])


def test_reel_follows_the_ugv_pose() -> None:
    c = TeamChecker(load_world("studio"), TeamModel())
    np.testing.assert_allclose(c.reel_positions([1.0, 2.0, 0.3])[0], [1.0, 2.0, 0.45])
    from tether_planner.model import UgvModel
    c2 = TeamChecker(load_world("studio"), TeamModel(ugv=UgvModel(reel_offset=(0.3, 0.0, 0.5))))
    np.testing.assert_allclose(c2.reel_positions([1.0, 2.0, math.pi / 2])[0], [1.0, 2.3, 0.5], atol=1e-12)


def test_slack_rule_and_limits() -> None:
    c = TeamChecker(load_world("studio"), TeamModel(tether=TetherOptions(slack=0.1, min_length=0.5)))
    assert c.tether_lengths([[0, 0, 0]], [[3, 4, 0]])[0] == pytest.approx(5.5)
    assert c.tether_lengths([[0, 0, 0]], [[0.1, 0, 0]])[0] == pytest.approx(0.5)
    with pytest.raises(ValueError, match="model"):
        TetherOptions(model="bungee")
    with pytest.raises(ValueError, match="max_length"):
        TetherOptions(min_length=5.0, max_length=2.0)


def test_wall_blocks_the_tether_not_the_uav(wall_world) -> None:
    c = TeamChecker(wall_world, TeamModel())
    behind = [3.0, 0.0, 1.5]  # the UAV is free there, the tether from the reel runs through the wall
    assert c.reasons(PARKED, behind)[0] == Reason.TETHER_COLLISION
    assert "wall" in c.explain(PARKED, behind)
    assert TeamChecker(wall_world, tether_aware=False).valid(PARKED, behind)[0]


def test_out_of_reach_and_other_reasons(wall_world) -> None:
    c = TeamChecker(wall_world, TeamModel(tether=TetherOptions(max_length=3.0)))
    assert c.reasons(PARKED, [-3.5, 0.0, 1.5])[0] == Reason.TETHER_TOO_LONG
    assert "max 3.00 m" in c.explain(PARKED, [-3.5, 0.0, 1.5])
    assert c.reasons(PARKED, [2.0, 0.0, 1.5])[0] == Reason.UAV_COLLISION
    assert c.reasons(PARKED, [0.0, 0.0, 0.3])[0] == Reason.UAV_HITS_UGV
    assert c.reasons(PARKED, [0.0, 0.0, 2.9])[0] == Reason.UAV_OUT_OF_BOUNDS
    assert c.reasons([1.7, 0.0, 0.0], [1.0, 1.5, 1.5])[0] == Reason.UGV_COLLISION
    assert c.reasons([3.8, 0.0, 0.0], [3.0, 1.5, 1.5])[0] == Reason.UGV_OUT_OF_BOUNDS
    assert c.reasons(PARKED, [np.nan, 0.0, 1.5])[0] == Reason.NOT_FINITE


def test_tether_sagging_onto_the_floor_is_invalid(wall_world) -> None:
    c = TeamChecker(wall_world, TeamModel(tether=TetherOptions(slack=2.0, max_length=30)))
    assert c.reasons(PARKED, [-3.0, 0.0, 0.6])[0] == Reason.TETHER_BELOW_FLOOR


def test_straight_model_ignores_sag(wall_world) -> None:
    c = TeamChecker(wall_world, TeamModel(tether=TetherOptions(model="straight", slack=2.0, max_length=30)))
    assert c.valid(PARKED, [-3.0, 0.0, 0.6])[0]


def test_motion_catches_tether_sweep_through_thin_bar(bar_world) -> None:
    """Both end states are valid, the UAV never nears the bar, but the tether sweeps through it."""
    c = TeamChecker(bar_world, TeamModel())
    high, low = [3.0, 0.0, 2.5], [3.0, 0.0, 0.6]
    assert c.valid(PARKED, high)[0] and c.valid(PARKED, low)[0]
    assert not c.motion_valid(PARKED, high, PARKED, low)
    assert not c.motion_valid(PARKED, low, PARKED, high)
    # a tether-unaware checker sees nothing wrong
    assert TeamChecker(bar_world, tether_aware=False).motion_valid(PARKED, high, PARKED, low)
    # and a motion that keeps the tether above the bar is fine
    assert c.motion_valid(PARKED, high, PARKED, [3.0, 1.0, 2.4])


def test_motion_catches_ugv_driving_the_tether_across_a_wall(wall_world) -> None:
    """UAV hovers still; the UGV drives so the tether swings through the wall."""
    c = TeamChecker(wall_world, TeamModel())
    uav = [3.0, 0.0, 2.0]
    a, b = np.array([0.5, -2.0, 0.0]), np.array([0.5, 2.0, 0.0])
    assert c.valid(a, uav)[0] and c.valid(b, uav)[0]
    assert not c.motion_valid(a, uav, b, uav)


def test_interpolation_takes_the_short_way_round() -> None:
    g, u = interpolate_states([0, 0, 3.0], [0, 0, 1], [1, 0, -3.0], [1, 1, 1], np.array([0.5]))
    assert abs(abs(g[0, 2]) - math.pi) < 0.3
    np.testing.assert_allclose(u[0], [0.5, 0.5, 1.0])


def test_motion_steps_cover_rotation() -> None:
    c = TeamChecker(load_world("studio"), TeamModel(motion_resolution=0.05))
    n = c.motion_steps([0, 0, 0], [0, 0, 1], [0, 0, math.pi / 2], [0, 0, 1])
    assert n >= math.ceil(math.hypot(0.55, 0.4) * math.pi / 2 / 0.05)
