"""World builders shared by the planner tests (same schema as the YAML world files)."""

from __future__ import annotations

from tether_planner.world import Box, World


def room(*boxes: Box, name: str = "room", half: float = 4.0, height: float = 3.0) -> World:
    """A square room ``[-half, half]^2 x [0, height]`` m with the given boxes."""
    return World(name=name, bounds_min=(-half, -half, 0.0), bounds_max=(half, half, height),
                 obstacles=tuple(boxes), ground=True)
