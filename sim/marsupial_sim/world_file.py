"""World files: the YAML description of a scene shared by the simulator and the planner.

Pure Python (no pybullet), so the planner's geometric checker reads the very same files.

Schema (all lengths in metres, angles in radians, ``map`` frame, z up)::

    name: studio                      # required, short identifier
    description: free text            # optional
    bounds:                           # required: the flyable/drivable volume
      min: [-1.25, -1.25, 0.0]
      max: [1.25, 1.25, 2.5]
    ground: true                      # optional (default true): a ground plane at z = 0
    ugv_start: {x: 0.0, y: 0.0, yaw: 0.0}   # optional (default all zero)
    obstacles:                        # optional list
      - name: wall_north              # required, unique
        kind: wall                    # optional: wall | box | debris | doorframe (default box)
        center: [0.0, 1.3, 1.25]      # required, box centre
        size: [2.6, 0.1, 2.5]         # required, full extents along the box's own x, y, z (> 0)
        yaw: 0.0                      # optional rotation about z (default 0)

A malformed file raises :class:`WorldFileError` whose message names the file and the field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

OBSTACLE_KINDS = ("wall", "box", "debris", "doorframe")


class WorldFileError(ValueError):
    """A world file that cannot be used; the message names the file and the offending field."""


@dataclass(frozen=True)
class Box:
    """An axis-aligned-in-its-own-frame box obstacle.

    Attributes:
        name: unique name.
        center: box centre in ``map`` [m].
        size: full extents along the box's x, y, z axes [m].
        yaw: rotation about the world z axis [rad].
        kind: semantic tag (wall, box, debris, doorframe).
    """

    name: str
    center: tuple[float, float, float]
    size: tuple[float, float, float]
    yaw: float = 0.0
    kind: str = "box"

    @property
    def half_extents(self) -> tuple[float, float, float]:
        """Half of :attr:`size` [m]."""
        return (self.size[0] / 2.0, self.size[1] / 2.0, self.size[2] / 2.0)


@dataclass(frozen=True)
class Pose2D:
    """A planar pose: position [m] and heading [rad]."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0


@dataclass(frozen=True)
class World:
    """A scene: bounds, obstacles and the UGV's start pose."""

    name: str
    bounds_min: tuple[float, float, float]
    bounds_max: tuple[float, float, float]
    obstacles: tuple[Box, ...] = field(default_factory=tuple)
    ground: bool = True
    ugv_start: Pose2D = field(default_factory=Pose2D)
    description: str = ""
    source: str = ""


