"""Options of the planner's robot and tether model: dataclasses with documented units and defaults.

:class:`UgvModel` (footprint, reel mount, speeds), :class:`UavModel` (sphere, speed),
:class:`TetherOptions` (tether shape model, length rule or the planned length variable, limits, pay-out
rate, check resolution) and :class:`TeamModel` (all of them plus the motion-check resolution). The validity rules that use them are in :mod:`tether_planner.checker`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


#: Tether length rules (:class:`TetherOptions`): two rules of the chord and the planned variable.
LENGTH_RULES: tuple[str, ...] = ("slack", "tapered", "planned")


def _check_positive(owner: str, name: str, v: object) -> None:
    """Raise a ValueError naming ``owner.name`` unless ``v`` is a finite number > 0."""
    if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
        raise ValueError(f"{owner}.{name}: expected a finite number > 0, got {v!r}")


@dataclass(frozen=True)
class UgvModel:
    """The ground robot (a Husky-sized base by default).

    Attributes:
        length: footprint along the robot's x [m].
        width: footprint along the robot's y [m].
        height: body height above the floor [m].
        reel_offset: reel tether exit in ``base_link`` (x forward, y left, z up) [m].
        clearance: margin around the footprint [m].
        speed: nominal driving speed [m/s] that times a motion (``length_rule="planned"`` only: the
            tether's pay-out rate is checked against the motion's duration).
        yaw_rate: nominal turning rate [rad/s] that times a motion (same use).
    """

    length: float = 1.0
    width: float = 0.7
    height: float = 0.4
    reel_offset: tuple[float, float, float] = (0.0, 0.0, 0.45)
    clearance: float = 0.05
    speed: float = 0.5
    yaw_rate: float = 0.5

    def __post_init__(self) -> None:
        for name in ("speed", "yaw_rate"):
            _check_positive("UgvModel", name, getattr(self, name))


@dataclass(frozen=True)
class UavModel:
    """The drone as a sphere.

    Attributes:
        radius: bounding-sphere radius [m].
        clearance: extra margin around the sphere [m].
        speed: nominal flying speed [m/s] that times a motion (``length_rule="planned"`` only).
    """

    radius: float = 0.2
    clearance: float = 0.05
    speed: float = 0.5

    def __post_init__(self) -> None:
        _check_positive("UavModel", "speed", self.speed)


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
            until it is suddenly capped). ``"planned"``: the length is a planning variable, one more
            state dimension in ``[min_length, max_length]`` chosen by the planner per state; a state
            needs ``length >= chord``, and along a motion the length changes linearly by at most
            ``payout_rate`` times the motion's duration (:mod:`tether_planner.length_variable`).
            Where a state has no length of its own (start and goal unless given, API calls without
            lengths) the ``"slack"`` rule's length is used.
        min_length: shortest paid-out length [m] (the reel never pays out less).
        max_length: longest paid-out length [m]; farther UAV positions are out of reach.
        clearance: margin between the tether curve and any box [m].
        resolution: spacing of the check points along the tether [m].
        ground_margin: lowest allowed tether height above the floor [m] (with a floor).
        max_points: cap on check points per tether (long tethers get a coarser spacing).
        payout_rate: fastest pay-out or reel-in of the reel [m/s] (> 0; ``length_rule="planned"`` only).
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
    payout_rate: float = 0.5

    def __post_init__(self) -> None:
        if self.model not in ("catenary", "straight"):
            raise ValueError(f"TetherOptions.model: expected 'catenary' or 'straight', got {self.model!r}")
        if self.length_rule not in LENGTH_RULES:
            raise ValueError(f"TetherOptions.length_rule: expected one of {', '.join(map(repr, LENGTH_RULES))}, "
                             f"got {self.length_rule!r}")
        for name in ("slack", "min_length", "max_length", "clearance", "resolution"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"TetherOptions.{name}: expected a finite number >= 0, got {v!r}")
        if self.resolution <= 0:
            raise ValueError("TetherOptions.resolution: must be > 0")
        if self.max_length <= self.min_length:
            raise ValueError(f"TetherOptions.max_length ({self.max_length}) must exceed min_length ({self.min_length})")
        _check_positive("TetherOptions", "payout_rate", self.payout_rate)

    @property
    def planned(self) -> bool:
        """True when the tether length is a planning variable (``length_rule="planned"``)."""
        return self.length_rule == "planned"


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

