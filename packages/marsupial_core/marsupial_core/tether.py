"""The tether reading and its ``/tether/state`` layout (pure functions on plain sequences).

A reading is what the reel and its sensor head measure, in the ``reel`` frame:

- ``length`` [m]: paid-out length (reel encoder);
- ``elevation`` [rad]: the tether's tangent at the UAV attachment, above the reel's x-y plane;
- ``azimuth`` [rad]: from reel +x toward +y;
- ``tension`` [N]: at the reel, NaN when the reel has no load cell.

On ROS it travels as ``sensor_msgs/JointState``: joints named ``tether_length``,
``tether_elevation``, ``tether_azimuth`` (found by name, any order) in ``position``, and
``effort[0]`` = reel tension (absent or NaN when unknown). The nodes turn messages into the plain
sequences these functions take (``list(msg.name)``, ``list(msg.position)``, ``list(msg.effort)``)
and back, so the layout is written once, here.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ["TETHER_JOINTS", "TETHER_FRAME", "TetherReading", "TetherStateError", "encode_tether_state",
           "decode_tether_state"]

#: JointState joint names of a tether reading, in the order the encoder writes them
TETHER_JOINTS = ("tether_length", "tether_elevation", "tether_azimuth")
#: ``header.frame_id`` of a tether reading
TETHER_FRAME = "reel"


class TetherStateError(ValueError):
    """A ``/tether/state`` message that does not hold a tether reading (the message says why)."""


@dataclass(frozen=True)
class TetherReading:
    """One tether reading: ``length`` [m], ``elevation`` [rad], ``azimuth`` [rad], ``tension`` [N]
    (NaN = unknown)."""

    length: float
    elevation: float
    azimuth: float
    tension: float = math.nan

    def as_tuple(self) -> tuple[float, float, float, float]:
        """``(length, elevation, azimuth, tension)``."""
        return (self.length, self.elevation, self.azimuth, self.tension)


def encode_tether_state(reading: TetherReading) -> tuple[list[str], list[float], list[float]]:
    """``(name, position, effort)`` of the JointState that carries ``reading``; ``effort`` is empty
    when the tension is unknown (NaN)."""
    effort = [] if math.isnan(reading.tension) else [float(reading.tension)]
    return list(TETHER_JOINTS), [float(reading.length), float(reading.elevation), float(reading.azimuth)], effort


def decode_tether_state(name: Sequence[str], position: Sequence[float],
                        effort: Sequence[float] = ()) -> TetherReading:
    """The reading in a JointState's ``name`` / ``position`` / ``effort`` (joints by name, any order).

    Raises:
        TetherStateError: a joint is missing, or has no position.
    """
    names = list(name)
    values = []
    for joint in TETHER_JOINTS:
        try:
            i = names.index(joint)
        except ValueError:
            raise TetherStateError(f"no joint {joint!r} (joints: {names})") from None
        if i >= len(position):
            raise TetherStateError(f"joint {joint!r} has no position ({len(position)} given)")
        values.append(float(position[i]))
    tension = float(effort[0]) if len(effort) > 0 else math.nan
    return TetherReading(values[0], values[1], values[2], tension)
