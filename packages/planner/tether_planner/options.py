"""Options of the planner's robot and tether model: dataclasses with documented units and defaults.

:class:`UgvModel` (footprint, reel mount), :class:`UavModel` (sphere), :class:`TetherOptions` (tether
shape model, length rule and limits, check resolution) and :class:`TeamModel` (all of them plus the
motion-check resolution). The validity rules that use them are in :mod:`tether_planner.checker`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass(frozen=True)
class UgvModel:
    """The ground robot (a Husky-sized base by default).

    Attributes:
        length: footprint along the robot's x [m].
        width: footprint along the robot's y [m].
        height: body height above the floor [m].
        reel_offset: reel tether exit in ``base_link`` (x forward, y left, z up) [m].
        clearance: margin around the footprint [m].
    """

    length: float = 1.0
    width: float = 0.7
    height: float = 0.4
    reel_offset: tuple[float, float, float] = (0.0, 0.0, 0.45)
    clearance: float = 0.05


@dataclass(frozen=True)
class UavModel:
    """The drone as a sphere.

    Attributes:
        radius: bounding-sphere radius [m].
        clearance: extra margin around the sphere [m].
    """

    radius: float = 0.2
    clearance: float = 0.05


@dataclass(frozen=True)
class TetherOptions:
    """Tether model and limits.

    Attributes:
        model: ``"catenary"`` (hanging curve of the planned length) or ``"straight"`` (taut chord).
        slack: planned length is ``chord * (1 + slack)`` (dimensionless, >= 0), capped at ``max_length``
            while the chord is within it (``length_rule="slack"``).
        length_rule: ``"slack"`` (the rule above) or ``"tapered"``: ``chord * (1 + slack * (1 - chord /
            max_length))``, the slack shrinking linearly to none at full reach, so long tethers sag less
            and every length up to ``max_length`` is reached continuously (no tether stays slack at 5 %
            until it is suddenly capped).
        min_length: shortest paid-out length [m] (the reel never pays out less).
        max_length: longest paid-out length [m]; farther UAV positions are out of reach.
        clearance: margin between the tether curve and any box [m].
        resolution: spacing of the check points along the tether [m].
        ground_margin: lowest allowed tether height above the floor [m] (with a floor).
        max_points: cap on check points per tether (long tethers get a coarser spacing).
    """

    model: str = "catenary"
    slack: float = 0.05
    length_rule: str = "slack"
    min_length: float = 0.3
    max_length: float = 10.0
    clearance: float = 0.05
    resolution: float = 0.05
    ground_margin: float = 0.02
    max_points: int = 400

    def __post_init__(self) -> None:
        if self.model not in ("catenary", "straight"):
            raise ValueError(f"TetherOptions.model: expected 'catenary' or 'straight', got {self.model!r}")
        if self.length_rule not in ("slack", "tapered"):
            raise ValueError(f"TetherOptions.length_rule: expected 'slack' or 'tapered', got {self.length_rule!r}")
        for name in ("slack", "min_length", "max_length", "clearance", "resolution"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"TetherOptions.{name}: expected a finite number >= 0, got {v!r}")
        if self.resolution <= 0:
            raise ValueError("TetherOptions.resolution: must be > 0")
        if self.max_length <= self.min_length:
            raise ValueError(f"TetherOptions.max_length ({self.max_length}) must exceed min_length ({self.min_length})")


@dataclass(frozen=True)
class TeamModel:
    """Everything about the robots the checker needs.

    Attributes:
        ugv: ground robot.
        uav: drone.
        tether: tether model and limits.
        motion_resolution: largest displacement of any robot point between checked states along a
            motion [m].
    """

    ugv: UgvModel = field(default_factory=UgvModel)
    uav: UavModel = field(default_factory=UavModel)
    tether: TetherOptions = field(default_factory=TetherOptions)
    motion_resolution: float = 0.05

