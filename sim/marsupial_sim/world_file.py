"""World files: the format lives in :mod:`marsupial_core.world`; this module re-exports it so the
simulator's callers keep working (``from marsupial_sim.world_file import load_world``).

The built-in worlds ship with the core (``marsupial_core/worlds/*.yaml``).
"""

from marsupial_core.world import (OBSTACLE_KINDS, Box, Pose2D, World, WorldFileError, builtin_world_names,
                                  load_world, parse_world)

__all__ = ["OBSTACLE_KINDS", "Box", "Pose2D", "World", "WorldFileError", "builtin_world_names", "load_world",
           "parse_world"]
