"""Mission files: what ``marsupial mission run`` executes, validated fully before anything starts.

A mission is a YAML mapping; unknown fields are errors (a typo must not be silently ignored).
The schema is the dataclasses below: each field's default, unit, constraint and meaning is
written once, in its ``field(metadata=...)``, and drives the parser (:func:`parse_mission`) and
the documentation table (:func:`schema_markdown`; ``python -m marsupial.mission`` prints it, and
the table in ``src/marsupial/README_ros.md`` is checked against it by a test). Lengths in metres,
angles in radians, times in seconds of simulated time, rates in Hz.

A malformed file raises :class:`MissionError` whose message names the file and the field
(``short_hover.yaml: uav.targets[1].position[2]: expected a finite number, got 'x'``).

Several teams: a file with ``teams:`` (a list; each item ``name`` plus that team's
:data:`TEAM_SECTIONS`) keeps the shared keys at the top. Each team is parsed as a single-team
mission of its own (errors say ``team 'team1': ...``); the result is the first team's view with
``teams`` holding every team's view (:meth:`Mission.team_views`, :meth:`Mission.team_view`), each a
whole :class:`Mission` with ``team`` set (its ``namespace`` ``/team1`` and ``frame_prefix``
``team1/``). A file without ``teams`` gives one view, ``team`` "".
"""

from __future__ import annotations

import math
import sys
from dataclasses import MISSING, Field, dataclass, field, fields, replace
from importlib import resources
from pathlib import Path
from typing import Any

from marsupial_core import validate
from marsupial_core.frames import DEFAULT_REEL_MOUNT_RPY, DEFAULT_REEL_MOUNT_XYZ

METHODS = ("straight", "paper", "catenary")
TARGET_FRAMES = ("map", "odom", "reel")
TETHER_MODES = ("length", "tension")
PLAN_KINDS = ("marsupial", "uav")


#: bounds that are not a single field's: the longest mission [s of sim time], seeds (the sim's
#: generator takes 32 bits), coordinates [m], wind [m/s], list lengths
MAX_DURATION = 86400.0
MAX_SEED = 2**32 - 1
MAX_COORD = 1e4
MAX_WIND = 30.0
MAX_ITEMS = 10_000
MAX_NAME_CHARS = 200
MAX_DESCRIPTION_CHARS = 10_000


class MissionError(ValueError):
    """A mission file that cannot be run; the message names the file and the offending field."""


def spec(default: Any = MISSING, *, unit: str = "", doc: str = "", check: str | None = None,
         choices: tuple[str, ...] | None = None, yaml_key: str | None = None,
         low: float | None = None, high: float | None = None, optional: bool = False) -> Any:
    """A dataclass field of the mission schema.

    Args:
        default: the default (none: required).
        unit: SI unit for the docs (``"m"``, ``"s"``, ``"Hz"``, ...).
        doc: one line for the docs table.
        check: ``"positive"`` (> 0), ``"nonneg"`` (>= 0) or ``"name"`` (non-empty string).
        choices: allowed strings.
        yaml_key: the key in the file when it differs from the field's name.
        low: a number must be ``>= low`` (besides ``check``).
        high: a number must be ``<= high``; for a vector, each ``|component| <= high``.
        optional: a number that may also be ``null`` (None).
    """
    meta = {"unit": unit, "doc": doc, "check": check, "choices": choices, "yaml_key": yaml_key,
            "low": low, "high": high, "optional": optional}
    return field(metadata=meta) if default is MISSING else field(default=default, metadata=meta)


def _default(cls: type, name: str) -> Any:
    return cls.__dataclass_fields__[name].default


@dataclass(frozen=True)
class SimSettings:
    """Simulation rates [Hz]: physics, control (one sim step, one /clock tick), sensors."""

    physics_rate: float = spec(240.0, unit="Hz", check="positive", low=1.0, high=10000.0, doc="physics steps per simulated second")
    control_rate: float = spec(60.0, unit="Hz", check="positive", low=1.0, high=2000.0,
                               doc="sim step = UAV control period = /clock rate; must divide physics_rate")
    sensor_rate: float = spec(30.0, unit="Hz", check="positive", low=1.0, high=1000.0,
                              doc="tether / IMU / wheel / ground-truth publish rate; must divide control_rate")
    pre_roll: float = spec(2.0, unit="s", check="nonneg", high=60.0,
                         doc="sim time run before the clock starts, the UAV holding its start: the tether is at rest at t = 0")


@dataclass(frozen=True)
class NoiseSettings:
    """1-sigma sensor noise of the sim (the localizer's own model is in ``localizer``)."""

    length: float = spec(0.001, unit="m", check="nonneg", high=1.0, doc="reel encoder")
    angle: float = spec(0.005, unit="rad", check="nonneg", high=0.5, doc="tether elevation and azimuth")
    tension: float = spec(0.02, unit="N", check="nonneg", high=10.0, doc="reel tension")
    attitude: float = spec(0.0035, unit="rad", check="nonneg", high=0.5, doc="IMU orientation, per axis")


@dataclass(frozen=True)
class WindSettings:
    """Gusts on the UAV (default: none)."""

    mean: tuple[float, float, float] = spec((0.0, 0.0, 0.0), unit="m/s", high=MAX_WIND, doc="steady wind in map")
    turbulence: float = spec(0.0, unit="m/s", check="nonneg", high=20.0, doc="turbulence std per axis")

    @property
    def enabled(self) -> bool:
        return any(v != 0.0 for v in self.mean) or self.turbulence > 0.0


