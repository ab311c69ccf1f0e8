"""Compatibility module: the model now lives in modules named for what they hold.

- :mod:`tether_planner.options`: ``UgvModel``, ``UavModel``, ``TetherOptions``, ``TeamModel``;
- :mod:`tether_planner.checker`: ``TeamChecker``, ``Reason``, ``REASON_TEXT``, ``interpolate_states``,
  ``wrap_angle``;
- :mod:`tether_planner.enclosures`: ``BOUND_MARGIN``, ``ARC_POINTS``, ``screen_tethers``.

``from tether_planner.model import ...`` keeps working for every name it offered before.
"""

from __future__ import annotations

from tether_planner.checker import REASON_TEXT, Reason, TeamChecker, interpolate_states, wrap_angle
from tether_planner.enclosures import ARC_POINTS, BOUND_MARGIN, screen_tethers
from tether_planner.options import TeamModel, TetherOptions, UavModel, UgvModel

__all__ = ["ARC_POINTS", "BOUND_MARGIN", "REASON_TEXT", "Reason", "TeamChecker", "TeamModel", "TetherOptions",
           "UavModel", "UgvModel", "interpolate_states", "screen_tethers", "wrap_angle"]
