"""``marsupial mission batch MISSION... [--seeds A..B] [--workers N | --scheduler ADDR]``: many
missions, each a task that runs :func:`marsupial.launcher.run_mission` (the ``mission run`` entry,
every node its own process) on its own reserved ROS domain on whichever worker runs it; one table of
outcomes and localization errors over all runs, each run's folder kept (``OUT/<mission>-seed<N>``).

The seed of a run is the mission's ``seed`` (the sim's sensor noise); ``--seeds 0..4`` runs each
mission five times with seeds 0 to 4. A task that dies with its worker is run again by Dask; its
folder is then cleared first (a run never starts on a half-written bag).
"""

from __future__ import annotations

import json
import logging
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

LOG = logging.getLogger(__name__)


@dataclass(frozen=True)
class MissionRun:
    """One run of a batch: the mission's YAML text (seed set), where it came from, its output folder."""

    name: str
    seed: int
    text: str
    source: str
    base_dir: str | None
    out_dir: str
    speed: float

    @property
    def key(self) -> str:
        return f"mission-{self.name}-seed{self.seed}"

    def describe(self) -> dict:
        return {"mission": self.name, "seed": self.seed, "source": self.source, "out": self.out_dir}


def parse_seeds(text: str | None) -> list[int] | None:
    """``"A..B"`` (inclusive), ``"A,B,C"`` or ``"A"`` -> seeds; None -> None (each mission's own).

    Raises:
        ValueError: anything else (one line, naming the option).
    """
    if text is None:
        return None
    t = text.strip()
    try:
        if ".." in t:
            a, b = t.split("..", 1)
            lo, hi = int(a), int(b)
            if hi < lo:
                raise ValueError
            seeds = list(range(lo, hi + 1))
        else:
            seeds = [int(v) for v in t.split(",")]
    except ValueError:
        raise ValueError(f"--seeds: expected A..B (inclusive, A <= B), A,B,C or A with integers, got {text!r}") from None
    if any(s < 0 for s in seeds):
        raise ValueError(f"--seeds: seeds must be >= 0, got {text!r}")
    if len(seeds) > 10000:
        raise ValueError(f"--seeds: at most 10000 seeds, got {len(seeds)}")
    return seeds


def plan_runs(missions: list[str], seeds: list[int] | None, out: Path, speed: float) -> list[MissionRun]:
    """The batch's runs (missions validated here, before anything starts).

    Raises:
        marsupial.mission.MissionError: a mission that does not load (names the file and field).
    """
    import yaml

    from marsupial.mission import load_mission
    from marsupial.mission_cli import _mission_text

    runs: list[MissionRun] = []
    for name in missions:
        mission = load_mission(name)
        text = _mission_text(name)
        path = Path(name)
        is_file = path.suffix in (".yaml", ".yml") or path.exists()
        data = yaml.safe_load(text)
        for seed in (seeds if seeds is not None else [int(mission.seed)]):
            data["seed"] = int(seed)
            runs.append(MissionRun(name=mission.name, seed=int(seed), text=yaml.safe_dump(data, sort_keys=False),
                                   source=str(path) if is_file else f"{name}.yaml",
                                   base_dir=str(path.resolve().parent) if is_file else None,
                                   out_dir=str((out / f"{mission.name}-seed{seed}").resolve()), speed=float(speed)))
    keys = [r.key for r in runs]
    dup = {k for k in keys if keys.count(k) > 1}
    if dup:
        raise ValueError(f"missions given twice (same name and seed): {sorted(dup)}")
    return runs


def run_one(run: MissionRun) -> dict[str, Any]:
    """Run one mission on this machine (module level: a Dask worker imports it) on a ROS domain it
    reserves (released at the end); returns its outcome row."""
    import yaml

    from marsupial.launcher import RunOptions, run_mission
    from marsupial.mission import parse_mission
    from marsupial.ros_env import release_domain, reserve_domain

    mission = parse_mission(yaml.safe_load(run.text), run.source, Path(run.base_dir) if run.base_dir else None)
    out = Path(run.out_dir)
    if out.exists():           # a previous attempt died with its worker: start clean
        shutil.rmtree(out)
    domain = reserve_domain()
    try:
        result = run_mission(mission, run.text, RunOptions(out_dir=out, speed=run.speed, gui=False, progress=False,
                                                           domain_id=domain))
    finally:
        release_domain(domain)
    return outcome_row(run, result.summary, domain)


