"""The one analysis of a mission recording: used by ``summary.json`` (the launcher), the report
(:mod:`marsupial.mission_report`) and ``marsupial mission evaluate``.

Reads the rosbag2 folder with ``rosbags`` (no ROS), then

- parses the streams (:func:`load_recording`; tether readings with the one ``/tether/state``
  codec of :mod:`marsupial_core.tether`);
- places the truth in the reel frame (:func:`truth_in_reel`): the true tether attachment point
  (``/sim/ground_truth/tether_end``, or the UAV centre moved by the attachment offset) in the true
  reel pose (``/sim/ground_truth/reel``, or the carrier's pose with the recorded reel mount), at the
  same stamp;
- re-runs **every** localizer method on the recorded ``/tether/state`` + ``/uav/imu`` stream, paired
  by stamp, through :func:`run_estimators` (the one call of ``tether_localizer.estimate``);
- scores the in-loop estimates the localizer node published: ``/uav/pose_reel`` against the same
  reel-frame truth, and ``/uav/pose`` against the truth in ``odom`` (``odom`` placed in ``map``
  from the first odometry / carrier ground-truth pair, :func:`odom_in_map`, so odometry drift
  counts as error);
- counts drops: messages the sim bridge says it published (its last ``/diagnostics``
  ``published./topic`` values) minus messages in the bag, and tether readings that gave no pose.

Error statistics (:func:`error_stats`) are Euclidean position errors [m]: ``n``, ``mean``,
``median``, ``rmse``, ``p95``, ``max``; plus ``valid_fraction`` (readings that gave a finite
estimate) and, where a covariance exists, ``nees_mean`` (mean squared Mahalanobis distance; 3 for
a consistent filter).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from marsupial_core import frames
from marsupial_core import transforms as tf
from marsupial_core.tether import TetherStateError, decode_tether_state

from marsupial.recording import np_quat, np_vec, read_messages, stamp_ns, topic_counts

TOPICS = ["/tether/state", "/uav/imu", "/sim/ground_truth/reel", "/sim/ground_truth/tether_end",
          "/sim/ground_truth/ugv", "/sim/ground_truth/uav", "/ugv/odom", "/ugv/reel_mount", "/uav/pose_reel",
          "/uav/pose", "/diagnostics", "/clock"]

Pose = tuple[np.ndarray, np.ndarray]


def physical_params():
    """:class:`tether_localizer.LocalizerParams` matching the sim's UAV and tether."""
    from marsupial_sim.config import SimConfig
    from tether_localizer import LocalizerParams

    cfg = SimConfig()
    return LocalizerParams(uav_weight_n=cfg.uav.mass_kg * cfg.gravity_m_s2,
                           tether_density_kg_m=cfg.tether.linear_density_kg_m,
                           gravity_m_s2=cfg.gravity_m_s2)


def localizer_noise(settings=None):
    """:class:`tether_localizer.SensorNoise` of a mission's ``localizer`` section (its noise model:
    ``noise_length`` [m], ``noise_angle`` [rad], ``noise_lean`` [rad], ``noise_tension`` [N]);
    None = the defaults."""
    from tether_localizer import SensorNoise

    if settings is None:
        return None
    return SensorNoise(length_m=settings.noise_length, elevation_rad=settings.noise_angle,
                       azimuth_rad=settings.noise_angle, lean_rad=settings.noise_lean,
                       tension_n=settings.noise_tension)


def recorded_mission_noise(mission: dict | None):
    """:func:`localizer_noise` for the ``localizer`` section of a mission file as the launcher saved
    it (``OUT/mission.yaml``, parsed; missing or bad fields take the defaults)."""
    from marsupial.mission import LocalizerSettings

    raw = mission.get("localizer") if isinstance(mission, dict) else None
    raw = raw if isinstance(raw, dict) else {}
    keys = ("noise_length", "noise_angle", "noise_lean", "noise_tension")
    try:
        ls = LocalizerSettings(**{k: float(raw[k]) for k in keys if k in raw})
    except (TypeError, ValueError):
        ls = LocalizerSettings()
    return localizer_noise(ls)


