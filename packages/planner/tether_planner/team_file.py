"""The multi-team query file of ``marsupial plan --teams FILE`` (YAML, ``map`` frame, SI units).

::

    world: cluttered                 # optional: built-in name or path (default: --world)
    teams:
      - name: team1
        ugv_start: [-3.0, -1.0, 0.0]  # x, y, yaw [m, m, rad]
        uav_goal: [2.0, 1.5, 1.5]     # [m]
        uav_start: [-3.0, -1.0, 1.45] # optional: default 1 m above the reel
        ugv_goal: [1.0, 1.0, 0.0]     # optional: default chosen by the planner
      - name: team2
        ugv_start: [3.0, 0.0, 3.14]
        uav_goal: [-2.5, 1.0, 1.5]

Every problem is one :class:`TeamFileError` message naming the team and the field.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from tether_planner.checker import TeamChecker
from tether_planner.options import TeamModel
from tether_planner.teams import MAX_TEAMS, TeamSpec

#: Height of a default UAV start above the reel [m].
DEFAULT_HOVER = 1.0
_KEYS = {"name", "ugv_start", "uav_start", "uav_goal", "ugv_goal"}


class TeamFileError(ValueError):
    """A team file that cannot be used (the message names the file, team and field)."""


def _triple(v, where: str) -> tuple[float, float, float]:
    if not isinstance(v, (list, tuple)) or len(v) != 3 or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                                  for x in v):
        raise TeamFileError(f"{where}: expected a list of 3 numbers, got {v!r}")
    out = tuple(float(x) for x in v)
    if not all(math.isfinite(x) and abs(x) <= 1e4 for x in out):
        raise TeamFileError(f"{where}: expected finite numbers within 1e4, got {list(v)}")
    return out


def parse_teams(data, model: TeamModel | None = None, source: str = "<teams>") -> tuple[str | None, list[TeamSpec]]:
    """``(world name or None, team specs)`` from the parsed YAML ``data``."""
    model = model or TeamModel()
    if not isinstance(data, dict) or "teams" not in data:
        raise TeamFileError(f"{source}: expected a mapping with a 'teams' list")
    unknown = set(data) - {"world", "teams"}
    if unknown:
        raise TeamFileError(f"{source}: unknown keys {sorted(unknown)} (known: world, teams)")
    world = data.get("world")
    if world is not None and not isinstance(world, str):
        raise TeamFileError(f"{source}: world: expected a name or path, got {world!r}")
    teams = data["teams"]
    if not isinstance(teams, list) or not 1 <= len(teams) <= MAX_TEAMS:
        raise TeamFileError(f"{source}: teams: expected a list of 1 to {MAX_TEAMS} teams")
    reel = TeamChecker(_EMPTY, model)  # reel geometry only
    specs = []
    for i, t in enumerate(teams):
        where = f"{source}: teams[{i}]"
        if not isinstance(t, dict):
            raise TeamFileError(f"{where}: expected a mapping")
        unknown = set(t) - _KEYS
        if unknown:
            raise TeamFileError(f"{where}: unknown keys {sorted(unknown)} (known: {', '.join(sorted(_KEYS))})")
        name = t.get("name", f"team{i + 1}")
        if not isinstance(name, str) or not name or not name.replace("_", "").isalnum():
            raise TeamFileError(f"{where}.name: expected a name of letters, digits and '_', got {name!r}")
        for key in ("ugv_start", "uav_goal"):
            if key not in t:
                raise TeamFileError(f"{where} ({name}): missing {key}")
        g0 = _triple(t["ugv_start"], f"{where} ({name}).ugv_start")
        u1 = _triple(t["uav_goal"], f"{where} ({name}).uav_goal")
        if "uav_start" in t:
            u0 = _triple(t["uav_start"], f"{where} ({name}).uav_start")
        else:
            r = reel.reel_positions(np.array(g0))[0]
            u0 = (float(r[0]), float(r[1]), float(r[2] + DEFAULT_HOVER))
        g1 = _triple(t["ugv_goal"], f"{where} ({name}).ugv_goal") if t.get("ugv_goal") is not None else None
        specs.append(TeamSpec(name, g0, u0, u1, g1))
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise TeamFileError(f"{source}: team names must be unique, got {names}")
    return world, specs


def load_team_file(path: str | Path, model: TeamModel | None = None) -> tuple[str | None, list[TeamSpec]]:
    """Read a team file (see the module docstring)."""
    import yaml

    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise TeamFileError(f"{path}: cannot read: {exc}") from None
    try:
        data = yaml.safe_load(text)
    except (yaml.YAMLError, RecursionError) as exc:
        raise TeamFileError(f"{path}: not valid YAML: {str(exc).splitlines()[0]}") from None
    return parse_teams(data, model, source=str(path))


def _empty_world():
    from tether_planner.world import World

    return World(name="empty", bounds_min=(-1.0, -1.0, 0.0), bounds_max=(1.0, 1.0, 1.0), obstacles=(), ground=True,
                 description="", source="<empty>")


_EMPTY = _empty_world()