@dataclass(frozen=True)
class LocalizerSettings:
    """The localizer node. Its noise model is its own, not the sim's sensor noise: besides the
    sensors, the static-catenary and hover model meets a UAV that manoeuvres and a chain that
    swings, and the raw sensor figures leave that out (measured on the demo: mean NEES 170 with the
    sim's figures, about 5 with these, the library's defaults)."""

    method: str = spec("catenary", choices=METHODS, doc="estimator in the loop")
    max_skew: float = spec(0.05, unit="s", check="positive", high=1.0, doc="max stamp difference when pairing tether and IMU")
    stale_timeout: float = spec(0.5, unit="s", check="positive", high=10.0, doc="input older than this: diagnostic, no pose")
    noise_length: float = spec(0.02, unit="m", check="positive", low=1e-6, high=10.0, doc="1-sigma of the localizer's model: length")
    noise_angle: float = spec(0.02, unit="rad", check="positive", low=1e-6, high=1.0,
                              doc="1-sigma of the localizer's model: tether elevation and azimuth")
    noise_lean: float = spec(0.01, unit="rad", check="positive", low=1e-6, high=1.0, doc="1-sigma of the localizer's model: lean angle")
    noise_tension: float = spec(0.1, unit="N", check="positive", low=1e-6, high=100.0, doc="1-sigma of the localizer's model: reel tension")


@dataclass(frozen=True)
class ReelMountSettings:
    """``base_link`` -> ``reel`` transform (the carrier publishes it on ``/ugv/reel_mount``)."""

    xyz: tuple[float, float, float] = spec(DEFAULT_REEL_MOUNT_XYZ, unit="m", high=5.0, doc="reel exit point in base_link")
    rpy: tuple[float, float, float] = spec(DEFAULT_REEL_MOUNT_RPY, unit="rad", high=6.3, doc="reel orientation in base_link")


@dataclass(frozen=True)
class UgvSettings:
    """The carrier: route and speed limits."""

    route: tuple[tuple[float, float], ...] = spec(
        (), unit="m", doc="waypoints `{x, y}` in map, driven in order (empty: stay)")
    start: tuple[float, float, float] | None = spec(
        None, unit="m, rad", optional=True, high=MAX_COORD,
        doc="teams only: the team's start pose `[x, y, yaw]` in map (its odom origin); null: the world's "
            "ugv_start (the first team only)")
    max_speed: float = spec(0.2, unit="m/s", check="positive", high=5.0, doc="forward speed limit")
    max_turn_rate: float = spec(0.8, unit="rad/s", check="positive", high=10.0, doc="yaw rate limit")


@dataclass(frozen=True)
class UavTarget:
    """A UAV position set point held from ``t`` [s] on, in ``frame`` (map | odom | reel) [m]."""

    t: float = spec(unit="s", check="nonneg",
                    doc="start; strictly increasing, the first at 0; held until the next target's or goal's t")
    position: tuple[float, float, float] = spec(unit="m", high=MAX_COORD, doc="set point (the UAV's centre); z > 0 in reel")
    frame: str = spec("reel", choices=TARGET_FRAMES, doc="reel moves with the carrier")


@dataclass(frozen=True)
class UavGoal:
    """A planned UAV goal sent on ``/uav/goal`` at ``t`` [s], in ``frame`` (map | odom | reel) [m]."""

    t: float = spec(unit="s", check="positive",
                    doc="when the goal is sent to the planner (held until the first /uav/pose and "
                        "/ugv/odom have arrived); strictly increasing, never a target's t")
    position: tuple[float, float, float] = spec(unit="m", high=MAX_COORD, doc="goal; reel: relative to the reel when sent")
    frame: str = spec("map", choices=TARGET_FRAMES, doc="frame of the position")


@dataclass(frozen=True)
class UavSettings:
    """The ``uav`` section's scalars (targets and goals are lists of :class:`UavTarget` /
    :class:`UavGoal`)."""

    closed_loop: bool = spec(False, doc="fly closed on /uav/pose (navigation node) instead of the sim's "
                                        "controller on ground truth; forced true with goals")
    max_speed: float = spec(0.3, unit="m/s", check="positive", high=10.0,
                            doc="the set point moves toward a new target at most this fast (no jumps)")


@dataclass(frozen=True)
class PlannerSettings:
    """The planner node (used with ``uav.goals``)."""

    planner: str = spec("RRTConnect", check="name", doc="OMPL planner by name (see tether_planner)")
    kind: str = spec("marsupial", choices=PLAN_KINDS,
                     doc="marsupial: UGV and UAV planned (no ugv.route); uav: UGV parked while a goal is active")
    time_budget: float = spec(1.0, unit="s wall", check="positive", high=3600.0, doc="per attempt")
    max_tether_length: float = spec(6.0, unit="m", check="positive", high=1000.0, doc="the sim's spool holds 6 m")
    slack: float = spec(0.05, check="nonneg", high=1.0, doc="planned tether slack fraction (length schedule)")
    clearance: float = spec(0.05, unit="m", check="nonneg", high=2.0, doc="from obstacles")
    retries: int = spec(2, check="nonneg", high=100, doc="re-plans after a failed attempt")
    answer_timeout: float = spec(30.0, unit="s", check="positive", high=3600.0, doc="no answer from the planner by then: failure")


@dataclass(frozen=True)
class NavigationSettings:
    """The navigation node (closed loop / goals)."""

    ki: float = spec(0.4, unit="1/s", check="nonneg", high=10.0, doc="set-point correction integral gain")
    cruise_speed: float = spec(0.25, unit="m/s", check="positive", high=5.0, doc="carrot speed along /uav/path")
    lookahead: float = spec(0.5, unit="m", check="positive", high=10.0, doc="UGV pure-pursuit look-ahead")
    goal_tolerance: float = spec(0.3, unit="m", check="positive", high=10.0, doc="the UAV reached a goal within this (summary)")


@dataclass(frozen=True)
class TetherSettings:
    """How the executor commands the reel."""

    mode: str = spec("length", choices=TETHER_MODES,
                     doc="length: /tether/length_cmd = |reel -> attachment at target| (1 + slack) + extra, "
                         "or with navigation the catenary arc at design_tension (1 + slack); "
                         "tension: /tether/tension_cmd = tension (constant-tension winch)")
    slack: float = spec(0.0, check="nonneg", high=1.0, doc="length mode: fraction")
    design_tension: float = spec(0.5, unit="N", check="positive", low=0.01, high=20.0,
                                 doc="length mode with navigation: the reel pays out the arc of the general "
                                     "catenary to the UAV's target at this horizontal tension, x (1 + slack)")
    tension_trim: float = spec(0.05, unit="m/s", check="nonneg", high=1.0,
                               doc="length mode with navigation: the reel's load cell trims that arc toward the "
                                   "design catenary's reel tension, at this rate per unit of ln(T / T_design) "
                                   "(it only takes up slack, at most 0.1 m); 0 = off")
    extra: float = spec(0.0, unit="m", low=-10.0, high=10.0, doc="length mode: added length")
    tension: float = spec(0.5, unit="N", check="positive", low=0.01, high=20.0, doc="tension mode: set point")
    winch_gain: float = spec(0.0, unit="m/s/N", check="nonneg", high=10.0,
                             doc="tension mode: pay-out speed per newton above the set point (0 = the sim's 0.2)")


