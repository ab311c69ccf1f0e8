"""Mission report: ``report.md`` and a self-contained ``report.html`` (PNGs embedded) written into
a mission output folder, from its recording and ``summary.json``.

What it shows: a top-down map of the world with the UGV and UAV paths (truth vs what the system
believed), the localization error over time of every method (the mission's own online estimate,
and all three estimators re-run offline on the recorded tether and IMU stream), and the tether
length, length command and tension over time.
"""

from __future__ import annotations

import base64
import html
import importlib.util
import json
import logging
import math
from pathlib import Path

import numpy as np

from marsupial_core import frames
from marsupial_core import transforms as tf

from marsupial import evaluation
from marsupial.mission_report.data import MissionData, Series, load_mission

log = logging.getLogger(__name__)

METHODS = ("straight", "paper", "catenary")
COLORS = {"straight": "tab:red", "paper": "tab:orange", "catenary": "tab:green", "online": "tab:blue"}


def _nearest(series: Series, t: np.ndarray) -> np.ndarray:
    idx = np.clip(np.searchsorted(series.t, t), 0, len(series.t) - 1)
    prev = np.clip(idx - 1, 0, len(series.t) - 1)
    use_prev = np.abs(series.t[prev] - t) < np.abs(series.t[idx] - t)
    return np.where(use_prev, prev, idx)


