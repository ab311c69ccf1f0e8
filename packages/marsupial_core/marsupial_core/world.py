"""World files: the YAML description of a scene shared by the simulator, the planner and the tools.

Pure Python (numpy-free, no pybullet), so anything that needs obstacles reads the very same files.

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

Built-in worlds (``studio``, ``hall``, ``cluttered``) ship in ``marsupial_core/worlds``; a package
can add its own by registering itself in the ``marsupial.worlds`` entry-point group, whose
``worlds/`` folders are searched after the core's.

A malformed file raises :class:`WorldFileError` whose message names the file and the field. The
file is read strictly (:func:`marsupial_core.validate.load_yaml`: UTF-8, duplicate keys refused);
coordinates and sizes are bounded by :data:`MAX_EXTENT_M`, the obstacle count by
:data:`MAX_OBSTACLES`, and the UGV's start must lie inside the bounds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import metadata, resources
from pathlib import Path
from typing import Any

from marsupial_core import validate as v

OBSTACLE_KINDS = ("wall", "box", "debris", "doorframe")

#: no coordinate or size of a world may exceed this [m] (a 20 km site; float noise stays far
#: below a millimetre)
MAX_EXTENT_M = 1e4
#: the most obstacles a world file may list
MAX_OBSTACLES = 100_000
MAX_NAME_CHARS = 200

#: entry-point group naming packages whose ``worlds/`` folder holds built-in world files
WORLDS_ENTRY_POINT_GROUP = "marsupial.worlds"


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

    def as_tuple(self) -> tuple[float, float, float]:
        """``(x, y, yaw)``, the SE(2) form of :mod:`marsupial_core.transforms`."""
        return (self.x, self.y, self.yaw)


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


def parse_world(data: Any, source: str = "<world>") -> World:
    """Validate a parsed YAML mapping and build a :class:`World`.

    Args:
        data: the object ``yaml.safe_load`` returned.
        source: file name used in error messages.

    Raises:
        WorldFileError: naming ``source`` and the field that is wrong.
    """
    E = WorldFileError
    if not isinstance(data, dict):
        raise E(f"{source}: top level must be a mapping, got {type(data).__name__}")
    data = v.mapping(data, source, {"name", "description", "bounds", "ground", "ugv_start", "obstacles"}, error=E)
    name = v.string(data.get("name"), f"{source}: name", error=E)
    if len(name) > MAX_NAME_CHARS:
        raise E(f"{source}: name: at most {MAX_NAME_CHARS} characters, got {len(name)}")
    bounds = data.get("bounds")
    if not isinstance(bounds, dict) or "min" not in bounds or "max" not in bounds:
        raise E(f"{source}: bounds: required mapping with 'min' and 'max'")
    v.mapping(bounds, f"{source}: bounds", {"min", "max"}, error=E)
    bmin = _extent_vector(bounds["min"], f"{source}: bounds.min")
    bmax = _extent_vector(bounds["max"], f"{source}: bounds.max")
    for i in range(3):
        if bmax[i] <= bmin[i]:
            raise E(f"{source}: bounds: max[{i}]={bmax[i]} must exceed min[{i}]={bmin[i]}")
    ground = v.boolean(data.get("ground", True), f"{source}: ground", error=E)
    start_raw = data.get("ugv_start", {}) or {}
    if not isinstance(start_raw, dict) or set(start_raw) - {"x", "y", "yaw"}:
        raise E(f"{source}: ugv_start: expected a mapping with x, y, yaw")
    ugv_start = Pose2D(*(v.bounded(start_raw.get(k, 0.0), f"{source}: ugv_start.{k}", -MAX_EXTENT_M,
                                   MAX_EXTENT_M, unit="m" if k != "yaw" else "rad", error=E)
                         for k in ("x", "y", "yaw")))
    for i, k in enumerate(("x", "y")):
        if not bmin[i] <= getattr(ugv_start, k) <= bmax[i]:
            raise E(f"{source}: ugv_start.{k}: {getattr(ugv_start, k)} m is outside the bounds "
                    f"{bmin[i]}..{bmax[i]} m")
    obstacles_raw = data.get("obstacles", []) or []
    if not isinstance(obstacles_raw, list):
        raise E(f"{source}: obstacles: expected a list")
    if len(obstacles_raw) > MAX_OBSTACLES:
        raise E(f"{source}: obstacles: at most {MAX_OBSTACLES}, got {len(obstacles_raw)}")
    obstacles: list[Box] = []
    seen: set[str] = set()
    for i, ob in enumerate(obstacles_raw):
        where = f"{source}: obstacles[{i}]"
        if not isinstance(ob, dict):
            raise E(f"{where}: expected a mapping")
        ob = v.mapping(ob, where, {"name", "kind", "center", "size", "yaw"}, error=E)
        ob_name = v.string(ob.get("name"), f"{where}.name", error=E)
        if ob_name in seen:
            raise E(f"{where}.name: duplicate name {ob_name!r}")
        seen.add(ob_name)
        kind = v.choice(ob.get("kind", "box"), f"{where}.kind", OBSTACLE_KINDS, error=E)
        for key in ("center", "size"):
            if key not in ob:
                raise E(f"{where}.{key}: required")
        obstacles.append(Box(
            name=ob_name,
            center=_extent_vector(ob["center"], f"{where}.center"),
            size=_extent_vector(ob["size"], f"{where}.size", positive=True),
            yaw=v.bounded(ob.get("yaw", 0.0), f"{where}.yaw", -100.0, 100.0, unit="rad", error=E),
            kind=kind,
        ))
    description = v.string(data.get("description", ""), f"{source}: description", required=False, error=E)
    return World(name=name, bounds_min=bmin, bounds_max=bmax, obstacles=tuple(obstacles),
                 ground=ground, ugv_start=ugv_start, description=description, source=source)


def _extent_vector(value: Any, where: str, positive: bool = False) -> tuple[float, float, float]:
    """Three finite numbers within +-MAX_EXTENT_M [m] (``(0, MAX_EXTENT_M]`` with ``positive``)."""
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise WorldFileError(f"{where}: expected a list of 3 numbers, got {value!r}")
    low = 0.0 if positive else -MAX_EXTENT_M
    return tuple(v.bounded(x, f"{where}[{i}]", low, MAX_EXTENT_M, low_open=positive, unit="m",
                           error=WorldFileError) for i, x in enumerate(value))


def _world_folders() -> list:
    """``worlds/`` folders of the packages that ship built-in worlds (see the module docstring)."""
    folders = []
    own = resources.files("marsupial_core") / "worlds"
    if own.is_dir():
        folders.append(own)
    for ep in sorted(metadata.entry_points(group=WORLDS_ENTRY_POINT_GROUP), key=lambda e: e.name):
        try:
            folder = resources.files(ep.value) / "worlds"
        except (ModuleNotFoundError, TypeError):
            continue
        if folder.is_dir():
            folders.append(folder)
    return folders


def builtin_world_names() -> list[str]:
    """Names of the built-in worlds (without ``.yaml``)."""
    return sorted({p.name[:-5] for f in _world_folders() for p in f.iterdir() if p.name.endswith(".yaml")})


def load_world(name_or_path: str | Path) -> World:
    """Load a world by built-in name (``"studio"``) or by path to a YAML file.

    Raises:
        WorldFileError: unreadable, unparsable or invalid file, or unknown built-in name.
    """
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") or path.exists():
        source = str(path)
        try:
            if path.is_file() and path.stat().st_size > v.MAX_YAML_BYTES:
                raise WorldFileError(f"{source}: {path.stat().st_size} bytes; a world file over "
                                     f"{v.MAX_YAML_BYTES} bytes is refused")
            text = path.read_bytes()
        except OSError as exc:
            raise WorldFileError(f"{source}: cannot read: {exc.strerror or exc}") from exc
    else:
        for folder in _world_folders():
            resource = folder / f"{name_or_path}.yaml"
            if resource.is_file():
                break
        else:
            raise WorldFileError(f"unknown world {str(name_or_path)!r}; built-in: {builtin_world_names()}")
        source = f"{name_or_path}.yaml"
        text = resource.read_bytes()
    return parse_world(v.load_yaml(text, source, error=WorldFileError), source)
