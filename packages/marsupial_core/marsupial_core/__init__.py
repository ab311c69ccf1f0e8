"""marsupial's ground floor: the vocabulary every part shares (numpy and pyyaml only; no rclpy,
no pybullet).

- :mod:`marsupial_core.transforms`: quaternions, roll-pitch-yaw, SE(3) and SE(2);
- :mod:`marsupial_core.frames`: frame names, which point is "the UAV" (the tether attachment
  point) and its offset from the UAV centre, where ``odom`` starts in ``map``, the reel mount;
- :mod:`marsupial_core.world`: the world file format and its loader;
- :mod:`marsupial_core.tether`: the tether reading and its ``/tether/state`` layout;
- :mod:`marsupial_core.validate`: field-named validators for mission, world and config files.
"""

__all__ = ["frames", "tether", "transforms", "validate", "world"]
