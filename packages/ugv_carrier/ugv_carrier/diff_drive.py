"""``cmd_vel`` -> wheel angular velocities for a differential (skid-steer) base (pure numpy).

Inverse kinematics (r = wheel radius [m], b = track width [m]):

    omega_left  = (v - w * b / 2) / r      [rad/s]
    omega_right = (v + w * b / 2) / r      [rad/s]

Limits applied, in this order, every :meth:`DiffDriveController.step`:
1. command timeout: a command older than ``cmd_timeout`` [s] (or none yet) is replaced by a stop
   (target ``v = w = 0``);
2. speed limits: ``|v| <= max_linear_speed`` [m/s], ``|w| <= max_angular_speed`` [rad/s] (clipped
   independently);
3. acceleration limits: ``|dv/dt| <= max_linear_accel`` [m/s^2], ``|dw/dt| <= max_angular_accel``
   [rad/s^2] from the previous output (a timed-out base therefore ramps down at the acceleration
   limits, as a real base does; set ``hard_stop_on_timeout`` to stop at once);
4. wheel speed limit: if a wheel would exceed ``max_wheel_speed`` [rad/s], ``v`` and ``w`` are scaled
   down together (the path curvature is kept).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from ugv_carrier.odometry import DiffDriveParams

__all__ = ["DiffDriveLimits", "CommandStatus", "WheelCommand", "DiffDriveController",
           "wheel_speeds_from_twist", "twist_from_wheel_speeds"]


@dataclass(frozen=True)
class DiffDriveLimits:
    """Velocity/acceleration limits and command timeout (defaults: Clearpath Husky, indoors).

    Attributes:
        max_linear_speed: [m/s] (Husky top speed 1.0).
        max_angular_speed: [rad/s].
        max_linear_accel: [m/s^2].
        max_angular_accel: [rad/s^2].
        max_wheel_speed: [rad/s] per wheel (1.0 m/s on the 0.178 m sim wheel is 5.6 rad/s).
        cmd_timeout: a command older than this is stale and the base stops [s].
        hard_stop_on_timeout: stop at once on timeout instead of ramping at the accel limits.
    """

    max_linear_speed: float = 1.0
    max_angular_speed: float = 2.0
    max_linear_accel: float = 1.0
    max_angular_accel: float = 3.0
    max_wheel_speed: float = 8.0
    cmd_timeout: float = 0.5
    hard_stop_on_timeout: bool = False

    def __post_init__(self) -> None:
        for name in ("max_linear_speed", "max_angular_speed", "max_linear_accel", "max_angular_accel",
                     "max_wheel_speed", "cmd_timeout"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise ValueError(f"DiffDriveLimits.{name} must be a finite number > 0, got {v!r}")


class CommandStatus(enum.Enum):
    """State of the command input at the last step."""

    OK = "ok"
    #: No command received yet: stopping.
    NO_COMMAND = "no command yet"
    #: Last command older than ``cmd_timeout``: stopping.
    STALE = "command timed out"
    #: The last command offered was NaN/inf and was ignored.
    INVALID = "invalid command ignored"
    #: The step's stamp was older than the previous step: limiter re-based (no acceleration bound).
    TIME_BACKWARDS = "time went backwards"


@dataclass(frozen=True)
class WheelCommand:
    """Output of one controller step.

    Attributes:
        left, right: wheel angular velocity set points [rad/s] (positive rolls the base forward).
        v: the limited body forward speed they realize [m/s].
        w: the limited body yaw rate [rad/s].
        status: command input state.
        limited: True if any limit changed the (non-stale) command.
    """

    left: float
    right: float
    v: float
    w: float
    status: CommandStatus
    limited: bool


def wheel_speeds_from_twist(v: float, w: float, params: DiffDriveParams) -> tuple[float, float]:
    """Left/right wheel angular velocities [rad/s] for body speed ``v`` [m/s] and yaw rate ``w`` [rad/s]."""
    half = 0.5 * params.track_width
    return (v - w * half) / params.wheel_radius, (v + w * half) / params.wheel_radius


def twist_from_wheel_speeds(left: float, right: float, params: DiffDriveParams) -> tuple[float, float]:
    """Body ``(v [m/s], w [rad/s])`` from wheel angular velocities [rad/s]."""
    r = params.wheel_radius
    return 0.5 * r * (left + right), r * (right - left) / params.track_width


def _clip(x: float, lim: float) -> float:
    return max(-lim, min(lim, x))


class DiffDriveController:
    """Stateful cmd_vel limiter and inverse kinematics; times in seconds (ROS or sim time)."""

    def __init__(self, params: DiffDriveParams | None = None, limits: DiffDriveLimits | None = None) -> None:
        self.params = params or DiffDriveParams()
        self.limits = limits or DiffDriveLimits()
        self._cmd: tuple[float, float, float] | None = None   # (stamp, v, w)
        self._last_step: float | None = None
        self._v = 0.0
        self._w = 0.0
        self._invalid = False

    def set_command(self, stamp_s: float, v: float, w: float) -> bool:
        """Offer a new command (``v`` [m/s], ``w`` [rad/s], received at ``stamp_s`` [s]).

        Returns:
            True if accepted; False (and the previous command is kept, so it will time out) if any
            value is non-finite.
        """
        try:
            t, v, w = float(stamp_s), float(v), float(w)
        except (TypeError, ValueError):
            self._invalid = True
            return False
        if not (math.isfinite(t) and math.isfinite(v) and math.isfinite(w)):
            self._invalid = True
            return False
        self._cmd = (t, v, w)
        self._invalid = False
        return True

    def command_age(self, now_s: float) -> float:
        """Seconds since the last accepted command (inf if none)."""
        return float("inf") if self._cmd is None else now_s - self._cmd[0]

    def stop(self) -> None:
        """Forget the command and zero the output at once (e.g. on shutdown)."""
        self._cmd = None
        self._v = self._w = 0.0

    def step(self, now_s: float) -> WheelCommand:
        """Compute the wheel set points at time ``now_s`` [s]."""
        lim = self.limits
        now = float(now_s)
        dt = 0.0 if self._last_step is None else now - self._last_step
        status = CommandStatus.OK
        if not math.isfinite(now):
            dt, now = 0.0, (self._last_step if self._last_step is not None else 0.0)
        if dt < 0.0:
            status, dt = CommandStatus.TIME_BACKWARDS, 0.0
        self._last_step = now

        if self._cmd is None:
            status, tv, tw = CommandStatus.NO_COMMAND, 0.0, 0.0
        elif abs(now - self._cmd[0]) > lim.cmd_timeout:  # old, or from before a clock reset
            status, tv, tw = CommandStatus.STALE, 0.0, 0.0
        else:
            tv, tw = self._cmd[1], self._cmd[2]
            if self._invalid and status is CommandStatus.OK:
                status = CommandStatus.INVALID
        stopping = status in (CommandStatus.NO_COMMAND, CommandStatus.STALE)

        v, w = _clip(tv, lim.max_linear_speed), _clip(tw, lim.max_angular_speed)
        if stopping and lim.hard_stop_on_timeout:
            v = w = 0.0
        else:
            # Ramp from the previous output; with no elapsed time (first step, same stamp, clock
            # reset) the output cannot change yet.
            v = self._v + _clip(v - self._v, lim.max_linear_accel * dt)
            w = self._w + _clip(w - self._w, lim.max_angular_accel * dt)
        left, right = wheel_speeds_from_twist(v, w, self.params)
        peak = max(abs(left), abs(right))
        if peak > lim.max_wheel_speed:
            k = lim.max_wheel_speed / peak
            v, w, left, right = v * k, w * k, left * k, right * k
        self._v, self._w = v, w
        limited = (not stopping) and (abs(v - tv) > 1e-12 or abs(w - tw) > 1e-12)
        return WheelCommand(left=left, right=right, v=v, w=w, status=status, limited=limited)

