"""World files: the format lives in :mod:`marsupial_core.world`; this module re-exports it so the
simulator's callers keep working (``from marsupial_sim.world_file import load_world``).

The built-in worlds stay in ``marsupial_sim/worlds/*.yaml``; this package registers that folder in
the ``marsupial.worlds`` entry-point group, where :func:`marsupial_core.world.load_world` finds it.
"""

from marsupial_core.world import (OBSTACLE_KINDS, Box, Pose2D, World, WorldFileError, builtin_world_names,
                                  load_world, parse_world)

__all__ = ["OBSTACLE_KINDS", "Box", "Pose2D", "World", "WorldFileError", "builtin_world_names", "load_world",
           "parse_world"]
