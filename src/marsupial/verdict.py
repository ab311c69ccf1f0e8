"""The verdict of a mission run: ``ok`` only when the mission's expectations hold.

"Ran to the end" is not success: a run whose robots were blown 120 m out of a 2.5 m studio, or whose
localizer published one pose in twelve seconds, is not ``ok``. :func:`judge` reads what the
offline evaluation found (:func:`marsupial.evaluation.evaluate`, the same numbers as
``summary.json``), the planning summary and the true UAV / UGV tracks of the recording, checks
them against the mission's ``expect`` section (:class:`marsupial.mission.ExpectSettings`; every
bound has a default) and returns a :class:`Verdict`:

- ``failed``: a hard expectation broke -- the UAV or the UGV left the world, a planned goal was
  not reached, the simulation stopped short of the mission's duration, the localizer published
  no pose at all, or nothing could be evaluated;
- ``degraded``: the run did its job but worse than expected -- too few poses for the readings
  (the localizer starved, stalled or dropped), or a localization error above its bound;
- ``ok``: every check passed.

Each check is a :class:`Check` (name, passed, value, bound, severity, a one-line reason), so
``summary.json`` says which expectation failed and by how much. Pure: no ROS, no files.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field
from typing import Any

OK, DEGRADED, FAILED = "ok", "degraded", "failed"
_RANK = {OK: 0, DEGRADED: 1, FAILED: 2}
#: exit status of ``marsupial mission run`` by verdict (interrupted runs keep 128 + signal)
EXIT_CODES = {OK: 0, FAILED: 1, DEGRADED: 3}


@dataclass(frozen=True)
class Check:
    """One expectation: ``passed``; ``value`` measured against ``bound`` (units in ``name``);
    ``severity`` (``degraded`` or ``failed``) when it did not pass; ``reason`` one line."""

    name: str
    passed: bool
    value: Any
    bound: Any
    severity: str
    reason: str


@dataclass
class Verdict:
    """``status`` (ok | degraded | failed), the ``reasons`` of every failed check, the checks."""

    status: str = OK
    reasons: list[str] = field(default_factory=list)
    checks: list[Check] = field(default_factory=list)

    def add(self, check: Check) -> None:
        self.checks.append(check)
        if not check.passed:
            self.reasons.append(check.reason)
            if _RANK[check.severity] > _RANK[self.status]:
                self.status = check.severity

    @property
    def exit_code(self) -> int:
        return EXIT_CODES[self.status]

    def as_dict(self) -> dict[str, Any]:
        return {"status": self.status, "reasons": list(self.reasons),
                "checks": [asdict(c) for c in self.checks]}


def _get(d: Any, *keys, default=None):
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return default
        d = d[k]
    return d


def outside_distance(points: Iterable[Iterable[float]], lo, hi, dims: int = 3) -> tuple[float, list[float] | None]:
    """Largest distance [m] of ``points`` outside the box ``lo``..``hi`` (0 when all are inside;
    NaN / inf coordinates count as infinitely far) and the worst point."""
    worst, worst_p = 0.0, None
    for p in points:
        p = [float(v) for v in p]
        d2 = 0.0
        for k in range(dims):
            v = p[k]
            if not math.isfinite(v):
                d2 = math.inf
                break
            if v < lo[k]:
                d2 += (lo[k] - v) ** 2
            elif v > hi[k]:
                d2 += (v - hi[k]) ** 2
        d = math.sqrt(d2)
        if d > worst:
            worst, worst_p = d, p
    return worst, worst_p


def judge(summary: dict[str, Any], mission, world=None, uav_track=None, ugv_track=None) -> Verdict:
    """Check a finished run against ``mission.expect`` (see the module docstring).

    Args:
        summary: what the evaluation wrote into ``summary.json`` (``localization``, ``drops``,
            ``sim_time_s``, ``planning``; an ``evaluation_error`` or ``bag_error`` fails the run).
        mission: the :class:`marsupial.mission.Mission` that ran.
        world: its :class:`marsupial_core.world.World` (None: the world checks are skipped).
        uav_track, ugv_track: true positions [m] in ``map`` (iterables of (x, y, z)), e.g. from
            :func:`marsupial.evaluation.load_recording`'s ``uav`` / ``ugv``.
    """
    ex = mission.expect
    v = Verdict()
    for key in ("bag_error", "evaluation_error"):
        if summary.get(key):
            v.add(Check(key, False, summary[key], None, FAILED, f"no evaluation: {summary[key]}"))
    if summary.get("planning_error"):
        v.add(Check("planning_error", False, summary["planning_error"], None, FAILED,
                    f"planning not evaluated: {summary['planning_error']}"))

    # the simulation ran the whole mission
    sim_s = summary.get("sim_time_s")
    if isinstance(sim_s, (int, float)):
        need = ex.min_sim_fraction * mission.duration
        v.add(Check("sim_time_s", sim_s >= need, sim_s, need, FAILED,
                    f"the simulation stopped at {sim_s:.2f} s of the mission's {mission.duration:g} s"))

    # the robots stayed inside the world
    if world is not None and ex.inside_world:
        lo = [b - ex.world_margin for b in world.bounds_min]
        hi = [b + ex.world_margin for b in world.bounds_max]
        for name, track in (("uav", uav_track), ("ugv", ugv_track)):
            if track is None:
                continue
            d, p = outside_distance(track, lo, hi, dims=3 if name == "uav" else 2)
            where = "" if p is None else f" (at map {[round(x, 2) for x in p[:3]]})"
            v.add(Check(f"{name}_outside_world_m", d == 0.0, d, ex.world_margin, FAILED,
                        f"the {name.upper()} left world {world.name!r} by {d:.2f} m beyond the "
                        f"{ex.world_margin:g} m margin{where}"))

    # planned goals reached
    planning = summary.get("planning")
    if ex.goals_reached and mission.planned and isinstance(planning, dict):
        goals = planning.get("goals") or []
        missed = [i for i, g in enumerate(goals) if not g.get("reached")]
        v.add(Check("goals_reached", not missed and len(goals) == len(mission.goals),
                    int(planning.get("goals_reached", len(goals) - len(missed))), len(mission.goals), FAILED,
                    f"planned goal(s) {missed} not reached ({len(goals) - len(missed)} of "
                    f"{len(mission.goals)})"))

    # localization published at its rate: poses for the readings (after the start-up)
    loc = _get(summary, "localization", "settled") or _get(summary, "localization") or {}
    il = loc.get("in_loop", {}) if isinstance(loc, dict) else {}
    readings = il.get("readings_recorded")
    poses = il.get("poses_reel_recorded")
    if isinstance(readings, int) and isinstance(poses, int):
        expected_readings = max(1.0, (mission.duration - mission.settle_time) * mission.sim.sensor_rate)
        if poses == 0:
            v.add(Check("pose_fraction", False, 0.0, ex.min_pose_fraction, FAILED,
                        f"the localizer published no pose ({readings} tether readings recorded)"))
        else:
            frac = poses / max(readings, 1)
            v.add(Check("pose_fraction", frac >= ex.min_pose_fraction, frac, ex.min_pose_fraction, DEGRADED,
                        f"only {poses} poses for {readings} tether readings ({frac:.0%}, expected "
                        f">= {ex.min_pose_fraction:.0%})"))
            rate_frac = poses / expected_readings
            v.add(Check("pose_rate_fraction", rate_frac >= ex.min_pose_fraction, rate_frac, ex.min_pose_fraction,
                        DEGRADED, f"{poses} poses where the sensor rate gives {expected_readings:.0f} "
                                  f"({rate_frac:.0%} of {mission.sim.sensor_rate:g} Hz)"))

    # localization errors within the mission's bounds
    for key, stat, bound in (("pose_reel", "mean", ex.max_error_mean), ("pose_reel", "p95", ex.max_error_p95),
                             ("pose_odom", "mean", ex.max_odom_error_mean)):
        if bound is None:
            continue
        value = _get(il, key, stat)
        if value is None:
            continue
        ok = isinstance(value, (int, float)) and math.isfinite(value) and value <= bound
        v.add(Check(f"{key}_error_{stat}_m", ok, value, bound, DEGRADED,
                    f"in-loop {key} error {stat} {value:.3f} m above the expected {bound:g} m"
                    if isinstance(value, (int, float)) else f"in-loop {key} error {stat} is {value!r}"))
    return v


__all__ = ["Check", "Verdict", "judge", "outside_distance", "EXIT_CODES", "OK", "DEGRADED", "FAILED"]


def combine(verdicts: dict[str, Verdict]) -> Verdict:
    """The verdict of a run of several teams: the worst team's status, every team's reasons and
    checks named ``team1: ...`` (a team named "" keeps its own)."""
    out = Verdict()
    for team, v in verdicts.items():
        for c in v.checks:
            out.add(Check(f"{team}: {c.name}" if team else c.name, c.passed, c.value, c.bound, c.severity,
                          f"{team}: {c.reason}" if team else c.reason))
    return out


__all__ += ["combine"]