@dataclass(frozen=True)
class Limits:
    """Launcher bounds in wall-clock seconds."""

    startup_timeout: float = spec(60.0, unit="s wall", check="positive", high=3600.0, doc="for every node to come up")
    wall_timeout: float = spec(0.0, unit="s wall", check="nonneg", high=1e6, doc="for the whole run; 0 = automatic")
    stall_timeout: float = spec(3.0, unit="s", check="nonneg", high=3600.0,
                                doc="watchdog: a node whose output stops this long in sim time (and at least "
                                    "5 s wall) while its input flows fails the run; 0 = off")


@dataclass(frozen=True)
class ExpectSettings:
    """What a run must show to be ``ok`` (:mod:`marsupial.verdict`); else ``degraded`` or
    ``failed`` with the reasons. ``null`` switches an error bound off."""

    inside_world: bool = spec(True, doc="failed when the true UAV or UGV leaves the world's bounds by more than world_margin")
    world_margin: float = spec(0.25, unit="m", check="nonneg", high=100.0, doc="tolerance beyond the bounds")
    goals_reached: bool = spec(True, doc="failed when a planned goal is not reached")
    min_sim_fraction: float = spec(0.95, check="nonneg", high=1.0,
                                   doc="failed when the sim stops before this fraction of the duration")
    min_pose_fraction: float = spec(0.5, check="nonneg", high=1.0,
                                    doc="degraded when fewer poses than this fraction of the tether readings "
                                        "(and of the sensor rate) came out after settle_time; none at all: failed")
    max_error_mean: float | None = spec(0.5, unit="m", check="positive", high=1e4, optional=True,
                                        doc="degraded above this in-loop /uav/pose_reel mean error after settle_time")
    max_error_p95: float | None = spec(None, unit="m", check="positive", high=1e4, optional=True,
                                       doc="the same for the 95th percentile (null: no bound)")
    max_odom_error_mean: float | None = spec(None, unit="m", check="positive", high=1e4, optional=True,
                                             doc="the same for the mean /uav/pose error in odom (null: no bound)")


#: the mapping sections of a mission file and their dataclasses, in the docs' order
SECTIONS: dict[str, type] = {
    "sim": SimSettings, "noise": NoiseSettings, "wind": WindSettings, "localizer": LocalizerSettings,
    "reel_mount": ReelMountSettings, "ugv": UgvSettings, "uav": UavSettings, "planner": PlannerSettings,
    "navigation": NavigationSettings, "tether": TetherSettings, "limits": Limits, "expect": ExpectSettings,
}


@dataclass(frozen=True)
class Mission:
    """A validated mission (see the module docstring for the file schema)."""

    name: str = spec(check="name", doc="short identifier")
    world: str = spec(doc="built-in world name or a path to a world YAML (relative to the mission file)")
    duration: float = spec(unit="s", check="positive", high=MAX_DURATION, doc="the mission ends then")
    targets: tuple[UavTarget, ...] = spec(yaml_key="uav.targets")
    description: str = spec("", doc="free text")
    seed: int = spec(0, check="nonneg", high=MAX_SEED, doc="sensor-noise seed of the sim")
    settle_time: float = spec(2.0, unit="s", check="nonneg",
                              doc="summary.json also gives statistics after this time (start-up excluded)")
    sim: SimSettings = field(default_factory=SimSettings)
    noise: NoiseSettings = field(default_factory=NoiseSettings)
    wind: WindSettings = field(default_factory=WindSettings)
    localizer: LocalizerSettings = field(default_factory=LocalizerSettings)
    reel_mount: ReelMountSettings = field(default_factory=ReelMountSettings)
    ugv: UgvSettings = field(default_factory=UgvSettings)
    tether: TetherSettings = field(default_factory=TetherSettings)
    limits: Limits = field(default_factory=Limits)
    source: str = ""
    goals: tuple[UavGoal, ...] = spec((), yaml_key="uav.goals")
    closed_loop: bool = _default(UavSettings, "closed_loop")
    uav_max_speed: float = _default(UavSettings, "max_speed")
    planner: PlannerSettings = field(default_factory=PlannerSettings)
    navigation: NavigationSettings = field(default_factory=NavigationSettings)
    expect: ExpectSettings = field(default_factory=ExpectSettings)
    #: the team this view is of ("" = the single team of a file without ``teams``)
    team: str = ""
    #: a file with ``teams``: every team's view (each a whole single-team Mission with ``team`` set);
    #: the Mission itself is then the first team's view with ``team`` ""
    teams: tuple["Mission", ...] = ()

    @property
    def namespace(self) -> str:
        """The team's ROS namespace: ``/team1``, or ``/`` for the single team."""
        return f"/{self.team}" if self.team else "/"

    @property
    def frame_prefix(self) -> str:
        """The team's frame prefix: ``team1/``, or ``""`` for the single team."""
        return f"{self.team}/" if self.team else ""

    def team_views(self) -> list["Mission"]:
        """Every team's mission (``[self]`` for a single-team file)."""
        return list(self.teams) or [self]

    def team_view(self, name: str) -> "Mission":
        """The mission of team ``name`` ("" = the single team); MissionError naming the teams."""
        for view in self.team_views():
            if view.team == name:
                return view
        raise MissionError(f"{self.source or self.name}: no team {name!r}; teams: "
                           f"{[v.team for v in self.team_views()]}")

    def ugv_start(self, world=None) -> tuple[float, float, float]:
        """The UGV's start pose ``(x [m], y [m], yaw [rad])`` in map: ``ugv.start``, else the
        world's ``ugv_start`` (``world``: the loaded world, else it is loaded)."""
        if self.ugv.start is not None:
            return tuple(float(v) for v in self.ugv.start)
        if world is None:
            from marsupial_core.world import load_world

            world = load_world(self.world)
        return tuple(float(v) for v in world.ugv_start.as_tuple())

    @property
    def planned(self) -> bool:
        """True when the mission has planned goals (the planner node runs)."""
        return bool(self.goals)

    @property
    def uses_navigation(self) -> bool:
        """True when the navigation node flies the UAV (closed on /uav/pose)."""
        return self.closed_loop or self.planned

    def schedule(self) -> list[tuple[float, str, int]]:
        """Targets and goals merged in time order: ``(t [s], "target" | "goal", index)``."""
        items = [(t.t, "target", i) for i, t in enumerate(self.targets)]
        items += [(g.t, "goal", i) for i, g in enumerate(self.goals)]
        return sorted(items)

    def target_at(self, t: float) -> UavTarget:
        """The target active at sim time ``t`` [s]."""
        active = self.targets[0]
        for target in self.targets:
            if target.t <= t:
                active = target
        return active


