"""Health from outputs: what a node publishes, judged by thresholds that are parameters (pure).

A node keeps one :class:`OutputHealth` per output it is judged by (``uav/pose_reel``,
``ugv/odom``, ...) and tells it what happened: :meth:`~OutputHealth.published`,
:meth:`~OutputHealth.dropped` (an input that gave no output: unpaired, stale, from the future,
queue overflow) and :meth:`~OutputHealth.flagged` (an output or reading marked doubtful, e.g. an
invalid estimate or a bad quaternion). :meth:`~OutputHealth.evaluate` turns that into a level
(0 OK, 1 WARN, 2 ERROR, as ``diagnostic_msgs/DiagnosticStatus``), a message and key values for
``/diagnostics``:

- ERROR when nothing was published for ``error_age`` [s] while output is expected (the node
  stopped producing: hung, starved or dropping everything);
- WARN when nothing was published for ``warn_age`` [s], when the rate over the last ``window`` [s]
  is below ``min_rate`` [Hz] (0 = no rate check), or when more than ``max_drop_fraction`` of the
  inputs of that window were dropped.

Times are the node's clock in seconds (sim time under ``use_sim_time``, so a paused sim does not
age anything). Keys (for a tracker named ``NAME``): ``NAME.published``, ``NAME.rate_hz``,
``NAME.last_output_age_s`` (``never`` before the first), ``NAME.dropped``, ``NAME.flagged``,
``NAME.level``; the last drop and flag reasons as ``NAME.last_drop`` / ``NAME.last_flag``.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any

__all__ = ["HealthThresholds", "OutputHealth", "worst", "THRESHOLD_SPECS_DOC"]

OK, WARN, ERROR = 0, 1, 2

THRESHOLD_SPECS_DOC = ("health_warn_age [s], health_error_age [s], health_min_rate [Hz], "
                       "health_max_drop_fraction [-]")


@dataclass(frozen=True)
class HealthThresholds:
    """When an output's health turns WARN or ERROR.

    Attributes:
        warn_age: no output for this long [s] -> WARN.
        error_age: no output for this long [s] -> ERROR (while output is expected).
        min_rate: output rate over the window below this [Hz] -> WARN (0 = not checked).
        max_drop_fraction: dropped / (dropped + published) over the window above this -> WARN.
        window: the window of the rate and drop fraction [s].
    """

    warn_age: float = 1.0
    error_age: float = 3.0
    min_rate: float = 0.0
    max_drop_fraction: float = 0.5
    window: float = 5.0

    def __post_init__(self) -> None:
        for name in ("warn_age", "error_age", "window"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"health threshold {name}: expected a number > 0 [s], got {v!r}")
        if self.error_age < self.warn_age:
            raise ValueError(f"health thresholds: error_age ({self.error_age} s) must be >= warn_age "
                             f"({self.warn_age} s)")
        if not (math.isfinite(self.min_rate) and self.min_rate >= 0):
            raise ValueError(f"health threshold min_rate: expected a number >= 0 [Hz], got {self.min_rate!r}")
        if not (0.0 <= self.max_drop_fraction <= 1.0):
            raise ValueError("health threshold max_drop_fraction: expected a number in [0, 1], "
                             f"got {self.max_drop_fraction!r}")


class OutputHealth:
    """Health of one output stream (see the module doc).

    Args:
        name: the output (a topic name, used as the key prefix).
        thresholds: when to warn and fail.
        start: node clock [s] at which the node started (the age before the first output counts
            from here; None = from the first call).
        max_events: publications remembered for the rate (a bound on memory at any rate).
    """

    def __init__(self, name: str, thresholds: HealthThresholds | None = None, start: float | None = None,
                 max_events: int = 100_000) -> None:
        self.name = name
        self.thresholds = thresholds or HealthThresholds()
        self.start = start
        self.count = 0
        self.drops = 0
        self.flags = 0
        self.last_output: float | None = None
        self.last_drop = ""
        self.last_flag = ""
        self._pub_times: deque[float] = deque(maxlen=max_events)
        self._drop_times: deque[float] = deque(maxlen=max_events)

    def _seen(self, now: float) -> None:
        if self.start is None:
            self.start = now

    def published(self, now: float, n: int = 1) -> None:
        """``n`` messages published at ``now`` [s]."""
        self._seen(now)
        self.count += n
        self.last_output = now
        self._pub_times.extend([now] * min(n, 1000))

    def dropped(self, now: float, reason: str = "", n: int = 1) -> None:
        """``n`` inputs dropped at ``now`` [s] (gave no output), ``reason`` for the diagnostics."""
        self._seen(now)
        self.drops += n
        self._drop_times.extend([now] * min(n, 1000))
        if reason:
            self.last_drop = reason

    def flagged(self, now: float, reason: str = "", n: int = 1) -> None:
        """``n`` readings or outputs flagged doubtful at ``now`` [s]."""
        self._seen(now)
        self.flags += n
        if reason:
            self.last_flag = reason

    def _trim(self, now: float) -> None:
        lo = now - self.thresholds.window
        for q in (self._pub_times, self._drop_times):
            while q and q[0] < lo:
                q.popleft()

    def rate(self, now: float) -> float:
        """Outputs per second [Hz] over the last window (or since the start, when shorter)."""
        self._trim(now)
        span = min(self.thresholds.window, now - self.start) if self.start is not None else 0.0
        return len(self._pub_times) / span if span > 1e-9 else 0.0

    def age(self, now: float) -> float | None:
        """Seconds since the last output (None before the first)."""
        return None if self.last_output is None else max(0.0, now - self.last_output)

    def evaluate(self, now: float, expected: bool = True) -> tuple[int, str, dict[str, Any]]:
        """``(level, message, values)`` at ``now`` [s]; ``expected`` False (e.g. the sim is paused,
        or the output is event-driven) only reports, never warns about age or rate."""
        self._seen(now)
        th = self.thresholds
        rate = self.rate(now)
        age = self.age(now)
        quiet = (now - self.start) if age is None else age   # time without output [s]
        n_pub, n_drop = len(self._pub_times), len(self._drop_times)
        level, why = OK, []
        if expected:
            if quiet > th.error_age:
                level = ERROR
                why.append(f"no output for {quiet:.1f} s" if age is not None else f"no output yet ({quiet:.1f} s)")
            elif quiet > th.warn_age:
                level = WARN
                why.append(f"no output for {quiet:.1f} s" if age is not None else f"no output yet ({quiet:.1f} s)")
            full_window = now - self.start >= th.window
            if th.min_rate > 0 and full_window and rate < th.min_rate and level < ERROR:
                level = max(level, WARN)
                why.append(f"rate {rate:.1f} Hz < {th.min_rate:g} Hz")
        if n_drop and n_drop > th.max_drop_fraction * (n_drop + n_pub):
            level = max(level, WARN)
            why.append(f"{n_drop} of {n_drop + n_pub} inputs dropped in {th.window:g} s"
                       + (f" ({self.last_drop})" if self.last_drop else ""))
        k = self.name
        values: dict[str, Any] = {
            f"{k}.published": self.count, f"{k}.rate_hz": f"{rate:.2f}",
            f"{k}.last_output_age_s": "never" if age is None else f"{age:.3f}",
            f"{k}.dropped": self.drops, f"{k}.flagged": self.flags, f"{k}.level": level}
        if self.last_drop:
            values[f"{k}.last_drop"] = self.last_drop
        if self.last_flag:
            values[f"{k}.last_flag"] = self.last_flag
        message = f"{k}: " + ", ".join(why) if why else ""
        return level, message, values


def worst(*results: tuple[int, str, dict[str, Any]]) -> tuple[int, str, dict[str, Any]]:
    """Several :meth:`OutputHealth.evaluate` results as one: the worst level, the messages
    joined with ``; `` and the values merged."""
    level = max((r[0] for r in results), default=OK)
    message = "; ".join(r[1] for r in results if r[1])
    values: dict[str, Any] = {}
    for r in results:
        values.update(r[2])
    return level, message, values