class Analysis:
    """The report's view of :mod:`marsupial.evaluation` (the one analysis of a recording, as in
    ``summary.json``): error series per method and of the online estimate (times relative to the
    first message [s]), estimates placed in ``map``, the ``odom`` alignment; plus interpolated
    truth for the plots."""

    def __init__(self, data: MissionData, methods: tuple[str, ...] = METHODS) -> None:
        self.data = data
        self.methods = methods
        starts = [s.t[0] for s in (data.tether, data.gt_uav, data.gt_ugv, data.odom, data.pose) if len(s)]
        self.t0 = min(starts) if starts else 0.0
        self.attach = np.array(frames.UAV_TETHER_ATTACHMENT, float)
        raw_mount = data.mission.get("reel_mount") if isinstance(data.mission.get("reel_mount"), dict) else {}
        self.mission_mount_xyz = raw_mount.get("xyz")
        self.errors: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self.estimates_map: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self.method_stats: dict[str, dict] = {}
        self.map_from_odom: tuple[np.ndarray, np.ndarray] | None = None
        self.notes: list[str] = []
        self.rec = None
        if data.bag is not None:
            try:
                self.rec = evaluation.load_recording(data.bag, getattr(data, "namespace", "/"))
            except Exception as exc:  # a truncated recording: MissionData has what could be read
                self.notes.append(f"recording not analysed: {type(exc).__name__}: {exc}")
        mount = evaluation.reel_mount_of(self.rec, self.mission_mount_xyz) if self.rec is not None else \
            frames.reel_mount(self.mission_mount_xyz or frames.DEFAULT_REEL_MOUNT_XYZ)
        self.mount = np.asarray(mount[0], float)
        if self.rec is not None:
            self.map_from_odom = evaluation.odom_in_map(self.rec)
            self._errors()

    # -- frames (interpolated, for the plots)
    def reel_pose_at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """Reel position (N, 3) and rotation (N, 3, 3) in map at ``t`` (ground truth)."""
        d = self.data
        if len(d.gt_reel):
            p = d.gt_reel.at(t)[:, :3]
            R = tf.quat_to_matrix(d.gt_reel.v[_nearest(d.gt_reel, t), 3:7])
            return p, R
        if len(d.gt_ugv):
            p = d.gt_ugv.at(t)[:, :3]
            R = tf.quat_to_matrix(d.gt_ugv.v[_nearest(d.gt_ugv, t), 3:7])
            return p + R @ self.mount, R
        return None

    def uav_truth_at(self, t: np.ndarray) -> np.ndarray | None:
        """UAV tether attachment point in map at ``t`` [m]: ``/sim/ground_truth/tether_end`` when
        recorded, else the UAV's centre of mass moved by the attachment offset."""
        d = self.data
        if len(d.gt_tether_end):
            return d.gt_tether_end.at(t)[:, :3]
        if not len(d.gt_uav):
            return None
        p = d.gt_uav.at(t)[:, :3]
        R = tf.quat_to_matrix(d.gt_uav.v[_nearest(d.gt_uav, t), 3:7])
        return p + R @ self.attach

    def odom_to_map(self, pts: np.ndarray) -> np.ndarray:
        """Points in ``odom`` to ``map`` with the start-time alignment (odometry drift shows)."""
        if self.map_from_odom is None:
            return pts
        return tf.transform_points(*self.map_from_odom, pts)

    # -- errors (the summary's analysis)
    def _errors(self) -> None:
        rec = self.rec
        if not rec.tether or not (rec.uav or rec.tether_end):
            return
        if not (rec.reel or rec.ugv):
            self.notes.append("no UGV/reel ground truth: offline estimators not evaluated")
        else:
            if importlib.util.find_spec("tether_localizer") is None:   # optional for reports
                self.notes.append("tether_localizer not installed: offline estimators skipped")
            else:
                self._offline()
        method = self._online_method()
        il = evaluation.in_loop(rec, self.mission_mount_xyz)
        if len(il.pose_odom[0]) and self.map_from_odom is not None:
            t, err, n = il.pose_odom
            name = f"online ({method}, /uav/pose)"
            self.errors[name] = (t * 1e-9 - self.t0, err)
            self.method_stats[name] = evaluation.error_stats(err, nees=n)
            pts = np.array([rec.pose_odom[k][0] for k in t.tolist()])
            self.estimates_map["online"] = (t * 1e-9 - self.t0, self.odom_to_map(pts))
        elif len(il.pose_reel[0]):
            t, err, n = il.pose_reel
            name = f"online ({method}, /uav/pose_reel)"
            self.errors[name] = (t * 1e-9 - self.t0, err)
            self.method_stats[name] = evaluation.error_stats(err, nees=n)
            reel = evaluation.reel_in_map(rec, self.mission_mount_xyz)
            self.estimates_map["online"] = (t * 1e-9 - self.t0, np.array(
                [tf.transform_point(*reel[k], rec.pose_reel[k][0]) for k in t.tolist()]).reshape(-1, 3))

    def _offline(self) -> None:
        rec = self.rec
        try:
            off = evaluation.offline(rec, self.methods, _physical_params(), self._noise(), self.mission_mount_xyz)
        except Exception as exc:
            self.notes.append(f"offline estimators failed: {exc}")
            return
        if not len(off.stamps):
            return
        t = off.stamps * 1e-9 - self.t0
        reel = evaluation.reel_in_map(rec, self.mission_mount_xyz)
        p_reel = np.array([reel[k][0] for k in off.stamps.tolist()])
        q_reel = np.array([reel[k][1] for k in off.stamps.tolist()])
        for m in self.methods:
            self.errors[m] = (t, off.error[m])
            self.estimates_map[m] = (t, tf.transform_points(p_reel, q_reel, off.position[m]))
            self.method_stats[m] = off.stats(m)

    def _noise(self):
        """The localizer noise of the mission that ran (as the launcher's summary uses it)."""
        return evaluation.recorded_mission_noise(self.data.mission)

    def _online_method(self) -> str:
        s = self.data.summary
        loc = self.data.mission.get("localizer") if isinstance(self.data.mission.get("localizer"), dict) else {}
        m = s.get("localizer_method") or s.get("method") or (s.get("localizer") or {}).get("method") \
            if isinstance(s.get("localizer", {}), dict) else s.get("localizer_method")
        m = m or loc.get("method")
        return str(m) if m else "mission's method"

    def stats(self) -> dict[str, dict[str, float]]:
        """Per series: the summary's statistics (``n``, ``mean``, ``median``, ``rmse``, ``p95``,
        ``max``, ``nees_mean``; offline methods also ``valid_fraction``) and, for the report's
        table, ``mean_m``, ``rms_m``, ``max_m``, ``final_m`` [m]."""
        out = {}
        for name, (_, e) in self.errors.items():
            e = e[np.isfinite(e)]
            st = dict(self.method_stats.get(name) or evaluation.error_stats(e))
            if e.size:
                st.update(mean_m=float(e.mean()), rms_m=float(np.sqrt(np.mean(e * e))), max_m=float(e.max()),
                          final_m=float(e[-1]), n=int(e.size))
            else:
                st.update(mean_m=math.nan, rms_m=math.nan, max_m=math.nan, final_m=math.nan, n=0)
            out[name] = st
        return out