def _vec3(value: Any, where: str, positive: bool = False) -> tuple[float, float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise WorldFileError(f"{where}: expected a list of 3 numbers, got {value!r}")
    out = []
    for i, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise WorldFileError(f"{where}[{i}]: expected a finite number, got {v!r}")
        if positive and v <= 0:
            raise WorldFileError(f"{where}[{i}]: expected a positive number, got {v!r}")
        out.append(float(v))
    return (out[0], out[1], out[2])


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise WorldFileError(f"{where}: expected a finite number, got {value!r}")
    return float(value)


def parse_world(data: Any, source: str = "<world>") -> World:
    """Validate a parsed YAML mapping and build a :class:`World`.

    Args:
        data: the object ``yaml.safe_load`` returned.
        source: file name used in error messages.

    Raises:
        WorldFileError: naming ``source`` and the field that is wrong.
    """
    if not isinstance(data, dict):
        raise WorldFileError(f"{source}: top level must be a mapping, got {type(data).__name__}")
    known = {"name", "description", "bounds", "ground", "ugv_start", "obstacles"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise WorldFileError(f"{source}: unknown field(s) {unknown}; known: {sorted(known)}")
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise WorldFileError(f"{source}: name: required non-empty string")
    bounds = data.get("bounds")
    if not isinstance(bounds, dict) or "min" not in bounds or "max" not in bounds:
        raise WorldFileError(f"{source}: bounds: required mapping with 'min' and 'max'")
    bmin = _vec3(bounds["min"], f"{source}: bounds.min")
    bmax = _vec3(bounds["max"], f"{source}: bounds.max")
    for i in range(3):
        if bmax[i] <= bmin[i]:
            raise WorldFileError(f"{source}: bounds: max[{i}]={bmax[i]} must exceed min[{i}]={bmin[i]}")
    ground = data.get("ground", True)
    if not isinstance(ground, bool):
        raise WorldFileError(f"{source}: ground: expected true or false, got {ground!r}")
    start_raw = data.get("ugv_start", {}) or {}
    if not isinstance(start_raw, dict) or set(start_raw) - {"x", "y", "yaw"}:
        raise WorldFileError(f"{source}: ugv_start: expected a mapping with x, y, yaw")
    ugv_start = Pose2D(*(_number(start_raw.get(k, 0.0), f"{source}: ugv_start.{k}") for k in ("x", "y", "yaw")))
    obstacles_raw = data.get("obstacles", []) or []
    if not isinstance(obstacles_raw, list):
        raise WorldFileError(f"{source}: obstacles: expected a list")
    obstacles: list[Box] = []
    seen: set[str] = set()
    for i, ob in enumerate(obstacles_raw):
        where = f"{source}: obstacles[{i}]"
        if not isinstance(ob, dict):
            raise WorldFileError(f"{where}: expected a mapping")
        extra = sorted(set(ob) - {"name", "kind", "center", "size", "yaw"})
        if extra:
            raise WorldFileError(f"{where}: unknown field(s) {extra}")
        ob_name = ob.get("name")
        if not isinstance(ob_name, str) or not ob_name:
            raise WorldFileError(f"{where}.name: required non-empty string")
        if ob_name in seen:
            raise WorldFileError(f"{where}.name: duplicate name {ob_name!r}")
        seen.add(ob_name)
        kind = ob.get("kind", "box")
        if kind not in OBSTACLE_KINDS:
            raise WorldFileError(f"{where}.kind: expected one of {OBSTACLE_KINDS}, got {kind!r}")
        if "center" not in ob:
            raise WorldFileError(f"{where}.center: required")
        if "size" not in ob:
            raise WorldFileError(f"{where}.size: required")
        obstacles.append(Box(
            name=ob_name,
            center=_vec3(ob["center"], f"{where}.center"),
            size=_vec3(ob["size"], f"{where}.size", positive=True),
            yaw=_number(ob.get("yaw", 0.0), f"{where}.yaw"),
            kind=kind,
        ))
    description = data.get("description", "")
    if not isinstance(description, str):
        raise WorldFileError(f"{source}: description: expected a string")
    return World(name=name, bounds_min=bmin, bounds_max=bmax, obstacles=tuple(obstacles),
                 ground=ground, ugv_start=ugv_start, description=description, source=source)


def builtin_world_names() -> list[str]:
    """Names of the worlds shipped in ``marsupial_sim/worlds`` (without ``.yaml``)."""
    folder = resources.files("marsupial_sim") / "worlds"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".yaml"))


def load_world(name_or_path: str | Path) -> World:
    """Load a world by built-in name (``"studio"``) or by path to a YAML file.

    Raises:
        WorldFileError: unreadable, unparsable or invalid file, or unknown built-in name.
    """
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") or path.exists():
        source = str(path)
        try:
            text = path.read_text()
        except OSError as exc:
            raise WorldFileError(f"{source}: cannot read: {exc.strerror}") from exc
    else:
        resource = resources.files("marsupial_sim") / "worlds" / f"{name_or_path}.yaml"
        if not resource.is_file():
            raise WorldFileError(f"unknown world {str(name_or_path)!r}; built-in: {builtin_world_names()}")
        source = f"{name_or_path}.yaml"
        text = resource.read_text()
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise WorldFileError(f"{source}: not valid YAML: {exc}") from exc
    return parse_world(data, source)
