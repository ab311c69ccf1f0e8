"""``marsupial bench scaling``: how cost grows with the work (issue 14), one PNG per curve.

- localizer: readings per second of one ``estimate`` call against its batch size (1 ... 1e7), per
  method (:func:`tether_localizer.bench.throughput_curve`);
- planner: success (solved and passing the dense re-check) and median time to first solution,
  tether-aware, against the obstacle count of a random 8 x 8 x 3 m room and against the tether's
  length limit, per planner (:func:`tether_planner.benchmark.run_planner_task`, the tasks of
  ``bench planners``; serial or on Dask);
- sim: real-time factor (sim time over CPU time) against the number of tether segments
  (:func:`marsupial_sim.bench.run_bench`, hover and driving) and against the reel's pay-out speed
  (a loop here on the sim's public API: ``marsupial_sim.bench`` has no reel-moving case yet).
"""

from __future__ import annotations

import logging
import math
import statistics
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable

LOG = logging.getLogger(__name__)

#: obstacle counts of the planner curve (half on the floor, half floating)
OBSTACLE_COUNTS = (0, 4, 10, 20, 40)
#: tether length limits of the planner curve [m]
TETHER_LIMITS_M = (3.0, 4.0, 6.0, 10.0)
#: tether segment counts of the sim curve (5 m tether)
SEGMENT_COUNTS = (5, 10, 20, 29)
#: reel pay-out speeds of the sim curve [m/s]
REEL_SPEEDS_M_S = (0.0, 0.05, 0.1, 0.2, 0.4)


@dataclass(frozen=True)
class ScalingOptions:
    """What ``bench scaling`` measures (see the module docstring)."""

    parts: tuple[str, ...] = ("localizer", "planner", "sim")
    quick: bool = False
    max_batch: int = 10_000_000
    planners: tuple[str, ...] = ("RRTConnect", "RRTstar", "BITstar")
    queries: int = 6
    time_budget: float = 1.0
    seed: int = 0
    workers: int | None = None
    scheduler: str | None = None

    def __post_init__(self) -> None:
        from tether_planner.ompl_setup import PLANNER_NAMES

        bad = [p for p in self.planners if p not in PLANNER_NAMES]
        if bad:
            raise ValueError(f"--planners: unknown {bad}; known: {', '.join(PLANNER_NAMES)}")
        if not 1 <= self.max_batch <= 10_000_000:
            raise ValueError(f"--max-batch: expected 1 .. 1e7, got {self.max_batch}")
        if self.queries < 1 or not (self.time_budget > 0 and math.isfinite(self.time_budget)):
            raise ValueError("--queries >= 1 and --time > 0")


# --------------------------------------------------------------------------- localizer

def localizer_curve(opts: ScalingOptions) -> dict:
    """``{method: [{"batch", "per_s", "call_s"}]}`` for batches 1, 10, ... up to ``max_batch``."""
    from tether_localizer.bench import throughput_curve

    top = min(opts.max_batch, 100_000 if opts.quick else opts.max_batch)
    batches = tuple(10 ** k for k in range(0, 8) if 10 ** k <= top)
    return throughput_curve(batches, seed=opts.seed, min_time_s=0.05 if opts.quick else 0.3)


# --------------------------------------------------------------------------- planner

def _scaling_task(item) -> dict:
    """One planner run of the curves (module level: Dask workers import it)."""
    from tether_planner.benchmark import run_planner_task

    curve, x, task, config = item
    res = run_planner_task(task, config)
    rec = res.record
    return {"curve": curve, "x": x, "planner": task.planner, "problem": task.problem.name, "solved": rec.solved,
            "success": bool(rec.solved and rec.revalidated), "time_s": rec.time}


def planner_items(opts: ScalingOptions) -> list[tuple]:
    """``(curve, x, PlannerTask, BenchmarkConfig)`` for every run of both planner curves."""
    from tether_planner.benchmark import BenchmarkConfig, PlannerTask, task_seed
    from tether_planner.checker import TeamModel, TetherOptions
    from tether_planner.problems import random_query, random_world

    queries = 2 if opts.quick else opts.queries
    obstacle_counts = (0, 10, 40) if opts.quick else OBSTACLE_COUNTS
    limits = (3.0, 10.0) if opts.quick else TETHER_LIMITS_M
    items: list[tuple] = []

    def add(curve: str, x: float, world, model: TeamModel) -> None:
        cfg = BenchmarkConfig(planners=opts.planners, modes=("tether-aware",), runs=1, time_budget=opts.time_budget,
                              model=model, plots=False, seed=opts.seed, name=f"scaling-{curve}")
        for q in range(queries):
            prob = random_query(world, opts.seed * 1000 + q, kind="marsupial", model=model,
                                name=f"{world.name}-q{q}")
            if prob is None:
                continue
            for planner in opts.planners:
                seed = task_seed(opts.seed, q, f"{curve}{x}{prob.name}", "tether-aware", planner, 0)
                items.append((curve, x, PlannerTask(q, prob, "tether-aware", planner, 0, seed), cfg))

    for k in obstacle_counts:
        add("obstacles", k, random_world(opts.seed, ground_boxes=k - k // 2, aerial_boxes=k // 2,
                                         name=f"room{k}"), TeamModel())
    for limit in limits:
        add("tether_limit", limit, random_world(opts.seed, name="room10"),
            TeamModel(tether=TetherOptions(max_length=limit)))
    return items


