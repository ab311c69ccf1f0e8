"""Environment for ROS 2 processes started by the launcher and the tests.

Each run gets a private ``ROS_DOMAIN_ID`` and localhost-only discovery so that missions and test
runs on one machine never see each other's topics.
"""

from __future__ import annotations

import os
import random

#: Domain IDs that are safe on Linux for any participant count (0-101; 0 is left to users).
_DOMAIN_RANGE = range(1, 102)


def isolated_ros_env(seed: int | None = None, base: dict[str, str] | None = None,
                     domain_id: int | None = None) -> dict[str, str]:
    """Return a copy of ``base`` (default: ``os.environ``) with an isolated ROS 2 setup.

    Args:
        seed: seed for choosing the domain ID when ``domain_id`` is not given.
        base: environment to start from.
        domain_id: explicit ``ROS_DOMAIN_ID`` (1..101).
    """
    env = dict(os.environ if base is None else base)
    if domain_id is None:
        domain_id = random.Random(seed).choice(_DOMAIN_RANGE)
    if domain_id not in _DOMAIN_RANGE:
        raise ValueError(f"ROS_DOMAIN_ID must be in 1..101, got {domain_id}")
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.pop("ROS_LOCALHOST_ONLY", None)  # deprecated in Jazzy; conflicts with the range above
    env.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    env["PYTHONUNBUFFERED"] = "1"
    return env
