"""The sim bridge's loop bookkeeping, pure (no ROS, no pybullet): what to do after each step.

:class:`BridgeLoop` counts control steps and says, per step, whether sensors, the tether shape and
diagnostics are due, when the run pauses itself (``pause_at``) or ends (``duration``), when the UGV
command has timed out, and until when (wall clock) to wait so that the sim runs ``speed`` times
real time. The node (:mod:`marsupial_sim.bridge_node`) steps the sim and publishes accordingly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["BridgeLoop", "BridgeTeam", "StepActions", "parse_bridge_teams"]


@dataclass(frozen=True)
class StepActions:
    """What is due after one step.

    Attributes:
        sensors: publish tether, IMU, wheels, ground truth.
        shape: publish the tether's chain (``/sim/tether``).
        rtf: publish diagnostics with this real-time factor [-] (None: not due).
        pause: the run reached ``pause_at`` and is now paused (publish final counts).
        finished: the run reached ``duration`` (publish final counts and exit 0).
    """

    sensors: bool = False
    shape: bool = False
    rtf: float | None = None
    pause: bool = False
    finished: bool = False


class BridgeLoop:
    """Step bookkeeping of the bridge.

    Args:
        sensor_every, shape_every, diag_every: steps between sensor, shape and diagnostics outputs.
        speed: sim time per wall time (<= 0: as fast as possible).
        duration: sim time [s] at which the run ends (0 = never).
        pause_at: sim time [s] at which the sim pauses itself (0 = never).
        cmd_timeout: sim time [s] after the last UGV command at which the UGV is stopped.
        paused: start paused.
    """

    def __init__(self, sensor_every: int, shape_every: int, diag_every: int, speed: float = 1.0,
                 duration: float = 0.0, pause_at: float = 0.0, cmd_timeout: float = 0.5,
                 paused: bool = False) -> None:
        self.sensor_every, self.shape_every, self.diag_every = int(sensor_every), int(shape_every), int(diag_every)
        self.speed, self.duration, self.pause_at, self.cmd_timeout = speed, duration, pause_at, cmd_timeout
        self.paused = paused
        self.steps = 0
        #: per team (index into the sim's teams): sim time of the last UGV command, and whether it moves
        self._last_cmd: dict[int, float] = {}
        self._moving: dict[int, bool] = {}
        self._wall0 = self._sim0 = 0.0
        self._diag_wall = self._diag_sim = 0.0

    def start(self, wall: float, sim_time: float) -> None:
        """Start (or restart, after a pause) the real-time pacing at ``wall`` [s] / ``sim_time`` [s]."""
        self._wall0, self._sim0 = wall, sim_time

    def start_run(self, wall: float, sim_time: float) -> None:
        """The loop begins: pacing and the diagnostics' real-time-factor window start here."""
        self.start(wall, sim_time)
        self._diag_wall, self._diag_sim = wall, sim_time

    @property
    def last_ugv_cmd(self) -> float:
        """Sim time [s] of the first team's last UGV command (-inf: none yet)."""
        return self._last_cmd.get(0, -math.inf)

    @property
    def ugv_moving(self) -> bool:
        """Whether the first team's UGV runs on a command that has not timed out."""
        return self._moving.get(0, False)

    def on_ugv_cmd(self, sim_time: float, team: int = 0) -> None:
        """A UGV command for ``team`` (index) arrived at ``sim_time`` [s]."""
        self._last_cmd[team] = sim_time
        self._moving[team] = True

    def ugv_cmd_timed_out(self, sim_time: float, team: int = 0) -> bool:
        """True once (then the UGV must be stopped) when ``team``'s last UGV command is too old."""
        if self._moving.get(team, False) and sim_time - self._last_cmd[team] > self.cmd_timeout:
            self._moving[team] = False
            return True
        return False

    def after_step(self, sim_time: float, wall: float) -> StepActions:
        """Count one step ending at ``sim_time`` [s] (wall clock ``wall`` [s]) and say what is due."""
        self.steps += 1
        rtf = None
        if self.steps % self.diag_every == 0:
            rtf = (sim_time - self._diag_sim) / max(wall - self._diag_wall, 1e-9)
            self._diag_wall, self._diag_sim = wall, sim_time
        pause = finished = False
        if self.pause_at > 0 and sim_time >= self.pause_at - 1e-9 and not self.paused:
            self.paused, self.pause_at, pause = True, 0.0, True   # the mission's end: hold the clock there
        elif self.duration > 0 and sim_time >= self.duration - 1e-9:
            finished = True
        return StepActions(sensors=self.steps % self.sensor_every == 0, shape=self.steps % self.shape_every == 0,
                           rtf=rtf, pause=pause, finished=finished)

    def wall_deadline(self, sim_time: float) -> float | None:
        """Wall time [s] at which ``sim_time`` is due at ``speed``; None when running flat out."""
        if self.speed <= 0:
            return None
        return self._wall0 + (sim_time - self._sim0) / self.speed