def planner_curves(opts: ScalingOptions, progress: Callable[[str], None] | None = None) -> dict:
    """``{curve: {planner: [{"x", "runs", "success_rate", "median_time_s"}]}}`` for the curves
    ``obstacles`` (count) and ``tether_limit`` [m]."""
    from marsupial_core.distributed import TaskRunner

    items = planner_items(opts)
    with TaskRunner(workers=opts.workers, scheduler=opts.scheduler, name="scaling-planner") as runner:
        if progress is not None:
            progress(f"planner: {len(items)} runs on {runner.where}")
        batch = runner.map(_scaling_task, items,
                           keys=[f"scaling-{c}-{x:g}-{t.problem.name}-{t.planner}" for c, x, t, _ in items],
                           describe=lambda it: {"curve": it[0], "x": it[1], **it[2].describe()})
    rows = batch.values
    out: dict[str, dict[str, list[dict]]] = {}
    for curve in ("obstacles", "tether_limit"):
        out[curve] = {}
        for planner in opts.planners:
            pts = []
            for x in sorted({r["x"] for r in rows if r["curve"] == curve}):
                sel = [r for r in rows if r["curve"] == curve and r["planner"] == planner and r["x"] == x]
                times = [r["time_s"] for r in sel if r["success"] and math.isfinite(r["time_s"])]
                pts.append({"x": x, "runs": len(sel),
                            "success_rate": sum(r["success"] for r in sel) / len(sel) if sel else None,
                            "median_time_s": statistics.median(times) if times else None})
            out[curve][planner] = pts
    out["failures"] = [f.line() for f in batch.failures]
    out["where"] = batch.where
    return out


# --------------------------------------------------------------------------- sim

def sim_segments_curve(opts: ScalingOptions) -> list[dict]:
    """RTF (hover and driving, CPU and wall) and catenary shape error against the tether's
    segment count (5 m tether: segment length 5 m / n), via ``marsupial_sim.bench.run_bench``."""
    from marsupial_sim.bench import run_bench
    from marsupial_sim.config import SimConfig

    seconds = 2.0 if opts.quick else 8.0
    rows = []
    for n in ((5, 29) if opts.quick else SEGMENT_COUNTS):
        base = SimConfig()
        cfg = replace(base, tether=replace(base.tether, segment_length_m=5.0 / n, min_segments=min(n, 4)))
        r = run_bench(seconds=seconds, config=cfg)
        rows.append({"segments": n, "rtf_hover": r.rtf_hover, "rtf_driving": r.rtf_driving,
                     "rtf_hover_wall": r.rtf_hover_wall, "rtf_driving_wall": r.rtf_driving_wall,
                     "shape_error_pct": r.shape_error_pct})
    return rows


def sim_reel_curve(opts: ScalingOptions) -> list[dict]:
    """RTF against the reel's speed: the sim's own benchmark of a reel paying out and reeling in
    without a pause between 4.8 and 6.0 m (:func:`marsupial_sim.bench.rtf_curve`), one row per
    speed with ``speed_m_s``, ``rtf`` / ``rtf_wall``, ``rebuilds_per_s`` and the chain's length
    and the UAV's errors meanwhile."""
    from marsupial_sim.bench import rtf_curve

    seconds = 2.0 if opts.quick else 6.0
    speeds = (0.0, 0.2) if opts.quick else REEL_SPEEDS_M_S
    rows = rtf_curve(segments=(), reel_speeds=speeds, seconds=seconds)["reel_speed"]
    return [{"speed_m_s": r["reel_speed_m_s"], **r} for r in rows]


# --------------------------------------------------------------------------- plots and the command