def _stat(summary: dict, *path: str) -> float | None:
    node: Any = summary
    for p in path:
        if not isinstance(node, dict) or p not in node:
            return None
        node = node[p]
    return node if isinstance(node, (int, float)) else None


def outcome_row(run: MissionRun, summary: dict, domain: int | None) -> dict[str, Any]:
    """One row of the batch table from a run's ``summary.json`` content."""
    loc = summary.get("localization", {}) if isinstance(summary, dict) else {}
    in_loop = loc.get("in_loop", {}) if isinstance(loc, dict) else {}
    row: dict[str, Any] = {
        "mission": run.name, "seed": run.seed, "status": summary.get("status", "failed"),
        "reason": summary.get("reason", ""), "exit_code": summary.get("exit_code"), "ros_domain_id": domain,
        "method": summary.get("localizer_method"),
        "in_loop_mean_m": _stat(in_loop, "pose_reel", "mean"), "in_loop_p95_m": _stat(in_loop, "pose_reel", "p95"),
        "sim_s": _stat(summary, "durations", "sim_s"), "out": run.out_dir,
    }
    for method, stats in (loc.get("offline", {}) or {}).items() if isinstance(loc, dict) else ():
        row[f"offline_{method}_mean_m"] = _stat(stats, "mean")
    return row


def run_batch(runs: list[MissionRun], workers: int | None = None, scheduler: str | None = None,
              progress=None) -> tuple[list[dict], list]:
    """Run the batch serially or on Dask; ``(rows in run order, failures)``. A task that raised gets
    a row with status ``error`` and the error as its reason."""
    from marsupial_core.distributed import TaskRunner

    with TaskRunner(workers=workers, scheduler=scheduler, name="mission-batch") as runner:
        batch = runner.map(run_one, runs, keys=[r.key for r in runs], describe=MissionRun.describe, progress=progress)
    rows = []
    for run, outcome in zip(runs, batch.outcomes):
        if outcome.ok:
            rows.append(outcome.value)
        else:
            rows.append({"mission": run.name, "seed": run.seed, "status": "error", "reason": outcome.failure.error,
                         "exit_code": None, "ros_domain_id": None, "out": run.out_dir})
    return rows, batch.failures


def format_rows(rows: list[dict]) -> str:
    """The outcome table (errors [m] of the in-loop estimate in the reel frame, and offline means)."""
    offline = sorted({k for r in rows for k in r if k.startswith("offline_")})

    def f(v) -> str:
        return "-" if v is None else f"{v:.3f}"

    head = f"{'mission':<16} {'seed':>5} {'status':<8} {'domain':>6} {'in_loop_m':>9} {'p95_m':>7} " + \
        " ".join(f"{k[len('offline_'):-len('_mean_m')]:>9}" for k in offline) + "  reason"
    lines = [head]
    for r in rows:
        lines.append(f"{r['mission']:<16} {r['seed']:>5} {r['status']:<8} {str(r.get('ros_domain_id') or '-'):>6} "
                     f"{f(r.get('in_loop_mean_m')):>9} {f(r.get('in_loop_p95_m')):>7} "
                     + " ".join(f"{f(r.get(k)):>9}" for k in offline) + f"  {r.get('reason', '')}")
    return "\n".join(lines)


def write_table(rows: list[dict], out: Path) -> tuple[Path, Path]:
    """``batch.json`` and ``batch.csv`` in ``out``."""
    import csv

    out.mkdir(parents=True, exist_ok=True)
    (out / "batch.json").write_text(json.dumps(rows, indent=1))
    cols: list[str] = []
    for r in rows:
        cols += [k for k in r if k not in cols]
    with open(out / "batch.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow(r)
    return out / "batch.json", out / "batch.csv"


__all__ = ["MissionRun", "format_rows", "outcome_row", "parse_seeds", "plan_runs", "run_batch", "run_one",
           "write_table"]