#: top-level scalar keys of a mission file (fields of :class:`Mission` read from the file as is)
TOP_LEVEL = ("name", "description", "world", "duration", "seed", "settle_time")
#: keys a mission file must have
REQUIRED = ("name", "world", "duration", "uav")
#: the sections each team of a ``teams`` file has (the others are shared by every team)
TEAM_SECTIONS = ("localizer", "reel_mount", "ugv", "uav", "planner", "navigation", "tether")
#: a team's name: its ROS namespace and frame prefix
TEAM_NAME = r"^[A-Za-z][A-Za-z0-9_]*$"
MAX_TEAMS = 16
#: the closest two teams' UGVs may start [m] (centre to centre: the Huskies would overlap)
MIN_TEAM_SEPARATION = 1.5


# --------------------------------------------------------------------------- schema-driven parsing


def _mapping(value: Any, where: str, known, required=()) -> dict:
    return validate.mapping(value, where, known, required, error=MissionError)


def _value(value: Any, where: str, f: Field) -> Any:
    """``value`` checked against the field's type (from its default or annotation) and metadata
    (``check``, ``choices``, ``low``/``high`` bounds)."""
    md = f.metadata
    check = md.get("check")
    if md.get("choices"):
        return validate.choice(value, where, md["choices"], error=MissionError)
    if md.get("optional"):
        if value is None:
            return None
        kind = float
    else:
        kind = type(f.default) if f.default is not MISSING else {"float": float, "int": int, "str": str,
                                                                  "bool": bool}.get(str(f.type), tuple)
    low, high, unit = md.get("low"), md.get("high"), md.get("unit") or ""
    if kind is bool:
        return validate.boolean(value, where, error=MissionError)
    if kind is int:
        out = validate.integer(value, where, nonneg=check == "nonneg", error=MissionError)
        _check_range(out, where, low, high, unit)
        return out
    if kind is float:
        out = validate.number(value, where, positive=check == "positive", nonneg=check == "nonneg",
                              error=MissionError)
        _check_range(out, where, low, high, unit)
        return out
    if kind is str:
        if check == "name":
            if not isinstance(value, str) or not value.strip():
                raise MissionError(f"{where}: expected a non-empty name, got {value!r}")
            if len(value) > MAX_NAME_CHARS:
                raise MissionError(f"{where}: at most {MAX_NAME_CHARS} characters, got {len(value)}")
            return value
        out = validate.string("" if value is None else value, where, required=False, error=MissionError)
        if len(out) > MAX_DESCRIPTION_CHARS:
            raise MissionError(f"{where}: at most {MAX_DESCRIPTION_CHARS} characters, got {len(out)}")
        return out
    n = len(f.default) if f.default is not MISSING else 3
    vec = validate.vector(value, where, n, error=MissionError)
    if high is not None:
        for i, x in enumerate(vec):
            if abs(x) > high:
                raise MissionError(f"{where}[{i}]: expected a number in [-{high:g}, {high:g}]"
                                   f"{' ' + unit if unit else ''}, got {x!r}")
    return vec


def _fmt(x: float) -> str:
    return f"{x:g}" if isinstance(x, float) else str(x)


def _check_range(value: float, where: str, low: float | None, high: float | None, unit: str) -> None:
    u = f" {unit}" if unit else ""
    if low is not None and value < low:
        raise MissionError(f"{where}: expected a number >= {_fmt(low)}{u}, got {value!r}")
    if high is not None and value > high:
        raise MissionError(f"{where}: expected a number <= {_fmt(high)}{u}, got {value!r}")


def _section(raw: Any, where: str, cls: type, skip: tuple[str, ...] = ()) -> tuple[dict[str, Any], dict]:
    """Validate the mapping ``raw`` against ``cls``'s fields; returns ``(kwargs for cls, raw)``."""
    data = _mapping(raw, where, {f.name for f in fields(cls)})
    return {f.name: _value(data[f.name], f"{where}.{f.name}", f) for f in fields(cls)
            if f.name in data and f.name not in skip}, data


def _items(raw: Any, where: str, cls: type, what: str) -> list:
    """A list of ``cls`` items (each a mapping of its fields)."""
    if not isinstance(raw, list):
        raise MissionError(f"{where}: expected a list of {what}")
    out = []
    for i, item in enumerate(raw):
        w = f"{where}[{i}]"
        data = _mapping(item, w, {f.name for f in fields(cls)},
                        {f.name for f in fields(cls) if f.default is MISSING})
        out.append(cls(**{f.name: _value(data[f.name], f"{w}.{f.name}", f) for f in fields(cls) if f.name in data}))
    return out


def _resolve_world(world: str, base: Path | None, where: str):
    """Load the world (built-in name or path) and return (string to pass on, World)."""
    from marsupial_core.world import WorldFileError, load_world

    candidate = Path(world)
    if base is not None and not candidate.is_absolute() and candidate.suffix in (".yaml", ".yml"):
        candidate = base / candidate
        world = str(candidate)
    try:
        return world, load_world(world)
    except WorldFileError as exc:
        raise MissionError(f"{where}: {exc}") from exc


