"""Mission files: what ``marsupial mission run`` executes, validated fully before anything starts.

A mission is a YAML mapping. All lengths in metres, angles in radians, times in seconds of
simulated time, rates in Hz. Unknown fields are errors (a typo must not be silently ignored).

Schema::

    name: short_hover                 # required, short identifier
    description: free text            # optional
    world: studio                     # required: built-in world name or a path to a world YAML
                                      #   (relative paths are relative to the mission file)
    duration: 12.0                    # required, > 0 [s sim time]; the mission ends then
    seed: 0                           # optional int (default 0): sensor-noise seed of the sim
    settle_time: 2.0                  # optional, >= 0 [s]: summary.json also gives error statistics
                                      #   for readings after this time (the start-up transient excluded)
    sim:                              # optional
      physics_rate: 240.0             #   physics steps per simulated second [Hz] (default 240)
      control_rate: 60.0              #   sim step = UAV control period; /clock rate [Hz] (default 60);
                                      #   must divide physics_rate
      sensor_rate: 30.0               #   tether / IMU / wheel / ground-truth publish rate [Hz] (30);
                                      #   must divide control_rate
    noise:                            # optional, 1-sigma sensor noise of the sim; the localizer is
      length: 0.001                   #   given the same figures as its noise model. Reel encoder [m]
      angle: 0.005                    #   tether elevation and azimuth [rad]
      tension: 0.02                   #   reel tension [N]
      attitude: 0.0035                #   IMU orientation, per axis [rad]
    wind:                             # optional: gusts on the UAV (default: none)
      mean: [0.0, 0.0, 0.0]           #   steady wind in map [m/s]
      turbulence: 0.0                 #   turbulence std per axis [m/s]
    localizer:                        # optional
      method: catenary                #   straight | paper | catenary (default catenary)
      max_skew: 0.05                  #   max stamp difference when pairing tether and IMU [s]
      stale_timeout: 0.5              #   input older than this -> diagnostic, no pose [s]
    reel_mount:                       # optional: base_link -> reel transform (default below)
      xyz: [0.0, 0.0, 0.45]           #   [m]
      rpy: [0.0, 0.0, 0.0]            #   [rad]
    ugv:                              # optional
      max_speed: 0.2                  #   [m/s] (default 0.2)
      max_turn_rate: 0.8              #   [rad/s] (default 0.8)
      route:                          #   waypoints in ``map``, driven in order (default: stay)
        - {x: 0.4, y: 0.0}
    uav:                              # required
      targets:                        #   at least one; each held until the next one's ``t``
        - t: 0.0                      #   start time [s], strictly increasing, first must be 0
          position: [0.6, 0.0, 1.0]   #   set point [m]
          frame: reel                 #   map | odom | reel (default reel: moves with the carrier)
      goals:                          #   optional: PLANNED goals. At ``t`` the executor publishes the
        - t: 3.0                      #   goal on /uav/goal; the planner node plans (tether-aware OMPL),
          position: [2.6, -0.3, 1.5]  #   the navigation node flies /uav/path, drives /ugv/path and
          frame: map                  #   commands the reel; held until the next target or goal.
                                      #   ``t`` > 0, strictly increasing, distinct from every target's
                                      #   ``t``; frame map | odom | reel (reel: relative to the reel
                                      #   when the goal is sent). With ``planner.kind: marsupial``
                                      #   the planner moves the UGV: ``ugv.route`` must be empty;
                                      #   with ``kind: uav`` the route is driven while targets are
                                      #   active and the UGV parks while a goal is active.
      closed_loop: false              #   position loop closed on /uav/pose (the localizer's estimate)
                                      #   by the navigation node instead of the sim's own controller
                                      #   on ground truth; forced true when ``goals`` are given
      max_speed: 0.3                  #   [m/s] > 0: the set point moves toward a new target at most
                                      #   this fast (no jumps: a jump yanks the tether)
    planner:                          # optional: the planner node (used with ``uav.goals``)
      planner: RRTConnect             #   OMPL planner by name (see tether_planner)
      kind: marsupial                 #   marsupial (UGV and UAV planned) | uav (UGV parked)
      time_budget: 1.0                #   [s wall] per attempt, > 0
      max_tether_length: 6.0          #   [m] > 0 (the sim's spool holds 6 m)
      slack: 0.05                     #   planned tether slack fraction, >= 0 (length schedule)
      clearance: 0.05                 #   [m] >= 0
      retries: 2                      #   re-plans after a failed attempt (int >= 0)
      answer_timeout: 30.0            #   [s sim] > 0: no answer from the planner by then = failure
    navigation:                       # optional: the navigation node (closed loop / goals)
      ki: 0.4                         #   set-point correction integral gain [1/s], >= 0
      cruise_speed: 0.25              #   carrot speed along /uav/path [m/s], > 0
      lookahead: 0.5                  #   UGV pure-pursuit look-ahead [m], > 0
      goal_tolerance: 0.3             #   [m] > 0: the UAV "reached" a goal within this (summary)
    tether:                           # optional: how the executor commands the reel
      mode: length                    #   length: /tether/length_cmd = |reel->attachment at target|
                                      #     * (1 + slack) + extra
                                      #   tension: /tether/tension_cmd = tension (constant-tension winch)
      slack: 0.0                      #   fraction (default 0), >= 0
      extra: 0.0                      #   [m] (default 0)
      tension: 0.5                    #   [N] set point of the tension mode (default 0.5), > 0
      winch_gain: 0.0                 #   [m/s/N] >= 0: tension-mode pay-out speed per newton above
                                      #     the set point (0 = the sim's 0.2); the winch reels a slack
                                      #     tether in at gain x tension at most
    limits:                           # optional: launcher bounds
      startup_timeout: 60.0           #   wall seconds for every node to come up (default 60)
      wall_timeout: 0.0               #   wall seconds for the whole run; 0 = automatic

A malformed file raises :class:`MissionError` whose message names the file and the field
(``short_hover.yaml: uav.targets[1].position[2]: expected a finite number, got 'x'``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from marsupial_core import validate

METHODS = ("straight", "paper", "catenary")
TARGET_FRAMES = ("map", "odom", "reel")
TETHER_MODES = ("length", "tension")
PLAN_KINDS = ("marsupial", "uav")


class MissionError(ValueError):
    """A mission file that cannot be run; the message names the file and the offending field."""


@dataclass(frozen=True)
class SimSettings:
    """Simulation rates [Hz]: physics, control (one sim step, one /clock tick), sensors."""

    physics_rate: float = 240.0
    control_rate: float = 60.0
    sensor_rate: float = 30.0


@dataclass(frozen=True)
class NoiseSettings:
    """1-sigma sensor noise: reel ``length`` [m], tether ``angle`` [rad], ``tension`` [N],
    IMU ``attitude`` [rad] (defaults: the sim's)."""

    length: float = 0.001
    angle: float = 0.005
    tension: float = 0.02
    attitude: float = 0.0035


@dataclass(frozen=True)
class WindSettings:
    """Gusts on the UAV: steady ``mean`` wind in map [m/s], ``turbulence`` std [m/s]."""

    mean: tuple[float, float, float] = (0.0, 0.0, 0.0)
    turbulence: float = 0.0

    @property
    def enabled(self) -> bool:
        return any(v != 0.0 for v in self.mean) or self.turbulence > 0.0


@dataclass(frozen=True)
class LocalizerSettings:
    """Localizer node settings: ``method``, pairing ``max_skew`` [s], ``stale_timeout`` [s]."""

    method: str = "catenary"
    max_skew: float = 0.05
    stale_timeout: float = 0.5


@dataclass(frozen=True)
class ReelMountSettings:
    """``base_link`` -> ``reel`` transform: ``xyz`` [m], ``rpy`` [rad]."""

    xyz: tuple[float, float, float] = (0.0, 0.0, 0.45)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class UgvSettings:
    """Carrier route (``map`` waypoints [m]) and speed limits [m/s], [rad/s]."""

    route: tuple[tuple[float, float], ...] = ()
    max_speed: float = 0.2
    max_turn_rate: float = 0.8


@dataclass(frozen=True)
class UavTarget:
    """A UAV position set point held from ``t`` [s] on, in ``frame`` (map | odom | reel) [m]."""

    t: float
    position: tuple[float, float, float]
    frame: str = "reel"


@dataclass(frozen=True)
class UavGoal:
    """A planned UAV goal sent on ``/uav/goal`` at ``t`` [s], in ``frame`` (map | odom | reel) [m]."""

    t: float
    position: tuple[float, float, float]
    frame: str = "map"


@dataclass(frozen=True)
class PlannerSettings:
    """The planner node: OMPL ``planner`` name, ``kind``, ``time_budget`` [s wall],
    ``max_tether_length`` [m], ``slack`` [-], ``clearance`` [m], ``retries`` after a failure,
    ``answer_timeout`` [s sim]."""

    planner: str = "RRTConnect"
    kind: str = "marsupial"
    time_budget: float = 1.0
    max_tether_length: float = 6.0
    slack: float = 0.05
    clearance: float = 0.05
    retries: int = 2
    answer_timeout: float = 30.0


@dataclass(frozen=True)
class NavigationSettings:
    """The navigation node: set-point ``ki`` [1/s], ``cruise_speed`` along /uav/path [m/s],
    UGV ``lookahead`` [m], ``goal_tolerance`` [m] (reached-goal check of the summary)."""

    ki: float = 0.4
    cruise_speed: float = 0.25
    lookahead: float = 0.5
    goal_tolerance: float = 0.3


@dataclass(frozen=True)
class TetherSettings:
    """Reel command policy: ``length = |reel -> target| * (1 + slack) + extra`` [m] in ``length``
    mode, a constant ``tension`` [N] in ``tension`` mode."""

    mode: str = "length"
    slack: float = 0.0
    extra: float = 0.0
    tension: float = 0.5
    winch_gain: float = 0.0


@dataclass(frozen=True)
class Limits:
    """Launcher bounds in wall-clock seconds (``wall_timeout`` 0 = automatic)."""

    startup_timeout: float = 60.0
    wall_timeout: float = 0.0


@dataclass(frozen=True)
class Mission:
    """A validated mission (see the module docstring for the file schema)."""

    name: str
    world: str
    duration: float
    targets: tuple[UavTarget, ...]
    description: str = ""
    seed: int = 0
    settle_time: float = 2.0
    sim: SimSettings = field(default_factory=SimSettings)
    noise: NoiseSettings = field(default_factory=NoiseSettings)
    wind: WindSettings = field(default_factory=WindSettings)
    localizer: LocalizerSettings = field(default_factory=LocalizerSettings)
    reel_mount: ReelMountSettings = field(default_factory=ReelMountSettings)
    ugv: UgvSettings = field(default_factory=UgvSettings)
    tether: TetherSettings = field(default_factory=TetherSettings)
    limits: Limits = field(default_factory=Limits)
    source: str = ""
    goals: tuple[UavGoal, ...] = ()
    closed_loop: bool = False
    uav_max_speed: float = 0.3
    planner: PlannerSettings = field(default_factory=PlannerSettings)
    navigation: NavigationSettings = field(default_factory=NavigationSettings)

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


# --------------------------------------------------------------------------- validation helpers


def _number(value: Any, where: str, *, positive: bool = False, nonneg: bool = False) -> float:
    return validate.number(value, where, positive=positive, nonneg=nonneg, error=MissionError)


def _vec(value: Any, where: str, n: int) -> tuple[float, ...]:
    return validate.vector(value, where, n, error=MissionError)


def _mapping(value: Any, where: str, known: set[str], required: set[str] = frozenset()) -> dict:
    return validate.mapping(value, where, known, required, error=MissionError)


def _numbers_section(raw: Any, where: str, cls: type, *, positive: bool = False,
                     nonneg: bool = False) -> Any:
    defaults = cls()
    known = set(defaults.__dataclass_fields__)
    data = _mapping(raw, where, known)
    return cls(**{k: _number(v, f"{where}.{k}", positive=positive, nonneg=nonneg) for k, v in data.items()})


def _choice(value: Any, where: str, options: tuple[str, ...]) -> str:
    return validate.choice(value, where, options, error=MissionError)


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
                  check_world: bool = True) -> Mission:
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
    top = {"name", "description", "world", "duration", "seed", "settle_time", "sim", "noise", "wind", "localizer",
           "reel_mount", "ugv", "uav", "tether", "limits", "planner", "navigation"}
    if not isinstance(data, dict):
        raise MissionError(f"{source}: top level must be a mapping, got {type(data).__name__}")
    data = _mapping(data, source, top, {"name", "world", "duration", "uav"})
    s = f"{source}: "

    name = data["name"]
    if not isinstance(name, str) or not name.strip():
        raise MissionError(f"{s}name: required non-empty string")
    description = data.get("description", "") or ""
    if not isinstance(description, str):
        raise MissionError(f"{s}description: expected a string")
    world = data["world"]
    if not isinstance(world, str) or not world.strip():
        raise MissionError(f"{s}world: expected a world name or a path, got {world!r}")
    duration = _number(data["duration"], f"{s}duration", positive=True)
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise MissionError(f"{s}seed: expected a non-negative integer, got {seed!r}")

    settle_time = _number(data.get("settle_time", 2.0), f"{s}settle_time", nonneg=True)
    if settle_time >= duration:
        raise MissionError(f"{s}settle_time: {settle_time} s must be shorter than the duration {duration} s")
    sim = _numbers_section(data.get("sim"), f"{s}sim", SimSettings, positive=True)
    for fast, slow in (("physics_rate", "control_rate"), ("control_rate", "sensor_rate")):
        ratio = getattr(sim, fast) / getattr(sim, slow)
        if ratio < 1 or abs(ratio - round(ratio)) > 1e-9:
            raise MissionError(f"{s}sim.{slow}: {getattr(sim, slow)} Hz must divide {fast} "
                               f"{getattr(sim, fast)} Hz")
    noise = _numbers_section(data.get("noise"), f"{s}noise", NoiseSettings, nonneg=True)
    wind_raw = _mapping(data.get("wind"), f"{s}wind", {"mean", "turbulence"})
    wind = WindSettings(mean=_vec(wind_raw.get("mean", [0.0, 0.0, 0.0]), f"{s}wind.mean", 3),
                        turbulence=_number(wind_raw.get("turbulence", 0.0), f"{s}wind.turbulence",
                                           nonneg=True))

    loc_raw = _mapping(data.get("localizer"), f"{s}localizer", {"method", "max_skew", "stale_timeout"})
    localizer = LocalizerSettings(
        method=_choice(loc_raw.get("method", "catenary"), f"{s}localizer.method", METHODS),
        max_skew=_number(loc_raw.get("max_skew", 0.05), f"{s}localizer.max_skew", positive=True),
        stale_timeout=_number(loc_raw.get("stale_timeout", 0.5), f"{s}localizer.stale_timeout",
                              positive=True),
    )

    mount_raw = _mapping(data.get("reel_mount"), f"{s}reel_mount", {"xyz", "rpy"})
    reel_mount = ReelMountSettings(
        xyz=_vec(mount_raw.get("xyz", [0.0, 0.0, 0.45]), f"{s}reel_mount.xyz", 3),
        rpy=_vec(mount_raw.get("rpy", [0.0, 0.0, 0.0]), f"{s}reel_mount.rpy", 3),
    )

    ugv_raw = _mapping(data.get("ugv"), f"{s}ugv", {"route", "max_speed", "max_turn_rate"})
    route_raw = ugv_raw.get("route", []) or []
    if not isinstance(route_raw, list):
        raise MissionError(f"{s}ugv.route: expected a list of {{x, y}} waypoints")
    route = []
    for i, wp in enumerate(route_raw):
        where = f"{s}ugv.route[{i}]"
        wp = _mapping(wp, where, {"x", "y"}, {"x", "y"})
        route.append((_number(wp["x"], f"{where}.x"), _number(wp["y"], f"{where}.y")))
    ugv = UgvSettings(
        route=tuple(route),
        max_speed=_number(ugv_raw.get("max_speed", 0.2), f"{s}ugv.max_speed", positive=True),
        max_turn_rate=_number(ugv_raw.get("max_turn_rate", 0.8), f"{s}ugv.max_turn_rate", positive=True),
    )

    uav_raw = _mapping(data["uav"], f"{s}uav", {"targets", "goals", "closed_loop", "max_speed"}, {"targets"})
    targets_raw = uav_raw["targets"]
    if not isinstance(targets_raw, list) or not targets_raw:
        raise MissionError(f"{s}uav.targets: expected a non-empty list")
    targets: list[UavTarget] = []
    for i, tr in enumerate(targets_raw):
        where = f"{s}uav.targets[{i}]"
        tr = _mapping(tr, where, {"t", "position", "frame"}, {"t", "position"})
        t = _number(tr["t"], f"{where}.t", nonneg=True)
        if i == 0 and t != 0.0:
            raise MissionError(f"{where}.t: the first target must start at t = 0, got {t}")
        if targets and t <= targets[-1].t:
            raise MissionError(f"{where}.t: must be greater than the previous target's t "
                               f"({targets[-1].t}), got {t}")
        if t >= duration:
            raise MissionError(f"{where}.t: {t} s is not before the mission's duration {duration} s")
        frame = _choice(tr.get("frame", "reel"), f"{where}.frame", TARGET_FRAMES)
        pos = _vec(tr["position"], f"{where}.position", 3)
        if frame == "reel" and pos[2] <= 0.0:
            raise MissionError(f"{where}.position[2]: a reel-frame target must be above the reel (> 0), "
                               f"got {pos[2]}")
        targets.append(UavTarget(t=t, position=pos, frame=frame))

    goals_raw = uav_raw.get("goals", []) or []
    if not isinstance(goals_raw, list):
        raise MissionError(f"{s}uav.goals: expected a list of {{t, position, frame}} goals")
    goals: list[UavGoal] = []
    target_times = {tg.t for tg in targets}
    for i, gr in enumerate(goals_raw):
        where = f"{s}uav.goals[{i}]"
        gr = _mapping(gr, where, {"t", "position", "frame"}, {"t", "position"})
        t = _number(gr["t"], f"{where}.t", positive=True)
        if goals and t <= goals[-1].t:
            raise MissionError(f"{where}.t: must be greater than the previous goal's t ({goals[-1].t}), got {t}")
        if t >= duration:
            raise MissionError(f"{where}.t: {t} s is not before the mission's duration {duration} s")
        if t in target_times:
            raise MissionError(f"{where}.t: {t} s is also a target's t; a goal and a target cannot start together")
        frame = _choice(gr.get("frame", "map"), f"{where}.frame", TARGET_FRAMES)
        pos = _vec(gr["position"], f"{where}.position", 3)
        if frame == "reel" and pos[2] <= 0.0:
            raise MissionError(f"{where}.position[2]: a reel-frame goal must be above the reel (> 0), got {pos[2]}")
        goals.append(UavGoal(t=t, position=pos, frame=frame))
    closed_loop = uav_raw.get("closed_loop", False)
    if not isinstance(closed_loop, bool):
        raise MissionError(f"{s}uav.closed_loop: expected true or false, got {closed_loop!r}")
    plan_kind = (data.get("planner") or {}).get("kind", "marsupial") if isinstance(data.get("planner"), dict) \
        else "marsupial"
    if goals and route and plan_kind != "uav":
        raise MissionError(f"{s}ugv.route: cannot be combined with uav.goals when planner.kind is "
                           f"{plan_kind!r} (the planner moves the UGV); leave the route empty, or plan "
                           f"with kind 'uav' (the UGV parks while each goal is planned and flown)")
    uav_max_speed = _number(uav_raw.get("max_speed", 0.3), f"{s}uav.max_speed", positive=True)

    plan_raw = _mapping(data.get("planner"), f"{s}planner", set(PlannerSettings.__dataclass_fields__))
    planner_name = plan_raw.get("planner", "RRTConnect")
    if not isinstance(planner_name, str) or not planner_name.strip():
        raise MissionError(f"{s}planner.planner: expected a planner name, got {planner_name!r}")
    retries = plan_raw.get("retries", 2)
    if isinstance(retries, bool) or not isinstance(retries, int) or retries < 0:
        raise MissionError(f"{s}planner.retries: expected a non-negative integer, got {retries!r}")
    planner = PlannerSettings(
        planner=planner_name, kind=_choice(plan_raw.get("kind", "marsupial"), f"{s}planner.kind", PLAN_KINDS),
        time_budget=_number(plan_raw.get("time_budget", 1.0), f"{s}planner.time_budget", positive=True),
        max_tether_length=_number(plan_raw.get("max_tether_length", 6.0), f"{s}planner.max_tether_length",
                                  positive=True),
        slack=_number(plan_raw.get("slack", 0.05), f"{s}planner.slack", nonneg=True),
        clearance=_number(plan_raw.get("clearance", 0.05), f"{s}planner.clearance", nonneg=True),
        retries=retries,
        answer_timeout=_number(plan_raw.get("answer_timeout", 30.0), f"{s}planner.answer_timeout", positive=True),
    )
    navigation = _numbers_section(data.get("navigation"), f"{s}navigation", NavigationSettings, nonneg=True)
    for key in ("cruise_speed", "lookahead", "goal_tolerance"):
        if getattr(navigation, key) <= 0:
            raise MissionError(f"{s}navigation.{key}: expected a number > 0")

    tether_raw = _mapping(data.get("tether"), f"{s}tether", {"mode", "slack", "extra", "tension", "winch_gain"})
    tether = TetherSettings(
        mode=_choice(tether_raw.get("mode", "length"), f"{s}tether.mode", TETHER_MODES),
        slack=_number(tether_raw.get("slack", 0.0), f"{s}tether.slack", nonneg=True),
        extra=_number(tether_raw.get("extra", 0.0), f"{s}tether.extra"),
        tension=_number(tether_raw.get("tension", 0.5), f"{s}tether.tension", positive=True),
        winch_gain=_number(tether_raw.get("winch_gain", 0.0), f"{s}tether.winch_gain", nonneg=True),
    )
    limits = _numbers_section(data.get("limits"), f"{s}limits", Limits, nonneg=True)
    if limits.startup_timeout <= 0:
        raise MissionError(f"{s}limits.startup_timeout: expected a number > 0")

    if check_world:
        world, w = _resolve_world(world, base_dir, f"{s}world")
        lo, hi = w.bounds_min, w.bounds_max
        for i, (x, y) in enumerate(route):
            if not (lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1]):
                raise MissionError(f"{s}ugv.route[{i}]: ({x}, {y}) is outside world {w.name!r} bounds "
                                   f"x {lo[0]}..{hi[0]}, y {lo[1]}..{hi[1]}")
        for kind, items in (("targets", targets), ("goals", goals)):
            for i, tgt in enumerate(items):
                if tgt.frame == "map" and not all(lo[k] <= tgt.position[k] <= hi[k] for k in range(3)):
                    raise MissionError(f"{s}uav.{kind}[{i}].position: {list(tgt.position)} is outside world "
                                       f"{w.name!r} bounds {list(lo)}..{list(hi)}")

    return Mission(name=name, description=description, world=world, duration=duration, seed=seed,
                   settle_time=settle_time,
                   sim=sim, noise=noise, wind=wind, localizer=localizer, reel_mount=reel_mount, ugv=ugv,
                   targets=tuple(targets), tether=tether, limits=limits, source=source,
                   goals=tuple(goals), closed_loop=bool(closed_loop or goals), uav_max_speed=uav_max_speed,
                   planner=planner, navigation=navigation)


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
            text = path.read_text()
        except OSError as exc:
            raise MissionError(f"{source}: cannot read: {exc.strerror}") from exc
    else:
        resource = resources.files("marsupial") / "missions" / f"{name_or_path}.yaml"
        if not resource.is_file():
            raise MissionError(f"unknown mission {str(name_or_path)!r}; built-in: {builtin_mission_names()}")
        source = f"{name_or_path}.yaml"
        base_dir = None
        text = resource.read_text()
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise MissionError(f"{source}: not valid YAML: {exc}") from exc
    return parse_mission(data, source, base_dir, check_world=check_world)
