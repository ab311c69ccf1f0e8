"""A small PID controller: output limits, anti-windup, derivative on measurement, dt from stamps.

Pure Python, no ROS. Units are whatever the loop uses: the error is in the loop's unit (m, rad),
the output in the actuator's unit (m, rad, m/s ...); gains convert between them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class PIDGains:
    """Gains and limits of one PID loop.

    Attributes:
        kp: proportional gain [output unit / error unit].
        ki: integral gain [output unit / (error unit * s)].
        kd: derivative gain [output unit * s / error unit].
        out_min: lower output limit [output unit].
        out_max: upper output limit [output unit].
        max_dt: longest step accepted as continuous [s]; a longer gap (a dropped message, a
            paused sim) resets the derivative and integrates only ``max_dt``.
        d_filter_tau: time constant of the first-order filter on the derivative [s] (0 = none).
    """

    kp: float = 1.0
    ki: float = 0.0
    kd: float = 0.0
    out_min: float = -math.inf
    out_max: float = math.inf
    max_dt: float = 0.5
    d_filter_tau: float = 0.0

    def __post_init__(self) -> None:
        for name in ("kp", "ki", "kd", "max_dt", "d_filter_tau"):
            value = getattr(self, name)
            if not math.isfinite(value) or value < 0:
                raise ValueError(f"PIDGains.{name} must be finite and >= 0, got {value!r}")
        if math.isnan(self.out_min) or math.isnan(self.out_max) or self.out_min > self.out_max:
            raise ValueError(f"PIDGains: out_min={self.out_min} must not exceed out_max={self.out_max}")
        if self.max_dt <= 0:
            raise ValueError("PIDGains.max_dt must be > 0")


class PID:
    """One PID loop driven by time stamps.

    ``update(error, stamp)`` returns the clamped output. The time step is the difference between
    successive stamps [s]; the first call, a repeated or backward stamp, and a non-finite error
    produce no integration (the last output is held and :attr:`last_status` says why), so a bad
    sample never poisons the integrator.

    Anti-windup: the integral term is itself clamped to the output range, and it only integrates
    when that does not push a saturated output further into saturation (conditional integration).
    """

    def __init__(self, gains: PIDGains) -> None:
        self.gains = gains
        self.reset()

    def reset(self) -> None:
        """Forget the integral, derivative history and the last stamp."""
        self.integral: float = 0.0   # the integral term, already multiplied by ki [output unit]
        self._last_stamp: float | None = None
        self._last_error: float | None = None
        self._d_state: float = 0.0
        self.last_output: float = 0.0
        self.last_status: str = "init"
        self.saturated: bool = False

    def _clamp(self, value: float) -> float:
        return min(max(value, self.gains.out_min), self.gains.out_max)

    def update(self, error: float, stamp: float, feedforward: float = 0.0) -> float:
        """Advance the loop.

        Args:
            error: set point minus measurement [error unit].
            stamp: time of the measurement [s], monotonic.
            feedforward: added to the output before clamping [output unit].

        Returns:
            The clamped output [output unit].
        """
        g = self.gains
        if not (math.isfinite(error) and math.isfinite(stamp) and math.isfinite(feedforward)):
            self.last_status = "non-finite input, output held"
            return self.last_output
        if self._last_stamp is None:
            dt = 0.0
        else:
            dt = stamp - self._last_stamp
            if dt <= 0.0:
                self.last_status = "stamp not increasing, output held"
                return self.last_output
        gap = dt > g.max_dt
        dt_int = min(dt, g.max_dt)

        derivative = 0.0
        if g.kd > 0.0 and self._last_error is not None and dt > 0.0 and not gap:
            raw = (error - self._last_error) / dt
            if g.d_filter_tau > 0.0:
                alpha = dt / (g.d_filter_tau + dt)
                self._d_state += alpha * (raw - self._d_state)
            else:
                self._d_state = raw
            derivative = self._d_state
        elif gap:
            self._d_state = 0.0

        p_term = g.kp * error
        d_term = g.kd * derivative
        candidate = self.integral + g.ki * error * dt_int
        candidate = self._clamp(candidate)
        unclamped = p_term + candidate + d_term + feedforward
        # Conditional integration: keep the new integral unless the output saturates and the
        # error would drive it further into that limit.
        if (unclamped > g.out_max and error > 0) or (unclamped < g.out_min and error < 0):
            candidate = self.integral
            unclamped = p_term + candidate + d_term + feedforward
        self.integral = candidate
        out = self._clamp(unclamped)
        self.saturated = out != unclamped
        self._last_stamp = stamp
        self._last_error = error
        self.last_output = out
        self.last_status = "gap, integrated max_dt" if gap else ("saturated" if self.saturated else "ok")
        return out