def mission_of_bag(bag: Path | str) -> dict:
    """The mission file saved beside a recording (``OUT/mission.yaml`` for ``OUT/bag``), parsed; {}."""
    from marsupial_core.validate import load_yaml

    path = Path(bag).parent / "mission.yaml"
    try:
        # the strict loader, as the launcher's: 5e-1 is a number, duplicate keys an error
        data = load_yaml(path.read_bytes(), str(path)) if path.exists() else {}
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


# ------------------------------------------------------------------------------- statistics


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


def nees(err_vec: np.ndarray, cov: np.ndarray) -> float:
    """Squared Mahalanobis distance; NaN when the covariance is not positive definite."""
    try:
        chol = np.linalg.cholesky(cov)
    except np.linalg.LinAlgError:
        return math.nan
    z = np.linalg.solve(chol, err_vec)
    return float(z @ z)


# ------------------------------------------------------------------------------- recording


@dataclass
class Recording:
    """The streams of a mission bag that the analysis uses, keyed by stamp [ns]."""

    tether: dict[int, tuple[float, float, float, float]] = field(default_factory=dict)
    imu: dict[int, np.ndarray] = field(default_factory=dict)
    reel: dict[int, Pose] = field(default_factory=dict)
    tether_end: dict[int, np.ndarray] = field(default_factory=dict)
    ugv: dict[int, Pose] = field(default_factory=dict)
    uav: dict[int, Pose] = field(default_factory=dict)
    odom: dict[int, Pose] = field(default_factory=dict)
    pose_reel: dict[int, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    pose_odom: dict[int, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    reel_mount: Pose | None = None
    published: dict[str, int] = field(default_factory=dict)
    localizer_diag: dict[str, str] = field(default_factory=dict)
    last_clock_ns: int = 0
    counts: dict[str, int] = field(default_factory=dict)

    def after(self, t_min_ns: int) -> "Recording":
        """The same recording with the estimates' inputs and outputs from ``t_min_ns`` on."""
        out = Recording(**vars(self))
        out.tether = {t: v for t, v in self.tether.items() if t >= t_min_ns}
        out.pose_reel = {t: v for t, v in self.pose_reel.items() if t >= t_min_ns}
        out.pose_odom = {t: v for t, v in self.pose_odom.items() if t >= t_min_ns}
        return out


def _pose_cov(msg) -> tuple[np.ndarray, np.ndarray]:
    c = np.asarray(msg.pose.covariance, dtype=float).reshape(6, 6)[:3, :3]
    return np_vec(msg.pose.pose.position), c


def load_recording(bag: Path | str, namespace: str = "/") -> Recording:
    """Read the analysis streams of a mission bag; ``namespace`` (``/team1``) picks one team of a
    recording of several (its topics ``/team1/uav/pose``, ...; ``/clock`` and ``/diagnostics`` are
    shared, the team's statuses there are named ``team1/...``)."""
    names = {frames.team_topic(t, namespace): t for t in TOPICS}
    team = "/" + (namespace or "").strip("/")
    status_prefix = "" if team == "/" else team.strip("/") + "/"
    rec = Recording(counts=topic_counts(bag))
    for full, _, _, msg in read_messages(bag, list(names)):
        topic = names.get(full, full)
        if topic == "/clock":
            rec.last_clock_ns = max(rec.last_clock_ns, int(msg.clock.sec) * 1_000_000_000 + int(msg.clock.nanosec))
            continue
        if topic == "/diagnostics":
            for st in msg.status:
                if not st.name.startswith(status_prefix) or (not status_prefix and "/" in st.name.split(":")[0]):
                    continue   # another team's status
                name = st.name[len(status_prefix):]
                values = {kv.key: kv.value for kv in st.values}
                if name.startswith("sim_bridge"):
                    rec.published = {k[len("published."):]: int(v) for k, v in values.items()
                                     if k.startswith("published.")}
                elif "tether localizer" in name:
                    rec.localizer_diag = values
            continue
        if topic == "/ugv/reel_mount":
            rec.reel_mount = (np_vec(msg.pose.position), np_quat(msg.pose.orientation))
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
        elif topic == "/sim/ground_truth/uav":
            rec.uav[t] = (np_vec(msg.pose.position), np_quat(msg.pose.orientation))
        elif topic == "/ugv/odom":
            rec.odom[t] = (np_vec(msg.pose.pose.position), np_quat(msg.pose.pose.orientation))
        elif topic == "/uav/pose_reel":
            rec.pose_reel[t] = _pose_cov(msg)
        elif topic == "/uav/pose":
            rec.pose_odom[t] = _pose_cov(msg)
    return rec


# ------------------------------------------------------------------------------- frames


def reel_mount_of(rec: Recording, fallback_xyz=None, fallback_rpy=None) -> Pose:
    """``base_link -> reel``: as recorded (``/ugv/reel_mount``), else ``fallback_*`` (e.g. the
    mission's), else the default mount."""
    if rec.reel_mount is not None:
        return rec.reel_mount
    return frames.reel_mount(frames.DEFAULT_REEL_MOUNT_XYZ if fallback_xyz is None else fallback_xyz,
                             frames.DEFAULT_REEL_MOUNT_RPY if fallback_rpy is None else fallback_rpy)


def floor_z(rec: Recording, fallback_xyz=None) -> float:
    """The floor's height in the reel frame [m] from the recorded reel mount (``base_link`` on the
    ground): ``-(reel height above base_link)``."""
    return frames.floor_z_in_reel(reel_mount_of(rec, fallback_xyz)[0])


def reel_in_map(rec: Recording, fallback_mount_xyz=None) -> dict[int, Pose]:
    """True reel pose in ``map`` by stamp: ``/sim/ground_truth/reel``, or (not recorded) the
    carrier's true pose composed with the reel mount."""
    if rec.reel:
        return rec.reel
    mount = reel_mount_of(rec, fallback_mount_xyz)
    return {t: tf.compose(p, q, *mount) for t, (p, q) in rec.ugv.items()}


def attachment_in_map(rec: Recording) -> dict[int, np.ndarray]:
    """True tether attachment point in ``map`` [m] by stamp: ``/sim/ground_truth/tether_end``, or
    (not recorded) the UAV's centre moved by the attachment offset in its attitude."""
    if rec.tether_end:
        return rec.tether_end
    return {t: frames.attachment_from_centre(p, q) for t, (p, q) in rec.uav.items()}


def truth_in_reel(rec: Recording, fallback_mount_xyz=None) -> dict[int, np.ndarray]:
    """True tether attachment point in the reel frame [m], by stamp."""
    reel = reel_in_map(rec, fallback_mount_xyz)
    out = {}
    for t, p_map in attachment_in_map(rec).items():
        if t in reel:
            pos, q = reel[t]
            out[t] = tf.quat_to_matrix(q).T @ (p_map - pos)
    return out


def odom_in_map(rec: Recording) -> Pose | None:
    """``map -> odom`` from the first stamp with both odometry and carrier ground truth, or None."""
    for t in sorted(rec.odom):
        if t in rec.ugv:
            return frames.odom_in_map_from(rec.odom[t], rec.ugv[t])
    return None


# ------------------------------------------------------------------------------- estimators


def run_estimators(tether: np.ndarray, quat: np.ndarray, methods: tuple[str, ...], params=None, noise=None,
                   floor_z: float | None = None) -> dict[str, Any]:
    """Every method on readings ``tether`` (N, 4: length [m], elevation, azimuth [rad], tension [N],
    NaN = unknown) with UAV attitudes ``quat`` (N, 4, xyzw, reel frame): the one place that calls
    ``tether_localizer.estimate``. The reel tension is given to ``catenary`` only.

    Args:
        floor_z: the floor's height in the reel frame [m] (:func:`floor_z`); ``catenary`` uses it
            for a tether lying on the floor.

    Returns:
        ``{method: tether_localizer.Estimate}``.
    """
    from tether_localizer import estimate

    tether = np.asarray(tether, dtype=float).reshape(-1, 4)
    tension = np.where(np.isfinite(tether[:, 3]), tether[:, 3], np.nan)
    return {m: estimate(m, tether[:, 0], tether[:, 1], tether[:, 2], quat, tension if m == "catenary" else None,
                        params, noise, floor_z=floor_z)
            for m in methods}


@dataclass
class OfflineResult:
    """Every method re-run on the recorded stream: ``stamps`` [ns] (N,), ``truth`` in the reel
    frame (N, 3) [m], and per method ``position`` (N, 3), ``covariance`` (N, 3, 3), ``error`` (N,)
    [m] (NaN where the estimate is not finite), ``nees`` (N,)."""

    stamps: np.ndarray
    truth: np.ndarray
    position: dict[str, np.ndarray] = field(default_factory=dict)
    covariance: dict[str, np.ndarray] = field(default_factory=dict)
    error: dict[str, np.ndarray] = field(default_factory=dict)
    nees: dict[str, np.ndarray] = field(default_factory=dict)
    status: dict[str, np.ndarray] = field(default_factory=dict)

    def stats(self, method: str, t_min_ns: int = 0) -> dict[str, Any]:
        """:func:`error_stats` of ``method`` over readings stamped at or after ``t_min_ns``, with
        ``ok_fraction``: the share of readings the localizer called ``ok`` (or only ``grounded``,
        which is information, not a warning)."""
        sel = self.stamps >= t_min_ns
        if not np.any(sel) or method not in self.error:
            return error_stats(np.array([]), valid_fraction=0.0)
        err = self.error[method][sel]
        valid = np.isfinite(err)
        out = error_stats(err[valid], valid_fraction=float(valid.mean()), nees=self.nees[method][sel])
        if method in self.status:
            from tether_localizer.status import Status

            st = self.status[method][sel]
            out["ok_fraction"] = float(((st & ~int(Status.GROUNDED)) == 0).mean())
        return out


def offline(rec: Recording, methods: tuple[str, ...], params=None, noise=None,
            fallback_mount_xyz=None) -> OfflineResult:
    """Re-run ``methods`` on every recorded tether reading that has an IMU sample and the truth at
    its stamp."""
    truth = truth_in_reel(rec, fallback_mount_xyz)
    stamps = sorted(t for t in rec.tether if t in rec.imu and t in truth)
    res = OfflineResult(stamps=np.asarray(stamps, dtype=np.int64),
                        truth=np.array([truth[t] for t in stamps]).reshape(-1, 3))
    if not stamps:
        return res
    arr = np.array([rec.tether[t] for t in stamps])
    quat = np.array([rec.imu[t] for t in stamps])
    for m, est in run_estimators(arr, quat, methods, params, noise, floor_z(rec, fallback_mount_xyz)).items():
        pos = np.asarray(est.position, dtype=float).reshape(-1, 3)
        cov = np.asarray(est.covariance, dtype=float).reshape(-1, 3, 3)
        valid = np.isfinite(pos).all(axis=1)
        err = np.where(valid, np.linalg.norm(pos - res.truth, axis=1), np.nan)
        res.position[m], res.covariance[m], res.error[m] = pos, cov, err
        res.status[m] = np.asarray(est.status, dtype=np.int64).reshape(-1)
        res.nees[m] = np.array([nees(pos[i] - res.truth[i], cov[i]) if valid[i] else math.nan
                                for i in range(len(stamps))])
    return res


@dataclass
class InLoopErrors:
    """Errors [m] of what the localizer node published, by stamp [ns]: ``pose_reel`` against the
    reel-frame truth, ``pose_odom`` against the truth in ``odom``; each ``(stamps, error, nees)``."""

    pose_reel: tuple[np.ndarray, np.ndarray, np.ndarray]
    pose_odom: tuple[np.ndarray, np.ndarray, np.ndarray]


def in_loop(rec: Recording, fallback_mount_xyz=None) -> InLoopErrors:
    """Score ``/uav/pose_reel`` and ``/uav/pose`` against the truth at their stamps."""
    truth = truth_in_reel(rec, fallback_mount_xyz)
    reel = [(t, float(np.linalg.norm(p - truth[t])), nees(p - truth[t], c))
            for t, (p, c) in rec.pose_reel.items() if t in truth]
    odom = []
    map_odom = odom_in_map(rec)
    if map_odom is not None:
        odom_from_map = tf.invert(*map_odom)
        attach = attachment_in_map(rec)
        for t, (p, c) in rec.pose_odom.items():
            if t in attach:
                d = p - tf.transform_point(*odom_from_map, attach[t])
                odom.append((t, float(np.linalg.norm(d)), nees(d, c)))

    def cols(rows):
        if not rows:
            return np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0)
        t, e, n = zip(*rows)
        return np.asarray(t, dtype=np.int64), np.asarray(e, dtype=float), np.asarray(n, dtype=float)

    return InLoopErrors(pose_reel=cols(reel), pose_odom=cols(odom))


# ------------------------------------------------------------------------------- summary


def evaluate(bag: Path | str, params=None, noise=None, methods: tuple[str, ...] | None = None,
             in_loop_method: str | None = None, settle_time: float = 0.0, namespace: str = "/") -> dict[str, Any]:
    """Evaluate a mission bag; returns the JSON-ready ``localization`` / ``drops`` / ``odometry``
    sections of ``summary.json``. With ``settle_time`` [s] > 0 the localization section also has
    ``settled``: the same statistics over readings stamped at or after that time. ``namespace``
    picks one team of a several-team recording (:func:`load_recording`)."""
    from tether_localizer import METHODS

    rec = load_recording(bag, namespace)
    methods = tuple(methods or METHODS)
    off = offline(rec, methods, params, noise)
    result = _summary(rec, off, methods, in_loop_method, 0)
    if settle_time > 0:
        settled = _summary(rec, off, methods, in_loop_method, int(settle_time * 1e9))
        result["localization"]["settled"] = {"after_s": settle_time, **settled["localization"]}
    return result


def _summary(rec: Recording, off: OfflineResult, methods, in_loop_method, t_min_ns: int) -> dict[str, Any]:
    if t_min_ns > 0:
        rec = rec.after(t_min_ns)
    offline_stats = {m: off.stats(m, t_min_ns) for m in methods}
    il = in_loop(rec)
    n_readings = len(rec.tether)
    in_loop_section = {
        "method": in_loop_method,
        "pose_reel": error_stats(il.pose_reel[1], nees=il.pose_reel[2]),
        "pose_odom": error_stats(il.pose_odom[1], nees=il.pose_odom[2]),
        "readings_recorded": n_readings,
        "poses_reel_recorded": len(rec.pose_reel),
        "poses_odom_recorded": len(rec.pose_odom),
        "node_counters": rec.localizer_diag,
    }

    # odometry drift against ground truth (in odom)
    odometry: dict[str, Any] = {}
    map_odom = odom_in_map(rec)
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
    return {"localization": {"offline": offline_stats, "in_loop": in_loop_section}, "odometry": odometry,
            "drops": drops, "sim_time_s": rec.last_clock_ns * 1e-9, "topics": rec.counts}


def format_table(summary: dict[str, Any]) -> str:
    """A short human-readable table of the localization errors [m]."""
    rows = ["position error [m]       n     mean   median      p95      max  valid    ok"]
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
    vf, okf = s.get("valid_fraction"), s.get("ok_fraction")
    return (f"{name:<22}{s.get('n', 0):>5} {f(s.get('mean'))} {f(s.get('median'))} {f(s.get('p95'))} "
            f"{f(s.get('max'))}  {'' if vf is None else f'{vf:.2f}'}"
            f"{'' if okf is None else f'  {okf:.2f}'}").rstrip()
