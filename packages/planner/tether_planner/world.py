"""The world format the planner reads: the one place it is imported from.

The planner uses the sim's world files (boxes with a yaw, bounds, a floor flag). Every planner module
imports ``World``, ``Box``, ``load_world`` ... from here, so moving the format to another package
(e.g. ``marsupial_core``) is a change to this module only.
"""

from __future__ import annotations

from marsupial_sim.world_file import Box, Pose2D, World, WorldFileError, builtin_world_names, load_world

__all__ = ["Box", "Pose2D", "World", "WorldFileError", "builtin_world_names", "load_world"]