def parse_mission(data: Any, source: str = "<mission>", base_dir: Path | None = None,
                  check_world: bool = True, _team: bool = False) -> Mission:
    """Validate a parsed YAML mapping and build a :class:`Mission`.

    Args:
        data: the object ``yaml.safe_load`` returned.
        source: file name used in error messages.
        base_dir: folder that relative world paths are resolved against.
        check_world: load the world file and check waypoints and map-frame targets against its
            bounds.

    Raises:
        MissionError: naming ``source`` and the field that is wrong.
    """
    if not isinstance(data, dict):
        raise MissionError(f"{source}: top level must be a mapping, got {type(data).__name__}")
    if "teams" in data:
        return _parse_teams(data, source, base_dir, check_world)
    data = _mapping(data, source, set(TOP_LEVEL) | set(SECTIONS), set(REQUIRED))
    s = f"{source}: "
    mf = Mission.__dataclass_fields__
    top = {k: _value(data[k], f"{s}{k}", mf[k]) for k in TOP_LEVEL if k in data and k != "world"}
    world = data["world"]
    if not isinstance(world, str) or not world.strip():
        raise MissionError(f"{s}world: expected a world name or a path, got {world!r}")
    duration = top["duration"]
    settle_time = top.get("settle_time", mf["settle_time"].default)
    if settle_time >= duration:
        raise MissionError(f"{s}settle_time: {settle_time} s must be shorter than the duration {duration} s")

    sections: dict[str, dict[str, Any]] = {}
    raw_sections: dict[str, dict] = {}
    for key, cls in SECTIONS.items():
        if cls is UavSettings:   # with its lists: below
            continue
        sections[key], raw_sections[key] = _section(data.get(key), f"{s}{key}", cls,
                                                    skip=("route", "start") if cls is UgvSettings else ())
    sim = SimSettings(**sections["sim"])
    for fast, slow in (("physics_rate", "control_rate"), ("control_rate", "sensor_rate")):
        ratio = getattr(sim, fast) / getattr(sim, slow)
        if ratio < 1 or abs(ratio - round(ratio)) > 1e-9:
            raise MissionError(f"{s}sim.{slow}: {getattr(sim, slow)} Hz must divide {fast} "
                               f"{getattr(sim, fast)} Hz")

    route_raw = raw_sections["ugv"].get("route", []) or []
    if not isinstance(route_raw, list):
        raise MissionError(f"{s}ugv.route: expected a list of {{x, y}} waypoints")
    if len(route_raw) > MAX_ITEMS:
        raise MissionError(f"{s}ugv.route: at most {MAX_ITEMS} waypoints, got {len(route_raw)}")
    route = []
    for i, wp in enumerate(route_raw):
        where = f"{s}ugv.route[{i}]"
        wp = _mapping(wp, where, {"x", "y"}, {"x", "y"})
        route.append((validate.number(wp["x"], f"{where}.x", error=MissionError),
                      validate.number(wp["y"], f"{where}.y", error=MissionError)))
    start_raw = raw_sections["ugv"].get("start")
    ugv_start = None
    if start_raw is not None and not _team:
        raise MissionError(f"{s}ugv.start: only a team of a `teams:` file has its own start; a single-team "
                           f"mission starts at the world's ugv_start (give the start in a world file, or "
                           f"write the mission as `teams:` with one team)")
    if start_raw is not None:
        ugv_start = tuple(validate.vector(start_raw, f"{s}ugv.start", 3, error=MissionError))
        for k, bound in ((0, MAX_COORD), (1, MAX_COORD), (2, 10.0)):
            if abs(ugv_start[k]) > bound:
                raise MissionError(f"{s}ugv.start[{k}]: expected a number in [-{bound:g}, {bound:g}], "
                                   f"got {ugv_start[k]!r}")
    ugv = UgvSettings(route=tuple(route), start=ugv_start, **sections["ugv"])

    uav_raw = _mapping(data["uav"], f"{s}uav", {f.name for f in fields(UavSettings)} | {"targets", "goals"},
                       {"targets"})
    uav = UavSettings(**{k: _value(uav_raw[k], f"{s}uav.{k}", UavSettings.__dataclass_fields__[k])
                         for k in UavSettings.__dataclass_fields__ if k in uav_raw})
    if not isinstance(uav_raw["targets"], list) or not uav_raw["targets"]:
        raise MissionError(f"{s}uav.targets: expected a non-empty list")
    for key in ("targets", "goals"):
        if isinstance(uav_raw.get(key), list) and len(uav_raw[key]) > MAX_ITEMS:
            raise MissionError(f"{s}uav.{key}: at most {MAX_ITEMS}, got {len(uav_raw[key])}")
    targets = _items(uav_raw["targets"], f"{s}uav.targets", UavTarget, "{t, position, frame} targets")
    for i, tg in enumerate(targets):
        where = f"{s}uav.targets[{i}]"
        if i == 0 and tg.t != 0.0:
            raise MissionError(f"{where}.t: the first target must start at t = 0, got {tg.t}")
        if i and tg.t <= targets[i - 1].t:
            raise MissionError(f"{where}.t: must be greater than the previous target's t "
                               f"({targets[i - 1].t}), got {tg.t}")
        if tg.t >= duration:
            raise MissionError(f"{where}.t: {tg.t} s is not before the mission's duration {duration} s")
        if tg.frame == "reel" and tg.position[2] <= 0.0:
            raise MissionError(f"{where}.position[2]: a reel-frame target must be above the reel (> 0), "
                               f"got {tg.position[2]}")
    goals = _items(uav_raw.get("goals", []) or [], f"{s}uav.goals", UavGoal, "{t, position, frame} goals")
    target_times = {tg.t for tg in targets}
    for i, g in enumerate(goals):
        where = f"{s}uav.goals[{i}]"
        if i and g.t <= goals[i - 1].t:
            raise MissionError(f"{where}.t: must be greater than the previous goal's t ({goals[i - 1].t}), got {g.t}")
        if g.t >= duration:
            raise MissionError(f"{where}.t: {g.t} s is not before the mission's duration {duration} s")
        if g.t in target_times:
            raise MissionError(f"{where}.t: {g.t} s is also a target's t; a goal and a target cannot start together")
        if g.frame == "reel" and g.position[2] <= 0.0:
            raise MissionError(f"{where}.position[2]: a reel-frame goal must be above the reel (> 0), got {g.position[2]}")
    planner = PlannerSettings(**sections["planner"])
    from tether_planner.ompl_setup import PLANNER_NAMES

    if planner.planner not in PLANNER_NAMES:
        raise MissionError(f"{s}planner.planner: unknown planner {planner.planner!r}; known: "
                           f"{', '.join(PLANNER_NAMES)}")
    spool = spool_capacity()
    if planner.max_tether_length > spool:
        raise MissionError(f"{s}planner.max_tether_length: {planner.max_tether_length:g} m is more than the "
                           f"sim's spool holds ({spool:g} m)")
    if goals and route and planner.kind != "uav":
        raise MissionError(f"{s}ugv.route: cannot be combined with uav.goals when planner.kind is "
                           f"{planner.kind!r} (the planner moves the UGV); leave the route empty, or plan "
                           f"with kind 'uav' (the UGV parks while each goal is planned and flown)")

    if check_world:
        world, w = _resolve_world(world, base_dir, f"{s}world")
        lo, hi = w.bounds_min, w.bounds_max
        if ugv_start is not None and not (lo[0] <= ugv_start[0] <= hi[0] and lo[1] <= ugv_start[1] <= hi[1]):
            raise MissionError(f"{s}ugv.start: ({ugv_start[0]}, {ugv_start[1]}) is outside world {w.name!r} "
                               f"bounds x {lo[0]}..{hi[0]}, y {lo[1]}..{hi[1]}")
        for i, (x, y) in enumerate(route):
            if not (lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1]):
                raise MissionError(f"{s}ugv.route[{i}]: ({x}, {y}) is outside world {w.name!r} bounds "
                                   f"x {lo[0]}..{hi[0]}, y {lo[1]}..{hi[1]}")
        for kind, items in (("targets", targets), ("goals", goals)):
            for i, tgt in enumerate(items):
                if tgt.frame == "map" and not all(lo[k] <= tgt.position[k] <= hi[k] for k in range(3)):
                    raise MissionError(f"{s}uav.{kind}[{i}].position: {list(tgt.position)} is outside world "
                                       f"{w.name!r} bounds {list(lo)}..{list(hi)}")

    tether = TetherSettings(**sections["tether"])
    mount = ReelMountSettings(**sections["reel_mount"])
    _check_reach(s, targets, goals, route, tether, mount, planner, spool,
                 w if check_world else None, ugv_start)

    return Mission(world=world, **top, sim=sim, noise=NoiseSettings(**sections["noise"]),
                   wind=WindSettings(**sections["wind"]), localizer=LocalizerSettings(**sections["localizer"]),
                   reel_mount=mount, ugv=ugv, targets=tuple(targets),
                   tether=tether, limits=Limits(**sections["limits"]), source=source,
                   goals=tuple(goals), closed_loop=bool(uav.closed_loop or goals), uav_max_speed=uav.max_speed,
                   planner=planner, navigation=NavigationSettings(**sections["navigation"]),
                   expect=ExpectSettings(**sections["expect"]))