def _physical_params():
    try:
        return evaluation.physical_params()
    except ImportError:  # the sim is optional for reports: the paper's constants
        return None


# ---------------------------------------------------------------------------------------- plots

def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _legend_grid(ax, fontsize: int = 8, **legend) -> None:
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=fontsize, **legend)


def _save(plt, fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _draw_world(ax, world) -> None:
    """The world's bounds (dashed) and its walls and debris (top view) on ``ax``; nothing for None."""
    if world is None:
        return
    from matplotlib.patches import Polygon, Rectangle

    lo, hi = world.bounds_min, world.bounds_max
    ax.add_patch(Rectangle((lo[0], lo[1]), hi[0] - lo[0], hi[1] - lo[1], fill=False, ls="--",
                           color="0.5", label=f"world '{world.name}' bounds"))
    for box in world.obstacles:
        hx, hy = box.size[0] / 2, box.size[1] / 2
        c, s = math.cos(box.yaw), math.sin(box.yaw)
        corners = [(box.center[0] + c * x - s * y, box.center[1] + s * x + c * y)
                   for x, y in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy))]
        ax.add_patch(Polygon(corners, closed=True, color="0.55" if box.kind == "wall" else "tan", alpha=0.8))


def _load_world(name: str | None):
    if not name:
        return None
    try:
        from marsupial_core.world import load_world

        return load_world(name)
    except Exception as exc:  # unknown world: the map is drawn without obstacles
        log.info("world %r not loaded: %s", name, exc)
        return None


