"""Position mode: the UAV's position controller closed on the localizer's estimate.

The UAV's own controller flies to whatever set point it is given using its own state; here the
set point is corrected until the *estimate* sits on the target:

    setpoint = clamp(target + kp (target − estimate) + ki ∫ (target − estimate) dt, world bounds)

so at steady state the estimate equals the target, and the UAV's true hover error equals the
localizer's error: exactly what the paper measures in Table I. The integral is clamped per axis
(anti-windup) and backs off when the set point hits the world's bounds.

Pure numpy/Python: no ROS, no PyBullet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class SetpointCorrectorParams:
    """Options of :class:`SetpointCorrector`.

    Attributes:
        kp: proportional gain on ``target − estimate`` [-].
        ki: integral gain [1/s].
        max_correction: largest correction per axis [m].
        bounds_min: lower corner of the allowed set point box (``map``) [m]; None = unbounded.
        bounds_max: upper corner [m]; None = unbounded.
        margin: kept between the set point and the bounds [m].
        max_dt: longest step integrated as continuous [s].
        max_rate: the set point moves at most this fast [m/s] (None = jumps allowed); while it is
            rate limited the integral is held (no wind-up during a transit).
    """

    kp: float = 0.0
    ki: float = 0.8
    max_correction: float = 1.5
    bounds_min: tuple[float, float, float] | None = None
    bounds_max: tuple[float, float, float] | None = None
    margin: float = 0.15
    max_dt: float = 0.5
    max_rate: float | None = None

    def __post_init__(self) -> None:
        for name in ("kp", "ki", "max_correction", "margin", "max_dt"):
            v = getattr(self, name)
            if not math.isfinite(v) or v < 0:
                raise ValueError(f"SetpointCorrectorParams.{name} must be finite and >= 0, got {v!r}")
        if (self.bounds_min is None) != (self.bounds_max is None):
            raise ValueError("SetpointCorrectorParams: give both bounds_min and bounds_max or neither")
        if self.max_rate is not None and not (math.isfinite(self.max_rate) and self.max_rate > 0):
            raise ValueError(f"SetpointCorrectorParams.max_rate must be > 0 or None, got {self.max_rate!r}")
        if self.bounds_min is not None:
            lo = np.asarray(self.bounds_min, float) + self.margin
            hi = np.asarray(self.bounds_max, float) - self.margin
            if lo.shape != (3,) or np.any(lo > hi):
                raise ValueError("SetpointCorrectorParams: bounds (minus margin) are empty")


@dataclass(frozen=True)
class SetpointCommand:
    """Result of :meth:`SetpointCorrector.update`.

    Attributes:
        setpoint: UAV position set point [m] (same frame as target and estimate).
        correction: the current correction ``setpoint − target`` before clamping [m].
        clamped: True when the set point was limited to the bounds.
        velocity: the set point's rate [m/s] (feed-forward for the UAV's controller).
        moving: True while the set point is rate limited (in transit).
        status: ``"ok"``, ``"clamped to bounds"``, ``"no valid estimate, held"``,
            ``"target outside bounds, clamped"``.
    """

    setpoint: np.ndarray
    correction: np.ndarray
    clamped: bool
    status: str
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    moving: bool = False


class SetpointCorrector:
    """Set-point correction loop that closes the UAV's position control on an estimate."""

    def __init__(self, params: SetpointCorrectorParams | None = None) -> None:
        self.params = params or SetpointCorrectorParams()
        p = self.params
        if p.bounds_min is not None:
            self._lo = np.asarray(p.bounds_min, float) + p.margin
            self._hi = np.asarray(p.bounds_max, float) - p.margin
        else:
            self._lo = np.full(3, -np.inf)
            self._hi = np.full(3, np.inf)
        self.reset()

    def reset(self, keep_setpoint: bool = True) -> None:
        """Zero the integral (call when the target jumps). With ``keep_setpoint`` the rate
        limiter keeps moving from the last set point instead of jumping."""
        self.integral = np.zeros(3)
        self._last_stamp: float | None = None
        if not keep_setpoint or not hasattr(self, "_last_sp"):
            self._last_sp: np.ndarray | None = None

    def start_from(self, point: np.ndarray) -> None:
        """Make the rate-limited set point start at ``point`` [m] (e.g. the UAV's estimate)."""
        p = np.asarray(point, float).reshape(3)
        if np.all(np.isfinite(p)):
            self._last_sp = self.clamp(p)

    @property
    def has_setpoint(self) -> bool:
        """True once a set point exists for the rate limiter to move from."""
        return self._last_sp is not None

    def clamp(self, point: np.ndarray) -> np.ndarray:
        """``point`` limited to the bounds minus margin [m]."""
        return np.minimum(np.maximum(np.asarray(point, float), self._lo), self._hi)

    def update(self, stamp: float, target: np.ndarray, estimate: np.ndarray) -> SetpointCommand:
        """One step.

        Args:
            stamp: time [s].
            target: where the UAV should be [m].
            estimate: the localizer's estimate in the same frame [m]; non-finite = invalid.
        """
        p = self.params
        target = np.asarray(target, float).reshape(3)
        if not np.all(np.isfinite(target)):
            raise ValueError(f"target must be finite, got {target}")
        est = np.asarray(estimate, float).reshape(3)
        if not np.all(np.isfinite(est)):
            sp = self._last_sp if self._last_sp is not None else self.clamp(target)
            return SetpointCommand(sp.copy(), self.integral.copy(), False, "no valid estimate, held")
        dt = 0.0
        if self._last_stamp is not None:
            dt = min(max(stamp - self._last_stamp, 0.0), p.max_dt)
        self._last_stamp = stamp
        err = target - est
        lim = p.max_correction
        new_int = np.clip(self.integral + p.ki * err * dt, -lim, lim)
        raw = target + np.clip(p.kp * err + new_int, -lim, lim)
        sp = self.clamp(raw)
        clamped_axes = sp != raw
        # Anti-windup at the bounds: do not integrate further into a bound the set point sits on.
        pushing = clamped_axes & (np.sign(err) == np.sign(raw - sp))
        new_int = np.where(pushing, self.integral, new_int)
        moving = False
        vel = np.zeros(3)
        if p.max_rate is not None and self._last_sp is not None:
            step = sp - self._last_sp
            dist = float(np.linalg.norm(step))
            max_step = p.max_rate * dt
            if dist > max_step + 1e-12:
                moving = True
                sp = self._last_sp + step * (max_step / dist)
                new_int = self.integral          # in transit: the error says nothing yet
            if dt > 0:
                vel = (sp - self._last_sp) / dt
        self.integral = new_int
        self._last_sp = sp
        clamped = bool(np.any(clamped_axes))
        if np.any(self.clamp(target) != target):
            status = "target outside bounds, clamped"
        elif clamped:
            status = "clamped to bounds"
        elif moving:
            status = "in transit"
        else:
            status = "ok"
        return SetpointCommand(sp, raw - target, clamped, status, vel, moving)
