"""The sim bridge's loop bookkeeping, pure (no ROS, no pybullet): what to do after each step.

:class:`BridgeLoop` counts control steps and says, per step, whether sensors, the tether shape and
diagnostics are due, when the run pauses itself (``pause_at``) or ends (``duration``), when the UGV
command has timed out, and until when (wall clock) to wait so that the sim runs ``speed`` times
real time. The node (:mod:`marsupial_sim.bridge_node`) steps the sim and publishes accordingly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["BridgeLoop", "StepActions"]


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
        self.last_ugv_cmd = -math.inf
        self.ugv_moving = False
        self._wall0 = self._sim0 = 0.0
        self._diag_wall = self._diag_sim = 0.0

    def start(self, wall: float, sim_time: float) -> None:
        """Start (or restart, after a pause) the real-time pacing at ``wall`` [s] / ``sim_time`` [s]."""
        self._wall0, self._sim0 = wall, sim_time

    def start_run(self, wall: float, sim_time: float) -> None:
        """The loop begins: pacing and the diagnostics' real-time-factor window start here."""
        self.start(wall, sim_time)
        self._diag_wall, self._diag_sim = wall, sim_time

    def on_ugv_cmd(self, sim_time: float) -> None:
        """A UGV command arrived at ``sim_time`` [s]."""
        self.last_ugv_cmd = sim_time
        self.ugv_moving = True

    def ugv_cmd_timed_out(self, sim_time: float) -> bool:
        """True once (then the UGV must be stopped) when the last UGV command is too old."""
        if self.ugv_moving and sim_time - self.last_ugv_cmd > self.cmd_timeout:
            self.ugv_moving = False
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
