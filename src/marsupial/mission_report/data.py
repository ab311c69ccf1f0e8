"""Load a mission output folder (rosbag2/MCAP recording + summary.json) into numpy series.

No rclpy: messages are read with ``rosbags`` through :mod:`marsupial.recording`. Every series is
optional; a topic that is missing (or a recording cut short) just leaves its series empty, and
the report says so.
"""

from __future__ import annotations

import json
import logging
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from marsupial_core.tether import TetherStateError, decode_tether_state

log = logging.getLogger(__name__)

#: Default topic names (CONVENTIONS.md); ground truth topics are under ``/sim/ground_truth/``.
TOPICS = {
    "tether": "/tether/state",
    "imu": "/uav/imu",
    "odom": "/ugv/odom",
    "pose": "/uav/pose",
    "pose_reel": "/uav/pose_reel",
    "length_cmd": "/tether/length_cmd",
    "uav_cmd": "/uav/cmd",
    "ugv_path": "/ugv/path",
    "uav_path": "/uav/path",
    "gt_uav": "/sim/ground_truth/uav",
    "gt_ugv": "/sim/ground_truth/ugv",
    "gt_reel": "/sim/ground_truth/reel",
    "gt_tether_end": "/sim/ground_truth/tether_end",
}


@dataclass
class Series:
    """Time-stamped samples: ``t`` [s] (N,), ``v`` (N, k)."""

    t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    v: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    def __len__(self) -> int:
        return len(self.t)

    def at(self, t: np.ndarray) -> np.ndarray:
        """Linear interpolation at ``t`` [s] (NaN outside the recorded span)."""
        t = np.asarray(t, float)
        if len(self) == 0:
            return np.full((len(t), max(self.v.shape[1] if self.v.ndim == 2 else 0, 1)), np.nan)
        out = np.empty((len(t), self.v.shape[1]))
        for k in range(self.v.shape[1]):
            out[:, k] = np.interp(t, self.t, self.v[:, k], left=np.nan, right=np.nan)
        return out


@dataclass
class MissionData:
    """What the report needs from one mission folder.

    Attributes:
        folder: the mission output folder.
        summary: parsed summary.json ({} when absent or broken; see ``problems``).
        world: world name or path (from summary.json; None if unknown).
        tether: length [m], elevation [rad], azimuth [rad], tension [N] (NaN if absent).
        imu: quaternion xyzw.
        odom, gt_ugv, gt_reel, gt_uav, gt_tether_end: pose series ``x, y, z, qx, qy, qz, qw``
            (``gt_tether_end``: the UAV's tether attachment point, when the sim publishes it).
        mission: the mission file that ran (``mission.yaml`` in the folder), parsed; {} if none.
        pose, pose_reel: the online estimate (``odom`` / ``reel`` frame), ``x, y, z``.
        length_cmd: reel length command [m].
        ugv_path, uav_path: last planned paths (M, 3) in their frames, or None.
        planned: every planned path, ``(key, frame_id, (M, 3) points)``, in recording order.
        bag: the recording folder (None if none was found).
        problems: things missing or broken, for the report.
        namespace: the team's namespace the topics were read under (``/`` = the root).
    """

    folder: Path
    summary: dict = field(default_factory=dict)
    mission: dict = field(default_factory=dict)
    world: str | None = None
    tether: Series = field(default_factory=Series)
    imu: Series = field(default_factory=Series)
    odom: Series = field(default_factory=Series)
    gt_ugv: Series = field(default_factory=Series)
    gt_reel: Series = field(default_factory=Series)
    gt_uav: Series = field(default_factory=Series)
    gt_tether_end: Series = field(default_factory=Series)
    pose: Series = field(default_factory=Series)
    pose_reel: Series = field(default_factory=Series)
    length_cmd: Series = field(default_factory=Series)
    ugv_path: np.ndarray | None = None
    uav_path: np.ndarray | None = None
    planned: list = field(default_factory=list)
    bag: Path | None = None
    topic_counts: dict = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)
    namespace: str = "/"


def _stamp(msg, fallback_ns: int) -> float:
    header = getattr(msg, "header", None)
    if header is not None:
        ns = int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)
        if ns > 0:
            return ns * 1e-9
    return fallback_ns * 1e-9


def _pose7(p) -> list[float]:
    return [p.position.x, p.position.y, p.position.z,
            p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w]


def _series(rows: list[tuple[float, list[float]]]) -> Series:
    if not rows:
        return Series()
    rows.sort(key=lambda r: r[0])
    t = np.array([r[0] for r in rows], float)
    v = np.array([r[1] for r in rows], float)
    # drop repeated stamps (np.interp needs increasing t)
    keep = np.concatenate([[True], np.diff(t) > 0])
    return Series(t[keep], v[keep])