def plot_map(an: Analysis, path: Path) -> Path:
    """Top-down map: world bounds and obstacles, UGV and UAV paths, truth vs estimate."""
    plt = _plt()
    d = an.data
    world = _load_world(d.world)
    fig, ax = plt.subplots(figsize=(9.5, 6))
    _draw_world(ax, world)
    if len(d.gt_ugv):
        ax.plot(d.gt_ugv.v[:, 0], d.gt_ugv.v[:, 1], color="k", lw=2, label="UGV truth")
        ax.plot(*d.gt_ugv.v[0, :2], "ks", ms=7)
    if len(d.odom):
        o = an.odom_to_map(d.odom.v[:, :3])
        ax.plot(o[:, 0], o[:, 1], color="k", lw=1, ls="--", label="UGV odometry")
    if len(d.gt_uav):
        truth = an.uav_truth_at(d.gt_uav.t)
        ax.plot(truth[:, 0], truth[:, 1], color="tab:purple", lw=2, label="UAV truth")
        ax.plot(*truth[0, :2], "o", color="tab:purple", ms=6, label="UAV start")
        ax.plot(*truth[-1, :2], "^", color="tab:purple", ms=7, label="UAV end")
    if "online" in an.estimates_map:
        pts = an.estimates_map["online"][1]
        ax.plot(pts[:, 0], pts[:, 1], color=COLORS["online"], lw=1, alpha=0.8, label="UAV estimate (online)")
    styles = {"ugv_path": ":", "uav_path": "-."}
    labelled: set[str] = set()
    for name, frame, p in getattr(d, "planned", []):
        if frames.canonical(frame) == frames.ODOM:   # the planner publishes in (team1/)odom: place it with the start-time alignment
            p = an.odom_to_map(p)
        ax.plot(p[:, 0], p[:, 1], ls=styles[name], color="tab:gray", lw=1.6, zorder=5,
                label=None if name in labelled else f"planned {name.replace('_', ' ')}")
        labelled.add(name)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (map)")
    ax.set_ylabel("y [m] (map)")
    ax.set_title("Top-down map")
    _legend_grid(ax, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return _save(plt, fig, path)


def plot_errors(an: Analysis, path: Path) -> Path:
    """Localization error over time, one line per method."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 3.6))
    for name, (t, e) in an.errors.items():
        key = name if name in COLORS else "online"
        ax.plot(t, e, color=COLORS.get(key), lw=1.6 if key == "online" else 1.1,
                label=name if key == "online" else f"{name} (offline)")
    if not an.errors:
        ax.text(0.5, 0.5, "no error series: tether or ground-truth topics missing", ha="center",
                transform=ax.transAxes)
    if an.errors:
        ax.set_yscale("log")   # mm (a good estimator) to tens of m (a diverging one) on one plot
        ax.set_ylim(bottom=1e-3)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("localization error [m] (log)")
    ax.set_title("Localization error (estimate vs ground truth)")
    _legend_grid(ax)
    return _save(plt, fig, path)


def plot_tether(an: Analysis, path: Path) -> Path:
    """Tether length (measured, commanded) and reel tension over time."""
    plt = _plt()
    d = an.data
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 4.8), sharex=True)
    if len(d.tether):
        ax1.plot(d.tether.t - an.t0, d.tether.v[:, 0], label="paid out (encoder)")
        ax2.plot(d.tether.t - an.t0, d.tether.v[:, 3], color="tab:brown", label="reel tension")
    if len(d.length_cmd):
        ax1.step(d.length_cmd.t - an.t0, d.length_cmd.v[:, 0], where="post", ls="--", label="length command")
    if len(d.gt_uav) and len(d.tether):
        reel = an.reel_pose_at(d.tether.t)
        truth = an.uav_truth_at(d.tether.t)
        if reel is not None:
            ax1.plot(d.tether.t - an.t0, np.linalg.norm(truth - reel[0], axis=1), color="0.5", lw=0.8,
                     label="reel-UAV distance (truth)")
    ax1.set_ylabel("tether length [m]")
    ax2.set_ylabel("tension [N]")
    ax2.set_xlabel("time [s]")
    for ax in (ax1, ax2):
        _legend_grid(ax)
    ax1.set_title("Tether")
    return _save(plt, fig, path)


# ---------------------------------------------------------------------------------------- text

def _fmt(v) -> str:
    if isinstance(v, bool) or v is None:
        return str(v)
    if isinstance(v, float):
        return "n/a" if not math.isfinite(v) else f"{v:.4g}"
    return html.escape(str(v)) if isinstance(v, str) else str(v)


def _flatten(d, prefix: str = "", depth: int = 0) -> list[tuple[str, object]]:
    out = []
    if not isinstance(d, dict):
        return out
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and depth < 2:
            out += _flatten(v, key + ".", depth + 1)
        elif isinstance(v, (int, float, str, bool)) or v is None:
            out.append((key, v))
    return out


def _summary_localization(summary: dict) -> list[tuple[str, dict]]:
    """Rows of the ``localization`` section of the launcher's summary.json, if present."""
    loc = summary.get("localization") if isinstance(summary, dict) else None
    if not isinstance(loc, dict):
        return []
    rows = []
    for m, st in (loc.get("offline") or {}).items():
        if isinstance(st, dict):
            rows.append((f"offline {m}", st))
    il = loc.get("in_loop") or {}
    for key in ("pose_reel", "pose_odom"):
        if isinstance(il.get(key), dict):
            rows.append((f"in loop {il.get('method')} {key}", il[key]))
    return rows


def _headline(an: Analysis, stats: dict) -> str:
    d = an.data
    dur = 0.0
    for s in (d.tether, d.gt_uav, d.odom):
        if len(s):
            dur = max(dur, s.t[-1] - an.t0)
    parts = [f"{dur:.1f} s recorded"]
    if len(d.gt_ugv) > 1:
        parts.append(f"UGV drove {float(np.sum(np.linalg.norm(np.diff(d.gt_ugv.v[:, :2], axis=0), axis=1))):.2f} m")
    if len(d.tether):
        parts.append(f"tether {np.nanmin(d.tether.v[:, 0]):.2f}–{np.nanmax(d.tether.v[:, 0]):.2f} m")
    online = [k for k in stats if k.startswith("online")]
    if online:
        parts.append(f"online localization error mean {_fmt(stats[online[0]]['mean_m'])} m")
    best = min((k for k in stats if k in METHODS and stats[k]["n"]), key=lambda k: stats[k]["mean_m"], default=None)
    if best:
        parts.append(f"best estimator offline: {best} ({_fmt(stats[best]['mean_m'])} m mean)")
    return "; ".join(parts) + "."


def _summary_teams(out: Path) -> dict[str, dict]:
    """The ``teams`` sections of ``out/summary.json`` (empty: a single-team run or no summary)."""
    try:
        summary = json.loads((out / "summary.json").read_text())
    except (OSError, ValueError):
        return {}
    teams = summary.get("teams") if isinstance(summary, dict) else None
    return {str(k): v for k, v in teams.items() if isinstance(v, dict)} if isinstance(teams, dict) else {}


def write_report(out_dir: Path | str, methods: tuple[str, ...] = METHODS, namespace: str | None = None) -> Path:
    """Write ``report.md``, ``report.html`` and the report PNGs into the mission folder.

    Args:
        out_dir: a mission output folder (``bag/`` recording and ``summary.json``).
        methods: estimators re-run offline on the recorded tether stream.
        namespace: the team to report on in a several-team recording (``/team1``; ``/`` = the
            root). None (default): every team of summary.json's ``teams`` -- one report per team
            (``report_team1.md``, ...) and ``report.md`` over all of them (a map with every team's
            paths, each team's errors and verdict) --, else the root namespace.

    Returns:
        Path of ``report.md``. A folder with missing parts still gets a report that lists what
        is missing.
    """
    out = Path(out_dir)
    teams = _summary_teams(out) if namespace is None else {}
    if teams:
        return _write_teams_report(out, methods, teams)
    return _write_team_report(out, methods, namespace or "/")


def _write_team_report(out: Path, methods: tuple[str, ...], namespace: str, stem: str = "report",
                       team: str = "") -> Path:
    """One team's report (``stem``.md/.html and ``stem``_*.png); ``team``: its section of
    summary.json's ``teams`` replaces the run's figures."""
    data = load_mission(out, namespace=namespace)
    if team and isinstance(data.summary.get("teams"), dict):
        section = data.summary["teams"].get(team) or {}
        data.summary = {**{k: v for k, v in data.summary.items() if k not in ("teams", "verdict", "status")},
                        **section, "team": team}
    an = Analysis(data, methods)
    stats = an.stats()
    figs = {
        "map": plot_map(an, out / f"{stem}_map.png"),
        "errors": plot_errors(an, out / f"{stem}_localization_error.png"),
        "tether": plot_tether(an, out / f"{stem}_tether.png"),
    }
    name = data.summary.get("mission") if isinstance(data.summary.get("mission"), str) else \
        (data.summary.get("name") or out.name)
    title = f"Mission report: {name}" + (f", team {team}" if team else "")
    headline = _headline(an, stats)
    rows = [("| series | mean [m] | median [m] | p95 [m] | RMS [m] | max [m] | final [m] | NEES | samples |",
             "|---|---|---|---|---|---|---|---|---|")]
    table = [f"| {k} | {_fmt(v['mean_m'])} | {_fmt(v.get('median'))} | {_fmt(v.get('p95'))} | {_fmt(v['rms_m'])} | "
             f"{_fmt(v['max_m'])} | {_fmt(v['final_m'])} | {_fmt(v.get('nees_mean'))} | {v['n']} |"
             for k, v in stats.items()]
    skip = {"localization", "topics", "drops", "processes"}
    summary_items = _flatten({k: v for k, v in data.summary.items() if k not in skip})
    loc_rows = _summary_localization(data.summary)
    md = [f"# {title}", "", f"**At a glance:** {headline}", "", f"World: `{data.world or 'unknown'}`", "",
          f"![top-down map]({stem}_map.png)", "", "## Localization error", "",
          "Online = the mission's own estimate as published (mapped to `map` with the start-time "
          "odom alignment, so odometry drift counts). Offline = each estimator re-run on the recorded "
          "tether and IMU messages, placed with the true reel pose (localizer error only).", "",
          *rows[0], *table, "", f"![localization error]({stem}_localization_error.png)", "",
          "## Tether", "", f"![tether]({stem}_tether.png)", ""]
    if loc_rows:
        md += ["## Localization in summary.json (the launcher's offline evaluation)", "",
               "| series | n | mean [m] | median [m] | p95 [m] | max [m] |", "|---|---|---|---|---|---|"]
        md += [f"| {name} | {_fmt(r.get('n'))} | {_fmt(r.get('mean'))} | {_fmt(r.get('median'))} | "
               f"{_fmt(r.get('p95'))} | {_fmt(r.get('max'))} |" for name, r in loc_rows]
        md.append("")
    planning = data.summary.get("planning") if isinstance(data.summary.get("planning"), dict) else None
    if planning and isinstance(planning.get("goals"), list):
        md += ["## Planned goals", "",
               "Each goal as the mission gave it, the planner's answers, and how close the true UAV came "
               "(closest, and the mean over the goal's last second).", "",
               "| goal | t [s] | position (frame) | reached | closest [m] | final [m] |", "|---|---|---|---|---|---|"]
        for i, g in enumerate(planning["goals"]):
            if isinstance(g, dict):
                md.append(f"| {i} | {_fmt(g.get('t_s'))} | {g.get('position')} ({g.get('frame')}) | "
                          f"{'yes' if g.get('reached') else '**no**'} | {_fmt(g.get('closest_m'))} | "
                          f"{_fmt(g.get('final_m'))} |")
        answers = [a for a in planning.get("planner_answers", []) if isinstance(a, dict)]
        if answers:
            md += ["", "| planner answer at [s] | ok | message |", "|---|---|---|"]
            md += [f"| {_fmt(a.get('t_s'))} | {'yes' if a.get('ok') else '**no**'} | {a.get('message', '')} |"
                   for a in answers]
        md.append("")
    if summary_items:
        md += ["## summary.json", "", "| key | value |", "|---|---|"]
        md += [f"| {k} | {_fmt(v)} |" for k, v in summary_items[:60]]
        md.append("")
    problems = data.problems + an.notes
    md += ["## Recording", "", "| topic | messages |", "|---|---|"]
    md += [f"| `{t}` | {c} |" for t, c in sorted(data.topic_counts.items())]
    md.append("")
    if problems:
        md += ["## Problems", ""] + [f"- {p}" for p in problems] + [""]
    md_path = out / f"{stem}.md"
    md_path.write_text("\n".join(md))

    def img(p: Path) -> str:
        return f'<img alt="{p.stem}" src="data:image/png;base64,{base64.b64encode(p.read_bytes()).decode()}">'

    table_html = "".join(
        f"<tr><td>{html.escape(k)}</td><td>{_fmt(v['mean_m'])}</td><td>{_fmt(v.get('median'))}</td>"
        f"<td>{_fmt(v.get('p95'))}</td><td>{_fmt(v['rms_m'])}</td><td>{_fmt(v['max_m'])}</td><td>{_fmt(v['final_m'])}</td>"
        f"<td>{_fmt(v.get('nees_mean'))}</td><td>{v['n']}</td></tr>" for k, v in stats.items())
    summary_html = "".join(f"<tr><td>{html.escape(k)}</td><td>{_fmt(v)}</td></tr>" for k, v in summary_items[:60])
    goals_html = ""
    if planning and isinstance(planning.get("goals"), list):
        rows_g = "".join(
            f"<tr><td>{i}</td><td>{_fmt(g.get('t_s'))}</td><td>{html.escape(str(g.get('position')))} "
            f"({html.escape(str(g.get('frame')))})</td><td>{'yes' if g.get('reached') else '<b>no</b>'}</td>"
            f"<td>{_fmt(g.get('closest_m'))}</td><td>{_fmt(g.get('final_m'))}</td></tr>"
            for i, g in enumerate(planning["goals"]) if isinstance(g, dict))
        rows_a = "".join(
            f"<tr><td>{_fmt(a.get('t_s'))}</td><td>{'yes' if a.get('ok') else '<b>no</b>'}</td>"
            f"<td>{html.escape(str(a.get('message', '')))}</td></tr>"
            for a in planning.get("planner_answers", []) if isinstance(a, dict))
        goals_html = ("<h2>Planned goals</h2><table><tr><th>goal</th><th>t [s]</th><th>position (frame)</th>"
                      "<th>reached</th><th>closest [m]</th><th>final [m]</th></tr>" + rows_g + "</table>"
                      + ("<p></p><table><tr><th>planner answer at [s]</th><th>ok</th><th>message</th></tr>"
                         + rows_a + "</table>" if rows_a else ""))
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body{{font-family:sans-serif;max-width:1000px;margin:2em auto}}table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:3px 8px;text-align:right}}td:first-child{{text-align:left}}
img{{max-width:100%}}</style></head><body>
<h1>{html.escape(title)}</h1><p><b>At a glance:</b> {html.escape(headline)}</p>
<p>World: <code>{html.escape(data.world or 'unknown')}</code></p>
{img(figs['map'])}
<h2>Localization error</h2>
<table><tr><th>series</th><th>mean [m]</th><th>median [m]</th><th>p95 [m]</th><th>RMS [m]</th><th>max [m]</th><th>final [m]</th><th>NEES</th><th>samples</th></tr>
{table_html}</table>
{img(figs['errors'])}
<h2>Tether</h2>{img(figs['tether'])}
{goals_html}
<h2>summary.json</h2><table>{summary_html}</table>
{"<h2>Problems</h2><ul>" + "".join(f"<li>{html.escape(p)}</li>" for p in problems) + "</ul>" if problems else ""}
</body></html>
"""
    (out / f"{stem}.html").write_text(page)
    (out / f"{stem}_stats.json").write_text(json.dumps(
        {k: {kk: (vv if not (isinstance(vv, float) and not math.isfinite(vv)) else None) for kk, vv in v.items()}
         for k, v in stats.items()}, indent=1))
    return md_path


def plot_teams_map(analyses: dict[str, Analysis], world_name: str | None, path: Path) -> Path:
    """Top-down map of a several-team run: the world and every team's UGV and UAV paths (truth
    solid, the online estimate thin), one colour per team."""
    plt = _plt()
    world = _load_world(world_name)
    fig, ax = plt.subplots(figsize=(9.5, 6))
    _draw_world(ax, world)
    palette = ["tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple", "tab:brown"]
    for i, (team, an) in enumerate(analyses.items()):
        col = palette[i % len(palette)]
        d = an.data
        if len(d.gt_ugv):
            ax.plot(d.gt_ugv.v[:, 0], d.gt_ugv.v[:, 1], color=col, lw=3, alpha=0.6, label=f"{team} UGV truth")
            ax.plot(*d.gt_ugv.v[0, :2], "s", color=col, ms=7)
        if len(d.gt_uav):
            truth = an.uav_truth_at(d.gt_uav.t)
            ax.plot(truth[:, 0], truth[:, 1], color=col, lw=1.8, label=f"{team} UAV truth")
            ax.plot(*truth[-1, :2], "^", color=col, ms=7)
        if "online" in an.estimates_map:
            pts = an.estimates_map["online"][1]
            ax.plot(pts[:, 0], pts[:, 1], color=col, lw=0.8, ls=":", alpha=0.9, label=f"{team} UAV estimate (online)")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (map)")
    ax.set_ylabel("y [m] (map)")
    ax.set_title("Top-down map, every team")
    _legend_grid(ax, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return _save(plt, fig, path)


def _write_teams_report(out: Path, methods: tuple[str, ...], teams: dict[str, dict]) -> Path:
    """``report.md``/``.html`` over every team (map with all paths, errors and verdict per team),
    and each team's own report (``report_<team>.md``/``.html``)."""
    try:
        summary = json.loads((out / "summary.json").read_text())
    except (OSError, ValueError):
        summary = {}
    analyses: dict[str, Analysis] = {}
    stats: dict[str, dict] = {}
    pages: dict[str, Path] = {}
    world = None
    for team, section in teams.items():
        ns = section.get("namespace") or f"/{team}"
        pages[team] = _write_team_report(out, methods, ns, stem=f"report_{team}", team=team)
        data = load_mission(out, namespace=ns)
        world = world or data.world
        analyses[team] = Analysis(data, methods)
        stats[team] = analyses[team].stats()
    fig = plot_teams_map(analyses, world, out / "report_map.png")
    name = summary.get("mission") or out.name
    title = f"Mission report: {name} ({len(teams)} teams)"
    head = ["| team | namespace | status | online error mean [m] | p95 [m] | max [m] | poses | in-loop pose_reel "
            "mean [m] (summary.json) | reasons |", "|---|---|---|---|---|---|---|---|---|"]
    rows = []
    for team, section in teams.items():
        online = next((v for k, v in stats[team].items() if k.startswith("online")), None)
        il = ((section.get("localization") or {}).get("settled") or (section.get("localization") or {})).get(
            "in_loop") or {}
        reasons = "; ".join((section.get("verdict") or {}).get("reasons") or []) or "-"
        rows.append((team, section.get("namespace", f"/{team}"), section.get("status", "?"),
                     online, (il.get("pose_reel") or {}).get("mean"), reasons))
    md = [f"# {title}", "", f"Overall status: **{summary.get('status', '?')}** ({summary.get('reason', '')})", "",
          f"World: `{world or 'unknown'}`", "", "![top-down map, every team](report_map.png)", "",
          "## Every team", "", *head]
    for team, ns, status, online, il_mean, reasons in rows:
        o = online or {}
        md.append(f"| [{team}](report_{team}.md) | `{ns}` | {status} | {_fmt(o.get('mean_m'))} | {_fmt(o.get('p95'))} | "
                  f"{_fmt(o.get('max_m'))} | {o.get('n', 0)} | {_fmt(il_mean)} | {reasons} |")
    md += ["", "Each team's own report (its map, errors over time, tether, summary): "
           + ", ".join(f"[{t}](report_{t}.md)" for t in teams), ""]
    md_path = out / "report.md"
    md_path.write_text("\n".join(md))
    img = base64.b64encode(fig.read_bytes()).decode()
    trs = "".join(
        f"<tr><td><a href='report_{html.escape(t)}.html'>{html.escape(t)}</a></td><td>{html.escape(ns)}</td>"
        f"<td>{html.escape(str(st))}</td><td>{_fmt((o or {}).get('mean_m'))}</td><td>{_fmt((o or {}).get('p95'))}</td>"
        f"<td>{_fmt((o or {}).get('max_m'))}</td><td>{(o or {}).get('n', 0)}</td><td>{_fmt(il)}</td>"
        f"<td>{html.escape(r)}</td></tr>" for t, ns, st, o, il, r in rows)
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body{{font-family:sans-serif;max-width:1000px;margin:2em auto}}table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:3px 8px;text-align:right}}td:first-child{{text-align:left}}
img{{max-width:100%}}</style></head><body>
<h1>{html.escape(title)}</h1>
<p>Overall status: <b>{html.escape(str(summary.get('status', '?')))}</b> ({html.escape(str(summary.get('reason', '')))})</p>
<p>World: <code>{html.escape(world or 'unknown')}</code></p>
<img alt="map" src="data:image/png;base64,{img}">
<h2>Every team</h2><table><tr><th>team</th><th>namespace</th><th>status</th><th>online error mean [m]</th><th>p95 [m]</th>
<th>max [m]</th><th>poses</th><th>in-loop pose_reel mean [m] (summary.json)</th><th>reasons</th></tr>{trs}</table>
</body></html>
"""
    (out / "report.html").write_text(page)
    return md_path