# ---------------------------------------------------------------------------- the team list


@dataclass(frozen=True)
class BridgeTeam:
    """One team of a several-team bridge (read from the ``teams_file`` the launcher writes).

    Attributes:
        name: the team's name: its topics are ``<name>/...`` (relative to the bridge's namespace),
            its frames ``<name>/odom``, ``<name>/base_link``, ``<name>/reel``.
        start: UGV start pose ``(x [m], y [m], yaw [rad])`` in ``map``; None: the world's
            ``ugv_start`` (the first team only).
        reel_mount: ``base_link`` -> reel, xyz [m] (+ rpy [rad]); None: the bridge's parameter.
        uav_start: UAV start offset from the reel, reel frame [m]; None: the bridge's parameter.
        tether_initial_length: initial paid-out length [m]; None or 0: the bridge's parameter.
        reel_tension_gain: constant-tension winch gain [m/s/N]; None: the bridge's parameter.
    """

    name: str
    start: tuple[float, float, float] | None = None
    reel_mount: tuple[float, ...] | None = None
    uav_start: tuple[float, float, float] | None = None
    tether_initial_length: float | None = None
    reel_tension_gain: float | None = None


_TEAM_KEYS = {"name", "start", "reel_mount", "uav_start", "tether_initial_length", "reel_tension_gain"}


def parse_bridge_teams(data, source: str = "teams_file") -> list[BridgeTeam]:
    """The team list of a teams file (``{teams: [{name, start, reel_mount, uav_start,
    tether_initial_length, reel_tension_gain}, ...]}``); ``ValueError`` naming the team and the
    field otherwise (names: a letter, then letters, digits or ``_``; unique)."""
    import re

    from marsupial_core import validate

    if not isinstance(data, dict) or set(data) != {"teams"}:
        raise ValueError(f"{source}: expected a mapping with one key 'teams' (a list of teams)")
    items = data["teams"]
    if not isinstance(items, list) or not items:
        raise ValueError(f"{source}: teams: expected a non-empty list")
    out: list[BridgeTeam] = []
    for i, item in enumerate(items):
        where = f"{source}: teams[{i}]"
        item = validate.mapping(item, where, _TEAM_KEYS, {"name"}, error=ValueError)
        name = item["name"]
        if not isinstance(name, str) or not re.match(r"^[A-Za-z][A-Za-z0-9_]*$", name):
            raise ValueError(f"{where}.name: expected a letter then letters, digits or '_', got {name!r}")
        if any(t.name == name for t in out):
            raise ValueError(f"{where}.name: {name!r} is used by an earlier team")
        where = f"{source}: team {name!r}"

        def vec(key, n):
            v = item.get(key)
            if v is None:
                return None
            if isinstance(n, tuple):
                if not isinstance(v, list) or len(v) not in n:
                    raise ValueError(f"{where}.{key}: expected {' or '.join(map(str, n))} numbers, got {v!r}")
                n = len(v)
            return tuple(validate.vector(v, f"{where}.{key}", n, error=ValueError))

        def num(key, positive=False):
            v = item.get(key)
            return None if v is None else validate.number(v, f"{where}.{key}", positive=positive, nonneg=True,
                                                          error=ValueError)

        start = vec("start", 3)
        if start is None and i > 0:
            raise ValueError(f"{where}.start: required (x, y, yaw) for every team but the first")
        out.append(BridgeTeam(name=name, start=start, reel_mount=vec("reel_mount", (3, 6)),
                              uav_start=vec("uav_start", 3), tether_initial_length=num("tether_initial_length"),
                              reel_tension_gain=num("reel_tension_gain", positive=True)))
    return out
