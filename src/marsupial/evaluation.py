"""Offline evaluation of a mission recording: localization error per method, drops, durations.

Reads the rosbag2 folder with ``rosbags`` (no ROS), then

- re-runs **every** localizer method (``straight``, ``paper``, ``catenary``) on the recorded
  ``/tether/state`` + ``/uav/imu`` stream, paired by stamp, and compares each estimate with the
  true tether attachment point in the reel frame (``/sim/ground_truth/tether_end`` expressed in
  ``/sim/ground_truth/reel`` at the same stamp);
- scores the in-loop estimates the localizer node published: ``/uav/pose_reel`` against the same
  reel-frame truth, and ``/uav/pose`` against the truth in ``odom`` (``odom`` placed in ``map``
  from the first odometry / carrier ground-truth pair, so odometry drift counts as error);
- counts drops: messages the sim bridge says it published (its last ``/diagnostics``
  ``published./topic`` values) minus messages in the bag, and tether readings that gave no pose.

Error statistics are Euclidean position errors [m]: ``n``, ``mean``, ``median``, ``rmse``,
``p95``, ``max``; plus ``valid_fraction`` (readings that gave a finite estimate) and, where a
covariance exists, ``nees_mean`` (mean squared Mahalanobis distance; 3 for a consistent filter).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from marsupial_core import transforms as tf
from marsupial_core.tether import TetherStateError, decode_tether_state
from marsupial.recording import np_quat, np_vec, read_messages, stamp_ns, topic_counts

TOPICS = ["/tether/state", "/uav/imu", "/sim/ground_truth/reel", "/sim/ground_truth/tether_end",
          "/sim/ground_truth/ugv", "/ugv/odom", "/uav/pose_reel", "/uav/pose", "/diagnostics", "/clock"]


def error_stats(err: np.ndarray, valid_fraction: float | None = None,
                nees: np.ndarray | None = None) -> dict[str, Any]:
    """Summary statistics of position errors ``err`` [m] (finite entries only)."""
    e = np.asarray(err, dtype=float)
    e = e[np.isfinite(e)]
    out: dict[str, Any] = {"n": int(e.size)}
    if e.size:
        out.update(mean=float(e.mean()), median=float(np.median(e)), rmse=float(np.sqrt(np.mean(e * e))),
                   p95=float(np.percentile(e, 95)), max=float(e.max()))
    else:
        out.update(mean=None, median=None, rmse=None, p95=None, max=None)
    if valid_fraction is not None:
        out["valid_fraction"] = float(valid_fraction)
    if nees is not None:
        n = np.asarray(nees, dtype=float)
        n = n[np.isfinite(n)]
        out["nees_mean"] = float(n.mean()) if n.size else None
    return out


@dataclass
class Recording:
    """The streams of a mission bag that the evaluation uses, keyed by stamp [ns]."""

    tether: dict[int, tuple[float, float, float, float]] = field(default_factory=dict)
    imu: dict[int, np.ndarray] = field(default_factory=dict)
    reel: dict[int, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    tether_end: dict[int, np.ndarray] = field(default_factory=dict)
    ugv: dict[int, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    odom: dict[int, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    pose_reel: dict[int, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    pose_odom: dict[int, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    published: dict[str, int] = field(default_factory=dict)
    localizer_diag: dict[str, str] = field(default_factory=dict)
    last_clock_ns: int = 0
    counts: dict[str, int] = field(default_factory=dict)


def _pose_cov(msg) -> tuple[np.ndarray, np.ndarray]:
    c = np.asarray(msg.pose.covariance, dtype=float).reshape(6, 6)[:3, :3]
    return np_vec(msg.pose.pose.position), c


def load_recording(bag: Path | str) -> Recording:
    """Read the evaluation streams of a mission bag."""
    rec = Recording(counts=topic_counts(bag))
    for topic, _, _, msg in read_messages(bag, TOPICS):
        if topic == "/clock":
            rec.last_clock_ns = max(rec.last_clock_ns, int(msg.clock.sec) * 1_000_000_000 + int(msg.clock.nanosec))
            continue
        if topic == "/diagnostics":
            for st in msg.status:
                values = {kv.key: kv.value for kv in st.values}
                if st.name.startswith("sim_bridge"):
                    rec.published = {k[len("published."):]: int(v) for k, v in values.items()
                                     if k.startswith("published.")}
                elif "tether localizer" in st.name:
                    rec.localizer_diag = values
            continue
        t = stamp_ns(msg.header)
        if topic == "/tether/state":
            try:
                rec.tether[t] = decode_tether_state(list(msg.name), list(msg.position), list(msg.effort)).as_tuple()
            except TetherStateError:
                continue
        elif topic == "/uav/imu":
            rec.imu[t] = np_quat(msg.orientation)
        elif topic == "/sim/ground_truth/reel":
            rec.reel[t] = (np_vec(msg.pose.position), np_quat(msg.pose.orientation))
        elif topic == "/sim/ground_truth/tether_end":
            rec.tether_end[t] = np_vec(msg.pose.position)
        elif topic == "/sim/ground_truth/ugv":
            rec.ugv[t] = (np_vec(msg.pose.position), np_quat(msg.pose.orientation))
        elif topic == "/ugv/odom":
            rec.odom[t] = (np_vec(msg.pose.pose.position), np_quat(msg.pose.pose.orientation))
        elif topic == "/uav/pose_reel":
            rec.pose_reel[t] = _pose_cov(msg)
        elif topic == "/uav/pose":
            rec.pose_odom[t] = _pose_cov(msg)
    return rec


def truth_in_reel(rec: Recording) -> dict[int, np.ndarray]:
    """True tether attachment point in the reel frame [m], by stamp."""
    out = {}
    for t, p_map in rec.tether_end.items():
        if t in rec.reel:
            pos, q = rec.reel[t]
            out[t] = tf.quat_to_matrix(q).T @ (p_map - pos)
    return out


def odom_in_map(rec: Recording):
    """``map -> odom`` from the first stamp with both odometry and carrier ground truth, or None."""
    for t in sorted(rec.odom):
        if t in rec.ugv:
            p_o, q_o = rec.odom[t]
            p_m, q_m = rec.ugv[t]
            return tf.compose(p_m, q_m, *tf.invert(p_o, q_o))
    return None


def _nees(err_vec: np.ndarray, cov: np.ndarray) -> float:
    """Squared Mahalanobis distance; NaN when the covariance is not positive definite."""
    try:
        chol = np.linalg.cholesky(cov)
    except np.linalg.LinAlgError:
        return math.nan
    z = np.linalg.solve(chol, err_vec)
    return float(z @ z)


def evaluate(bag: Path | str, params=None, noise=None, methods: tuple[str, ...] | None = None,
             in_loop_method: str | None = None, settle_time: float = 0.0) -> dict[str, Any]:
    """Evaluate a mission bag; returns the JSON-ready ``localization`` / ``drops`` / ``odometry``
    sections of ``summary.json``. With ``settle_time`` [s] > 0 the localization section also has
    ``settled``: the same statistics over readings stamped at or after that time."""
    result = _evaluate(bag, params, noise, methods, in_loop_method, 0)
    if settle_time > 0:
        settled = _evaluate(bag, params, noise, methods, in_loop_method, int(settle_time * 1e9))
        result["localization"]["settled"] = {"after_s": settle_time, **settled["localization"]}
    return result


def _evaluate(bag, params, noise, methods, in_loop_method, t_min_ns: int) -> dict[str, Any]:
    from tether_localizer import METHODS, estimate

    rec = load_recording(bag)
    if t_min_ns > 0:
        rec.tether = {t: v for t, v in rec.tether.items() if t >= t_min_ns}
        rec.pose_reel = {t: v for t, v in rec.pose_reel.items() if t >= t_min_ns}
        rec.pose_odom = {t: v for t, v in rec.pose_odom.items() if t >= t_min_ns}
    truth = truth_in_reel(rec)
    methods = tuple(methods or METHODS)

    # offline: every method on the recorded sensor stream
    stamps = sorted(t for t in rec.tether if t in rec.imu and t in truth)
    offline: dict[str, Any] = {}
    if stamps:
        arr = np.array([rec.tether[t] for t in stamps])
        quat = np.array([rec.imu[t] for t in stamps])
        tru = np.array([truth[t] for t in stamps])
        tension = np.where(np.isfinite(arr[:, 3]), arr[:, 3], np.nan)
        for m in methods:
            est = estimate(m, arr[:, 0], arr[:, 1], arr[:, 2], quat, tension if m == "catenary" else None,
                           params, noise)
            pos = np.asarray(est.position)
            valid = np.isfinite(pos).all(axis=1)
            err = np.linalg.norm(pos - tru, axis=1)
            nees = np.array([_nees(pos[i] - tru[i], est.covariance[i]) if valid[i] else math.nan
                             for i in range(len(stamps))])
            offline[m] = error_stats(err[valid], valid_fraction=float(valid.mean()), nees=nees)
    else:
        offline = {m: error_stats(np.array([]), valid_fraction=0.0) for m in methods}

    # in loop: what the node published
    reel_err, reel_nees = [], []
    for t, (p, c) in rec.pose_reel.items():
        if t in truth:
            d = p - truth[t]
            reel_err.append(float(np.linalg.norm(d)))
            reel_nees.append(_nees(d, c))
    odom_err, odom_nees = [], []
    map_odom = odom_in_map(rec)
    if map_odom is not None:
        odom_from_map = tf.invert(*map_odom)
        for t, (p, c) in rec.pose_odom.items():
            if t in rec.tether_end:
                d = p - tf.transform_point(*odom_from_map, rec.tether_end[t])
                odom_err.append(float(np.linalg.norm(d)))
                odom_nees.append(_nees(d, c))
    n_readings = len(rec.tether)
    in_loop = {
        "method": in_loop_method,
        "pose_reel": error_stats(np.array(reel_err), nees=np.array(reel_nees)),
        "pose_odom": error_stats(np.array(odom_err), nees=np.array(odom_nees)),
        "readings_recorded": n_readings,
        "poses_reel_recorded": len(rec.pose_reel),
        "poses_odom_recorded": len(rec.pose_odom),
        "node_counters": rec.localizer_diag,
    }

    # odometry drift against ground truth (in odom)
    odometry: dict[str, Any] = {}
    if map_odom is not None and rec.odom:
        odom_from_map = tf.invert(*map_odom)
        errs = [float(np.linalg.norm(rec.odom[t][0][:2] - tf.transform_point(*odom_from_map, rec.ugv[t][0])[:2]))
                for t in sorted(rec.odom) if t in rec.ugv]
        odometry = {"position_error": error_stats(np.array(errs)),
                    "final_position_error": errs[-1] if errs else None}

    # drops
    drops: dict[str, Any] = {}
    for topic, published in sorted(rec.published.items()):
        recorded = rec.counts.get(topic, 0)
        drops[topic] = {"published": published, "recorded": recorded,
                        "dropped": max(0, published - recorded)}
    drops["localizer"] = {"tether_readings": n_readings, "poses_reel": len(rec.pose_reel),
                          "readings_without_pose": max(0, n_readings - len(rec.pose_reel))}
    return {"localization": {"offline": offline, "in_loop": in_loop}, "odometry": odometry,
            "drops": drops, "sim_time_s": rec.last_clock_ns * 1e-9, "topics": rec.counts}


def format_table(summary: dict[str, Any]) -> str:
    """A short human-readable table of the localization errors [m]."""
    rows = ["position error [m]       n     mean   median      p95      max  valid"]
    loc = summary.get("localization", {})
    for m, s in loc.get("offline", {}).items():
        rows.append(_row(f"offline {m}", s))
    il = loc.get("in_loop", {})
    if il:
        rows.append(_row(f"in-loop {il.get('method')} reel", il.get("pose_reel", {})))
        rows.append(_row(f"in-loop {il.get('method')} odom", il.get("pose_odom", {})))
    settled = loc.get("settled")
    if settled:
        rows.append(f"after {settled['after_s']:g} s:")
        for m, s in settled.get("offline", {}).items():
            rows.append(_row(f"offline {m}", s))
        sil = settled.get("in_loop", {})
        rows.append(_row(f"in-loop {sil.get('method')} reel", sil.get("pose_reel", {})))
        rows.append(_row(f"in-loop {sil.get('method')} odom", sil.get("pose_odom", {})))
    return "\n".join(rows)


def _row(name: str, s: dict[str, Any]) -> str:
    def f(v):
        return "     -" if v is None else f"{v:8.3f}"
    vf = s.get("valid_fraction")
    return (f"{name:<22}{s.get('n', 0):>5} {f(s.get('mean'))} {f(s.get('median'))} {f(s.get('p95'))} "
            f"{f(s.get('max'))}  {'' if vf is None else f'{vf:.2f}'}")
