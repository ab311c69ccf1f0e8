"""The world format the planner reads: the one place it is imported from.

The planner uses the project's world files (boxes with a yaw, bounds, a floor flag), whose format and
built-in worlds live in ``marsupial_core.world`` (no simulator needed). Every planner module imports
``World``, ``Box``, ``load_world`` ... from here.
"""

from __future__ import annotations

from marsupial_core.world import Box, Pose2D, World, WorldFileError, builtin_world_names, load_world

__all__ = ["Box", "Pose2D", "World", "WorldFileError", "builtin_world_names", "load_world"]
