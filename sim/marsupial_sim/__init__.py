"""PyBullet simulation of a UGV with a tether reel and a tethered quadrotor.

Importing this package does not import pybullet: :mod:`marsupial_sim.world_file` (used by the
planner) and :mod:`marsupial_sim.config` are pure Python. ``MarsupialSim``, ``SensorFrame`` and
``GroundTruth`` load :mod:`marsupial_sim.simulation` (and pybullet) on first access.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from marsupial_sim.config import (ControllerGains, GroundStationConfig, GuiConfig, GustConfig, ReelConfig,
                                  SensorNoise, SimConfig, TeamConfig, TetherConfig, UavConfig, UgvConfig)

if TYPE_CHECKING:  # pragma: no cover
    from marsupial_sim.simulation import GroundTruth, MarsupialSim, SensorFrame, Team

__all__ = ["SimConfig", "TetherConfig", "ReelConfig", "UavConfig", "ControllerGains", "SensorNoise",
           "GustConfig", "UgvConfig", "GroundStationConfig", "TeamConfig", "GuiConfig", "MarsupialSim",
           "SensorFrame", "GroundTruth", "Team"]

_LAZY = {"MarsupialSim", "SensorFrame", "GroundTruth", "Team"}


def __getattr__(name: str):
    if name in _LAZY:
        from marsupial_sim import simulation

        return getattr(simulation, name)
    raise AttributeError(f"module 'marsupial_sim' has no attribute {name!r}")
