"""What the planned part of a mission did, read back from its recording (no ROS).

For a mission with ``uav.goals`` (see :mod:`marsupial.mission`): the planner's answers (its
``/diagnostics`` status ``planner``), the paths it published (``/uav/path``, ``/ugv/path``,
``/tether/length_schedule``) and, per goal, how close the UAV really came
(``/sim/ground_truth/uav``, the UAV centre in ``map``, which is what ``/uav/cmd`` commands):
the closest approach and the mean distance over the last second of the goal's time slot
[m], ``reached`` when that final distance is within ``navigation.goal_tolerance``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from marsupial_core import frames
from marsupial_core import transforms as tf
from marsupial.recording import np_quat, np_vec, read_messages, stamp_ns

TOPICS = ["/diagnostics", "/uav/path", "/ugv/path", "/tether/length_schedule", "/sim/ground_truth/uav",
          "/sim/ground_truth/reel", "/clock"]


def _level(st) -> int:
    lv = st.level
    return lv[0] if isinstance(lv, (bytes, bytearray)) else int(lv)


def goal_in_map(goal, reel_pose: tuple[np.ndarray, np.ndarray] | None,
                odom_in_map: tuple[np.ndarray, np.ndarray]) -> np.ndarray | None:
    """A mission goal's position in ``map`` [m]: ``reel`` goals with the reel pose when it was
    sent (None when unknown), ``odom`` goals with the carrier's start pose."""
    p = np.asarray(goal.position, dtype=float)
    if goal.frame == "map":
        return p
    if goal.frame == "odom":
        return tf.transform_point(*odom_in_map, p)
    if reel_pose is None:
        return None
    return tf.transform_point(*reel_pose, p)


def planning_summary(bag: Path | str, mission, namespace: str = "/") -> dict[str, Any]:
    """JSON-ready ``planning`` section of ``summary.json`` (see the module docstring) for the team
    in ``namespace`` (its topics ``/<team>/uav/path`` ..., its planner's status
    ``<team>/planner``; ``/`` = the single team)."""
    from marsupial_ros.diagnostics import qualified

    names = {frames.team_topic(t, namespace): t for t in TOPICS}
    planner_status = qualified("planner", namespace)
    answers: list[dict[str, Any]] = []
    paths: list[dict[str, Any]] = []
    ugv_paths = 0
    schedules: list[list[float]] = []
    uav_t, uav_p, reel = [], [], {}
    end_ns = 0
    for full, _, log_ns, msg in read_messages(bag, list(names)):
        topic = names.get(full, full)
        if topic == "/clock":
            end_ns = max(end_ns, int(msg.clock.sec) * 1_000_000_000 + int(msg.clock.nanosec))
        elif topic == "/diagnostics":
            for st in msg.status:
                if st.name == planner_status:
                    vals = {kv.key: kv.value for kv in st.values}
                    answers.append({"t_s": log_ns * 1e-9, "ok": _level(st) == 0, "message": st.message,
                                    **{k: vals[k] for k in ("status", "solve_time_s", "waypoints", "path_length_m",
                                                            "max_tether_length_m") if k in vals}})
        elif topic == "/uav/path":
            pts = np.array([np_vec(ps.pose.position) for ps in msg.poses]).reshape(-1, 3)
            length = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()) if len(pts) > 1 else 0.0
            paths.append({"t_s": log_ns * 1e-9, "poses": int(len(pts)), "length_m": length,
                          "end_odom": pts[-1].tolist() if len(pts) else None})
        elif topic == "/ugv/path":
            ugv_paths += 1
        elif topic == "/tether/length_schedule":
            schedules.append([float(v) for v in msg.data])
        elif topic == "/sim/ground_truth/uav":
            uav_t.append(stamp_ns(msg.header))
            uav_p.append(np_vec(msg.pose.position))
        elif topic == "/sim/ground_truth/reel":
            reel[stamp_ns(msg.header)] = (np_vec(msg.pose.position), np_quat(msg.pose.orientation))
    odom_in_map = frames.odom_in_map(mission.ugv_start())
    ut = np.asarray(uav_t, dtype=np.int64)
    up = np.asarray(uav_p, dtype=float).reshape(-1, 3)
    reel_t = np.array(sorted(reel), dtype=np.int64)
    sched = mission.schedule()
    end_s = end_ns * 1e-9 if end_ns else mission.duration
    goals_out = []
    tol = mission.navigation.goal_tolerance
    for i, goal in enumerate(mission.goals):
        later = [t0 for t0, _, _ in sched if t0 > goal.t]
        t1 = min(later[0] if later else mission.duration, end_s)
        rp = None
        if len(reel_t):
            k = int(np.argmin(np.abs(reel_t - int(goal.t * 1e9))))
            rp = reel[int(reel_t[k])]
        g = goal_in_map(goal, rp, odom_in_map)
        entry: dict[str, Any] = {"t_s": goal.t, "frame": goal.frame, "position": list(goal.position),
                                 "goal_map": None if g is None else g.tolist()}
        sel = (ut >= int(goal.t * 1e9)) & (ut <= int(t1 * 1e9))
        if g is not None and np.any(sel):
            d = np.linalg.norm(up[sel] - g, axis=1)
            last = ut[sel] >= int((t1 - 1.0) * 1e9)
            final = float(d[last].mean()) if np.any(last) else float(d[-1])
            entry.update(closest_m=float(d.min()), final_m=final, reached=bool(final <= tol))
            hit = np.nonzero(d <= tol)[0]
            entry["reached_at_s"] = float(ut[sel][hit[0]] * 1e-9) if len(hit) else None
        else:
            entry.update(closest_m=None, final_m=None, reached=False, reached_at_s=None)
        goals_out.append(entry)
    return {
        "goals": goals_out,
        "goals_reached": int(sum(1 for g in goals_out if g["reached"])),
        "planner_answers": answers,
        "planner_failures": int(sum(1 for a in answers if not a["ok"])),
        "uav_paths": paths,
        "ugv_paths": ugv_paths,
        "length_schedules": [{"n": len(v), "min_m": min(v) if v else math.nan, "max_m": max(v) if v else math.nan}
                             for v in schedules],
        "goal_tolerance_m": tol,
    }


__all__ = ["goal_in_map", "planning_summary"]