def _find_bag(folder: Path) -> Path | None:
    for cand in (folder / "bag", folder):
        if (cand / "metadata.yaml").exists() or any(cand.glob("*.mcap")):
            return cand
    found = sorted(folder.glob("**/metadata.yaml"))
    return found[0].parent if found else None


def load_mission(folder: Path | str, topics: dict[str, str] | None = None, namespace: str = "/") -> MissionData:
    """Read ``folder`` (summary.json and the recording in ``folder/bag``) into :class:`MissionData`.

    ``namespace`` (``/team1``) picks one team of a several-team recording: its topics are read
    under that namespace (``/team1/uav/pose``); ``topics`` overrides single names (full names).
    Never raises for a broken or partial folder: problems are listed in ``data.problems``.
    """
    from marsupial_core.frames import team_topic

    folder = Path(folder)
    names = {k: team_topic(v, namespace) for k, v in TOPICS.items()}
    names.update(topics or {})
    data = MissionData(folder=folder)
    data.namespace = "/" + (namespace or "").strip("/")
    summary_path = folder / "summary.json"
    if summary_path.exists():
        try:
            data.summary = json.loads(summary_path.read_text())
        except (OSError, ValueError) as exc:
            data.problems.append(f"summary.json unreadable: {exc}")
    else:
        data.problems.append("no summary.json")
    if not isinstance(data.summary, dict):
        data.problems.append("summary.json is not a JSON object")
        data.summary = {}
    mission_path = folder / "mission.yaml"
    if mission_path.exists():
        try:
            from marsupial_core.validate import load_yaml

            loaded = load_yaml(mission_path.read_bytes(), str(mission_path))
            data.mission = loaded if isinstance(loaded, dict) else {}
        except (OSError, ValueError) as exc:
            data.problems.append(f"mission.yaml unreadable: {exc}")
    world = data.summary.get("world") or data.mission.get("world")
    data.world = world if isinstance(world, str) else None

    bag = _find_bag(folder)
    if bag is None:
        data.problems.append("no recording (bag folder) found")
        return data
    data.bag = bag
    from marsupial.recording import read_messages

    rows: dict[str, list] = {k: [] for k in names}
    counts: dict[str, int] = {}
    by_topic = {v: k for k, v in names.items()}
    try:
        for topic, msgtype, log_ns, msg in read_messages(bag):
            counts[topic] = counts.get(topic, 0) + 1
            key = by_topic.get(topic)
            if key is None:
                continue
            t = _stamp(msg, log_ns)
            if key == "tether":
                try:
                    vals = list(decode_tether_state(list(msg.name), list(msg.position), list(msg.effort)).as_tuple())
                except TetherStateError:   # unnamed joints: take them in the conventional order
                    pos = list(msg.position)
                    eff = list(msg.effort)
                    vals = (pos + [math.nan] * 3)[:3] + [float(eff[0]) if eff else math.nan]
                rows[key].append((t, vals))
            elif key == "imu":
                o = msg.orientation
                rows[key].append((t, [o.x, o.y, o.z, o.w]))
            elif key == "odom":
                rows[key].append((t, _pose7(msg.pose.pose)))
            elif key in ("pose", "pose_reel"):
                p = msg.pose.pose if hasattr(msg.pose, "pose") else msg.pose
                rows[key].append((t, [p.position.x, p.position.y, p.position.z]))
            elif key in ("gt_uav", "gt_ugv", "gt_reel", "gt_tether_end"):
                p = msg.pose.pose if hasattr(msg.pose, "pose") else msg.pose
                rows[key].append((t, _pose7(p)))
            elif key == "length_cmd":
                rows[key].append((t, [float(msg.data)]))
            elif key == "uav_cmd" and hasattr(msg, "pose"):
                rows[key].append((t, [msg.pose.position.x, msg.pose.position.y, msg.pose.position.z]))
            elif key in ("ugv_path", "uav_path"):
                pts = [[ps.pose.position.x, ps.pose.position.y, ps.pose.position.z] for ps in msg.poses]
                if pts:
                    setattr(data, key, np.array(pts, float))
                    data.planned.append((key, str(msg.header.frame_id or "map"), np.array(pts, float)))
    except Exception as exc:  # a truncated or corrupt recording: keep what was read
        data.problems.append(f"recording read stopped early: {type(exc).__name__}: {exc}")
    data.topic_counts = counts
    for key in ("tether", "imu", "odom", "gt_ugv", "gt_reel", "gt_uav", "gt_tether_end", "pose", "pose_reel",
                "length_cmd"):
        setattr(data, key, _series(rows[key]))
        if not rows[key] and key in ("tether", "gt_uav", "gt_ugv"):
            data.problems.append(f"no messages on {names[key]}")
    return data
