"""Worlds shared by the planner tests (built in code, same schema as the YAML files)."""

from __future__ import annotations

import pytest

from tether_planner.world import Box, World
from planner_worlds import room


@pytest.fixture
def wall_world() -> World:
    """A full-height wall segment at x = 2 (y in [-0.5, 0.5]) in front of a reel at the origin."""
    return room(Box(name="wall", center=(2.0, 0.0, 1.5), size=(0.2, 1.0, 3.0), kind="wall"), name="wall")


@pytest.fixture
def bar_world() -> World:
    """A thin horizontal bar (2 cm square) across the whole room at x = 1.5, z = 0.5 (the tether sags: it passes x = 1.5 at z ~ 0.87 m with the UAV at (3, 0, 2.5) and at ~0.11 m with it at (3, 0, 0.6))."""
    return room(Box(name="bar", center=(1.5, 0.0, 0.5), size=(0.02, 8.0, 0.02), kind="debris"), name="bar")