def _parse_teams(data: dict, source: str, base_dir: Path | None, check_world: bool) -> Mission:
    """A file with ``teams``: the shared keys at the top, each team's sections in its item; every
    team is validated as a single-team mission of its own (messages say ``team 'team1': ...``)."""
    import re

    shared = set(TOP_LEVEL) | (set(SECTIONS) - set(TEAM_SECTIONS))
    misplaced = sorted(k for k in data if k in TEAM_SECTIONS)
    if misplaced:
        raise MissionError(f"{source}: {misplaced[0]}: with teams, each team has its own {misplaced[0]} section "
                           f"(teams[].{misplaced[0]}); the top level holds only {', '.join(sorted(shared))}")
    data = _mapping(data, source, shared | {"teams"}, {"name", "world", "duration", "teams"})
    items = data["teams"]
    if not isinstance(items, list) or not items:
        raise MissionError(f"{source}: teams: expected a non-empty list of teams")
    if len(items) > MAX_TEAMS:
        raise MissionError(f"{source}: teams: at most {MAX_TEAMS} teams, got {len(items)}")
    common = {k: v for k, v in data.items() if k != "teams"}
    views: list[Mission] = []
    for i, item in enumerate(items):
        where = f"{source}: teams[{i}]"
        item = _mapping(item, where, {"name", *TEAM_SECTIONS}, {"name", "uav"})
        name = item["name"]
        if not isinstance(name, str) or not re.match(TEAM_NAME, name) or len(name) > 64:
            raise MissionError(f"{where}.name: expected a ROS name: a letter, then letters, digits or '_' "
                               f"(at most 64), got {name!r}")
        if any(v.team == name for v in views):
            raise MissionError(f"{where}.name: {name!r} is used by an earlier team")
        ugv_item = item.get("ugv")
        if i > 0 and (ugv_item is None or (isinstance(ugv_item, dict) and ugv_item.get("start") is None)):
            raise MissionError(f"{source}: team {name!r}: ugv.start: required [x, y, yaw] for every team but "
                               f"the first (the first may start at the world's ugv_start)")
        team_data = {**common, **{k: v for k, v in item.items() if k != "name"}}
        view = parse_mission(team_data, f"{source}: team {name!r}", base_dir, check_world, _team=True)
        views.append(replace(view, team=name, source=source))
    starts = [v.ugv_start() if check_world or v.ugv.start is not None else None for v in views]
    for i, a in enumerate(starts):
        for j in range(i):
            b = starts[j]
            if a is not None and b is not None and math.hypot(a[0] - b[0], a[1] - b[1]) < MIN_TEAM_SEPARATION:
                raise MissionError(f"{source}: team {views[i].team!r}: ugv.start: ({a[0]:g}, {a[1]:g}) is "
                                   f"{math.hypot(a[0] - b[0], a[1] - b[1]):.2f} m from team {views[j].team!r}'s "
                                   f"start; the UGVs need {MIN_TEAM_SEPARATION:g} m")
    return replace(views[0], team="", teams=tuple(views))