def write_plots(result: dict, out: Path) -> list[Path]:
    """One PNG per curve in ``out``."""
    import os

    os.environ.setdefault("MPLBACKEND", "Agg")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []

    def save(fig, name: str) -> None:
        fig.tight_layout()
        paths.append(out / name)
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)

    loc = result.get("localizer")
    if loc:
        fig, ax = plt.subplots(figsize=(6.5, 4))
        for method, rows in loc.items():
            ax.loglog([r["batch"] for r in rows], [r["per_s"] for r in rows], "o-", label=method)
        ax.set_xlabel("readings per estimate() call")
        ax.set_ylabel("readings per second")
        ax.set_title("Localizer throughput against batch size")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        save(fig, "localizer_throughput.png")
    pl = result.get("planner")
    if pl:
        for curve, xlabel in (("obstacles", "obstacles in the 8 x 8 x 3 m room"),
                              ("tether_limit", "tether length limit [m]")):
            fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
            for planner, pts in pl[curve].items():
                xs = [p["x"] for p in pts]
                a1.plot(xs, [100 * (p["success_rate"] or 0.0) for p in pts], "o-", label=planner)
                a2.plot(xs, [p["median_time_s"] if p["median_time_s"] is not None else float("nan") for p in pts],
                        "o-", label=planner)
            a1.set_xlabel(xlabel)
            a1.set_ylabel("success (solved and re-checked) [%]")
            a1.set_ylim(-5, 105)
            a2.set_xlabel(xlabel)
            a2.set_ylabel("median time to first solution [s]")
            a2.set_yscale("log")
            for a in (a1, a2):
                a.grid(True, alpha=0.3)
                a.legend(fontsize=8)
            fig.suptitle(f"Planner (tether-aware) against {xlabel}")
            save(fig, f"planner_{curve}.png")
    seg = (result.get("sim") or {}).get("segments")
    if seg:
        fig, ax = plt.subplots(figsize=(6.5, 4))
        xs = [r["segments"] for r in seg]
        ax.plot(xs, [r["rtf_hover"] for r in seg], "o-", label="hover")
        ax.plot(xs, [r["rtf_driving"] for r in seg], "s-", label="UGV driving")
        ax.axhline(5.0, color="gray", linestyle="--", linewidth=1, label="target 5")
        ax.set_xlabel("tether segments (5 m tether)")
        ax.set_ylabel("real-time factor (sim / CPU time)")
        ax.set_title("Sim speed against tether segments")
        ax.grid(True, alpha=0.3)
        ax.legend()
        save(fig, "sim_rtf_segments.png")
    reel = (result.get("sim") or {}).get("reel")
    if reel:
        fig, ax = plt.subplots(figsize=(6.5, 4))
        ax.plot([r["speed_m_s"] for r in reel], [r["rtf"] for r in reel], "o-", label="reel paying out")
        ax.axhline(5.0, color="gray", linestyle="--", linewidth=1, label="target 5")
        ax.set_xlabel("reel pay-out speed [m/s]")
        ax.set_ylabel("real-time factor (sim / CPU time)")
        ax.set_title("Sim speed against reel speed")
        ax.grid(True, alpha=0.3)
        ax.legend()
        save(fig, "sim_rtf_reel_speed.png")
    return paths


def run_scaling(opts: ScalingOptions, out: Path, progress: Callable[[str], None] | None = None) -> dict:
    """Measure the curves of ``opts.parts``, write ``scaling.json`` and the PNGs to ``out``."""
    import json
    import os

    say = progress or (lambda line: None)
    result: dict[str, Any] = {"quick": opts.quick, "seed": opts.seed, "load_average_start": list(os.getloadavg())}
    t0 = time.perf_counter()
    if "localizer" in opts.parts:
        say("localizer: throughput against batch size ...")
        result["localizer"] = localizer_curve(opts)
    if "planner" in opts.parts:
        say("planner: success and time against obstacles and tether limit ...")
        result["planner"] = planner_curves(opts, progress=say)
    if "sim" in opts.parts:
        from marsupial.paper_experiment.cli import _c_stdout_to_stderr

        say("sim: RTF against tether segments and reel speed ...")
        with _c_stdout_to_stderr():      # PyBullet's banners go to fd 1
            result["sim"] = {"segments": sim_segments_curve(opts), "reel": sim_reel_curve(opts)}
    result["wall_time_s"] = time.perf_counter() - t0
    result["load_average_end"] = list(os.getloadavg())
    out.mkdir(parents=True, exist_ok=True)
    result["plots"] = [str(p) for p in write_plots(result, out)]
    (out / "scaling.json").write_text(json.dumps(result, indent=1))
    return result


def format_scaling(result: dict) -> str:
    """The curves as short tables."""
    lines = []
    for method, rows in (result.get("localizer") or {}).items():
        lines.append(f"localizer {method:<9} " + "  ".join(f"{r['batch']:.0e}:{r['per_s']:.3g}/s" for r in rows))
    pl = result.get("planner") or {}
    for curve in ("obstacles", "tether_limit"):
        for planner, pts in (pl.get(curve) or {}).items():
            lines.append(f"planner {curve:<12} {planner:<11} " + "  ".join(
                f"{p['x']:g}: {100 * (p['success_rate'] or 0):.0f}% "
                + ("-" if p["median_time_s"] is None else f"{p['median_time_s']:.3f}s") for p in pts))
    sim = result.get("sim") or {}
    for r in sim.get("segments", []):
        lines.append(f"sim segments {r['segments']:>3}: RTF hover {r['rtf_hover']:.1f}, driving {r['rtf_driving']:.1f}, "
                     f"shape error {r['shape_error_pct']:.3f} %")
    for r in sim.get("reel", []):
        lines.append(f"sim reel {r['speed_m_s']:.2f} m/s: RTF {r['rtf']:.1f} (wall {r['rtf_wall']:.1f}), "
                     f"rebuilds {r['rebuilds_per_s']:.1f}/s")
    for p in result.get("plots", []):
        lines.append(f"plot: {p}")
    return "\n".join(lines)