def spool_capacity() -> float:
    """The longest tether the sim's reel pays out [m] (its spool capacity)."""
    return spool_range()[1]


def spool_range() -> tuple[float, float]:
    """The shortest and longest paid-out length the sim's reel allows [m]."""
    from marsupial_sim.config import SimConfig

    t = SimConfig().tether
    return float(t.min_length_m), float(t.max_length_m)


def _check_reach(s: str, targets, goals, route, tether: TetherSettings, mount: ReelMountSettings,
                 planner: PlannerSettings, spool: float, world, ugv_start=None) -> None:
    """Targets and goals the tether can reach, and inside the world: what would otherwise fail
    only at run time (a target 30 m out on a 6 m spool, a reel-frame target outside the room).

    A reel-frame point is checked exactly (the commanded length of the length mode included);
    a map/odom point of a mission without planned goals against the UGV's route (its start and
    waypoints: the reel is somewhere on it); a planned goal only by its height above the reel
    (the planner may move the UGV anywhere) against ``planner.max_tether_length``."""
    import numpy as np

    from marsupial_core import frames
    from marsupial_core import transforms as tf

    def length_for(p_reel) -> tuple[float, float]:
        chord = float(np.linalg.norm(frames.attachment_from_centre(np.asarray(p_reel, dtype=float))))
        if tether.mode == "length":
            return chord, chord * (1.0 + tether.slack) + tether.extra
        return chord, chord

    start = ugv_start if ugv_start is not None else (
        world.ugv_start.as_tuple() if world is not None else (0.0, 0.0, 0.0))
    base_start = frames.odom_in_map(start)
    m_tq = frames.reel_mount(mount.xyz, mount.rpy)
    reel_start = tf.compose(*base_start, *m_tq)
    stays = not route and not goals   # the UGV never moves: every point's map position is known
    path_xy = [np.array(start[:2])] + [np.array(wp, dtype=float) for wp in route]
    reel_z = float(mount.xyz[2])
    mount_xy = float(np.hypot(mount.xyz[0], mount.xyz[1]))

    def best_chord_on_route(p_map) -> float:
        p = np.asarray(p_map, dtype=float)
        d_xy = min(_dist_to_segment(p[:2], a, b) for a, b in zip(path_xy, path_xy[1:] + path_xy[-1:]))
        return float(np.hypot(max(0.0, d_xy - mount_xy), p[2] - reel_z)) - float(
            np.linalg.norm(frames.UAV_TETHER_ATTACHMENT))

    def in_world(p_map, where: str, what: str) -> None:
        if world is None:
            return
        lo, hi = world.bounds_min, world.bounds_max
        if not all(lo[k] <= p_map[k] <= hi[k] for k in range(3)):
            raise MissionError(f"{where}.position: {what} at map {[round(float(v), 3) for v in p_map]}, outside "
                               f"world {world.name!r} bounds {list(lo)}..{list(hi)}")

    for i, tg in enumerate(targets):
        where = f"{s}uav.targets[{i}]"
        if tg.frame == "reel":
            chord, cmd = length_for(tg.position)
            if cmd > spool or chord > spool:
                raise MissionError(f"{where}.position: out of tether reach: {chord:.2f} m from the reel"
                                   + (f" (commanded length {cmd:.2f} m)" if tether.mode == "length" else "")
                                   + f", the sim's spool holds {spool:g} m")
            if stays or i == 0:
                in_world(tf.transform_point(*reel_start, np.asarray(tg.position)), where,
                         "with the UGV at its start" if i == 0 else "with the UGV parked")
            continue
        p_map = np.asarray(tg.position, dtype=float)
        if tg.frame == "odom":
            p_map = tf.transform_point(*base_start, p_map)
            in_world(p_map, where, "the odom-frame target")
        if goals:
            continue   # the planner moves the UGV: where it stands is not known here
        best = best_chord_on_route(p_map)
        if best > spool:
            raise MissionError(f"{where}.position: out of tether reach: at least {best:.2f} m from the reel "
                               f"anywhere on the UGV's route, the sim's spool holds {spool:g} m")
    # the run starts in hover at the first target, on the length the launcher pays out for it
    # (launcher.initial_uav_state): the sim's reel must allow that length
    first = targets[0]
    p0 = np.asarray(first.position, dtype=float)
    if first.frame == "map":
        p0 = tf.transform_point(*tf.invert(*reel_start), p0)
    elif first.frame == "odom":
        p0 = tf.transform_point(*tf.invert(*m_tq), p0)
    chord0, cmd0 = length_for(p0)
    length0 = max(cmd0, chord0 + 1e-3)
    lo_len = spool_range()[0]
    if not lo_len <= length0 <= spool:
        raise MissionError(f"{s}uav.targets[0].position: the start needs {length0:.2f} m of tether (the UAV "
                           f"starts in hover there); the sim's reel pays out {lo_len:g}..{spool:g} m")
    for i, g in enumerate(goals):
        where = f"{s}uav.goals[{i}]"
        reach = planner.max_tether_length
        if g.frame == "reel":
            chord, _ = length_for(g.position)
            if chord > reach:
                raise MissionError(f"{where}.position: out of tether reach: {chord:.2f} m from the reel, "
                                   f"planner.max_tether_length is {reach:g} m")
            continue
        p_map = np.asarray(g.position, dtype=float)
        if g.frame == "odom":
            p_map = tf.transform_point(*base_start, p_map)
            in_world(p_map, where, "the odom-frame goal")
        rise = float(p_map[2]) - reel_z - float(np.linalg.norm(frames.UAV_TETHER_ATTACHMENT))
        if rise > reach:
            raise MissionError(f"{where}.position: out of tether reach: {rise:.2f} m above the reel, "
                               f"planner.max_tether_length is {reach:g} m")


def _dist_to_segment(p, a, b) -> float:
    import numpy as np

    ab = b - a
    n2 = float(ab @ ab)
    t = 0.0 if n2 == 0.0 else min(1.0, max(0.0, float((p - a) @ ab) / n2))
    return float(np.linalg.norm(p - (a + t * ab)))


# --------------------------------------------------------------------------- the docs table


def _fmt_default(f: Field) -> str:
    if f.default is MISSING:
        return "required"
    if f.default is None:
        return "`null`"
    if isinstance(f.default, str):
        return f"`{f.default}`" if f.default else "`\"\"`"
    if isinstance(f.default, bool):
        return f"`{str(f.default).lower()}`"
    if isinstance(f.default, tuple):
        return f"`{list(f.default)}`"
    return f"`{f.default:g}`" if isinstance(f.default, float) else f"`{f.default}`"


def _allowed(f: Field) -> str:
    md = f.metadata
    if md.get("choices"):
        return " \\| ".join(md["choices"])
    low, high = md.get("low"), md.get("high")
    parts = [{"positive": "> 0", "nonneg": ">= 0", "name": "non-empty"}.get(md.get("check") or "", "")]

    if low is not None:
        parts = [f">= {_fmt(low)}"]
    if high is not None:
        vector = f.default is MISSING and "tuple" in str(f.type) or isinstance(f.default, tuple)
        parts.append(f"\\|each\\| <= {_fmt(high)}" if vector else f"<= {_fmt(high)}")
    text = ", ".join(p for p in parts if p)
    return f"null or {text}" if md.get("optional") else text


def schema_rows() -> list[tuple[str, str, str, str, str]]:
    """``(key, default, unit, allowed, meaning)`` of every field of a mission file, from the
    dataclasses (the one source of the defaults and units)."""
    rows = []
    mf = Mission.__dataclass_fields__
    for key in TOP_LEVEL:
        f = mf[key]
        rows.append((key, _fmt_default(f), f.metadata["unit"], _allowed(f), f.metadata["doc"]))
    for section, cls in SECTIONS.items():
        for f in fields(cls):
            rows.append((f"{section}.{f.name}", _fmt_default(f), f.metadata.get("unit", ""), _allowed(f),
                         f.metadata.get("doc", "")))
        if cls is UavSettings:
            for lst, item in (("targets", UavTarget), ("goals", UavGoal)):
                for f in fields(item):
                    rows.append((f"uav.{lst}[].{f.name}", _fmt_default(f), f.metadata["unit"], _allowed(f),
                                 f.metadata["doc"]))
    rows.append(("teams", "`null`", "", f"1..{MAX_TEAMS} items",
                 "several teams in one world: each item has `name` and its own " +
                 ", ".join(f"`{k}`" for k in TEAM_SECTIONS) + " sections (as above; then not at the top "
                 "level); every other key is shared"))
    rows.append(("teams[].name", "required", "", "a letter, then letters, digits, `_`; unique",
                 "the team's ROS namespace (`/team1`) and frame prefix (`team1/`)"))
    return rows


def schema_markdown() -> str:
    """The mission file schema as a Markdown table (generated from the dataclasses)."""
    lines = ["| key | default | unit | allowed | meaning |", "|---|---|---|---|---|"]
    lines += [f"| `{k}` | {d} | {u} | {a} | {m} |" for k, d, u, a, m in schema_rows()]
    return "\n".join(lines)


# --------------------------------------------------------------------------- files


def builtin_mission_names() -> list[str]:
    """Names of the missions shipped in ``marsupial/missions`` (without ``.yaml``)."""
    folder = resources.files("marsupial") / "missions"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".yaml"))


def load_mission(name_or_path: str | Path, check_world: bool = True) -> Mission:
    """Load and fully validate a mission by built-in name (``"short_hover"``) or by path.

    Raises:
        MissionError: unreadable, unparsable or invalid file, or unknown built-in name.
    """
    path = Path(name_or_path)
    base_dir: Path | None
    if path.suffix in (".yaml", ".yml") or path.exists():
        source = str(path)
        base_dir = path.parent
        try:
            if path.is_file() and path.stat().st_size > validate.MAX_YAML_BYTES:
                raise MissionError(f"{source}: {path.stat().st_size} bytes; a mission file over "
                                   f"{validate.MAX_YAML_BYTES} bytes is refused")
            text = path.read_bytes()
        except OSError as exc:
            raise MissionError(f"{source}: cannot read: {exc.strerror or exc}") from exc
    else:
        resource = resources.files("marsupial") / "missions" / f"{name_or_path}.yaml"
        if not resource.is_file():
            raise MissionError(f"unknown mission {str(name_or_path)!r}; built-in: {builtin_mission_names()}")
        source = f"{name_or_path}.yaml"
        base_dir = None
        text = resource.read_bytes()
    data = validate.load_yaml(text, source, error=MissionError)
    return parse_mission(data, source, base_dir, check_world=check_world)


def read_mission_text(name_or_path: str | Path) -> str:
    """The text of a mission file (by path or built-in name), as :func:`load_mission` reads it
    (UTF-8). Raises MissionError."""
    path = Path(name_or_path)
    try:
        if path.suffix in (".yaml", ".yml") or path.exists():
            data = path.read_bytes()
        else:
            data = (resources.files("marsupial") / "missions" / f"{name_or_path}.yaml").read_bytes()
        return data.decode("utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise MissionError(f"{name_or_path}: cannot read: {exc}") from exc


def safe_folder_name(name: str, max_chars: int = 64) -> str:
    """``name`` as one safe path component: letters, digits, ``.``, ``_`` and ``-`` kept, every
    other run of characters (``/``, ``..``, spaces, control characters) one ``_``, no leading dot
    or dash, at most ``max_chars``; ``mission`` when nothing is left. So a mission named
    ``/etc`` or ``../..`` writes under the output root, never outside it."""
    import re

    out = re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("._-")[:max_chars].rstrip("._-")
    return out or "mission"


if __name__ == "__main__":  # python -m marsupial.mission: print the schema table
    sys.stdout.write(schema_markdown() + "\n")
