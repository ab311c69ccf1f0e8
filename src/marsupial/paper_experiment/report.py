"""Files written by the paper-grid experiment: results.json, trials.csv, report.md and PNG figures."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

from marsupial.paper_experiment.plots import plot_error_vs_length, plot_grid_plane, plot_tension_sweep


def _f(v, digits: int = 3) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "n/a"
    return f"{v:.{digits}f}"


def _pct(v) -> str:
    return "n/a" if v is None else f"{v:.1f} %"


def render_markdown(result: dict, command: str = "") -> str:
    """The experiment's Markdown report (figures referenced by relative file name)."""
    cfg = result["config"]
    paper = result["paper_table_i"]
    lines = ["# Paper-grid experiment (Xiao et al., SSRR 2018, Sec. V) in simulation", ""]
    if command:
        lines += [f"Command: `{command}`", ""]
    setup = result.get("setup", {})
    station = setup.get("name") == "ground_station"
    lines += [
        "In-process run: the PyBullet sim and the controller stepped directly in Python (no ROS), "
        "deterministic for a seed. Each target is flown once per localizer closed in the loop on that "
        f"localizer's estimate; after settling, {cfg['trial']['hover_s']:g} s of hover are recorded. Errors "
        "use the hover means: **tracking = |mean truth − target|** (the paper's Table I metric: its "
        "motion capture against the target), localization = |mean estimate − mean truth|.",
        "",
        f"- setup: **{setup.get('name', 'ugv')}** ("
        + ("the paper's: the reel fixed on the floor, no UGV; LENGTH-mode reel driven to each method's "
           "model arc length: straight = the chord |p|, paper = Eq. 18's S = a tan(θs) from its own "
           "readings (low-passed 1 s), catenary = the arc of the general catenary through reel and "
           f"target at {cfg.get('tether_nav', {}).get('horizontal_tension', 0.5):g} N horizontal tension; targets 0.5-2 m above the reel" if station else
           f"the reel on the parked UGV {setup.get('reel_height_m', 0.45):g} m above the floor, "
           f"constant-tension reel at **{cfg['tension_n']:g} N**; targets 0.5-2 m above the floor")
        + f"); seed {cfg['seed']}",
        f"- floor in the reel frame passed to the estimator: floor_z = {setup.get('floor_z_m')} m",
        f"- navigation: `{cfg.get('nav', 'position')}` "
        + ("(the paper's Eq. 21: PID loops on chord length, elevation and azimuth of the estimate)"
           if cfg.get("nav") == "tether" else "(set point corrected until the estimate sits on the target)"),
        f"- targets: {len(result['selected_indices'])} of {len(result['targets_reel'])} grid points "
        "(−45° azimuth plane, 0.5 m grid)",
    ]
    for k, v in setup.items():
        if k not in ("name", "reel_mode", "nav", "floor_z_m", "paper_exact_tension_n"):
            lines.append(f"- {k}: {v}")
    exact = setup.get("paper_exact_tension_n")
    if exact:
        lines += ["", f"Reel tension that makes the published model exact on this grid (the vertex-at-reel "
                  f"catenary through each target, H = a ρ g): {_f(exact['min'])}-{_f(exact['max'])} N, median "
                  f"{_f(exact['median'])} N."]
    lines += ["", "## Table I: closed loop (each method flies on its own estimate)", "",
              "The paper's Table I is a TRACKING error (motion-capture hover position against the target); "
              "the localization error (estimate against truth) is a different metric, shown beside it.", "",
              "| method | **tracking err mean [m]** | paper, Table I [m] | tracking err max [m] | loc. err mean [m] "
              "| loc. err max [m] | loc. err median [m] | failed |",
              "|---|---|---|---|---|---|---|---|"]
    paper_ref = {"straight": paper["straight_m"], "paper": paper["proposed_m"]}
    for m, s in result["methods"].items():
        lines.append(f"| {m} | **{_f(s.get('tracking_err_mean_m', s['hover_err_mean_m']))}** | "
                     f"{_f(paper_ref.get(m), 4)} | {_f(s.get('tracking_err_max_m', s['hover_err_max_m']))} | "
                     f"{_f(s['loc_err_mean_m'])} | {_f(s['loc_err_max_m'])} | {_f(s.get('loc_err_median_m'))} | "
                     f"{s['n_failed']}/{s['n_trials']} |")
    imp = result["improvement"]
    tr = {k.replace("_tracking_vs_straight_pct", ""): v for k, v in imp.items() if "_tracking_vs_" in k}
    lo = {k.replace("_vs_straight_pct", ""): v for k, v in imp.items()
          if "_tracking_vs_" not in k and not k.startswith("offline_")}
    def signed(v) -> str:
        return "n/a" if v is None else f"{-v:+.1f} %"

    lines += ["", "Change against `straight` (negative = smaller error), as it comes out: tracking "
              + ", ".join(f"{m} {signed(v)}" for m, v in tr.items())
              + "; localization " + ", ".join(f"{m} {signed(v)}" for m, v in lo.items())
              + f". The paper: proposed −{paper['improvement_pct']} % (0.5335 → 0.3675 m tracking).", ""]
    lines += ["## The same recorded data through every estimator", "",
              "All trials above (every method's flights), each estimator run on the identical sensor "
              "stream. `catenary_lean` is the general catenary denied the reel's tension reading (tension "
              "from the lean angle only, like the paper's hardware): what the measured tension is worth.", "",
              "| estimator | loc. err mean [m] | loc. err max [m] | slope vs length [m/m] | no estimate |",
              "|---|---|---|---|---|"]
    for m, s in result["offline"].items():
        lines.append(f"| {m} | {_f(s['loc_err_mean_m'])} | {_f(s['loc_err_max_m'])} | "
                     f"{_f(s['loc_err_vs_length_fit']['slope'])} | {s['n_no_estimate']} |")
    by_flight = result.get("offline_by_flight") or {}
    if by_flight:
        ms = list(result["offline"])
        lines += ["", "Split by the localizer that flew (a method that never settles leaves the tether "
                  "swinging, which hurts every estimator on its streams):", "",
                  "| flown with | " + " | ".join(f"{m} mean [m]" for m in ms) + " |",
                  "|---|" + "---|" * len(ms)]
        for flown, row in by_flight.items():
            lines.append(f"| {flown} | " + " | ".join(_f(row.get(m)) for m in ms) + " |")
    lines += ["", "![error vs tether length](fig7_error_vs_length.png)", "",
              "![hover positions in the -45 deg plane](grid_plane.png)", ""]
    if result["sweep"]:
        ms = list(result["offline"])
        lines += ["## Reel tension sweep (UAV flown on ground truth, estimators offline on the same data)", "",
                  "Constant-tension reel in this setup's geometry; lowest tether point = the lowest chain node "
                  "over all hovers, height above the floor; on floor = trials with tether lying on the floor "
                  "(segments in contact beyond the reel's exit) and the mean length lying there.", "",
                  "| tension [N] | mean tether [m] | lowest tether point [m] | on floor: trials, mean length [m] | "
                  + " | ".join(f"{m} mean / max [m]" for m in ms)
                  + " | best |", "|---|---|---|---|" + "---|" * len(ms) + "---|"]
        for e in result["sweep"]:
            cells = []
            best, best_v = "", math.inf
            for m in ms:
                o = e["offline"][m]
                cells.append(f"{_f(o['loc_err_mean_m'])} / {_f(o['loc_err_max_m'])}")
                v = o["loc_err_mean_m"]
                if v is not None and v < best_v:
                    best, best_v = m, v
            lines.append(f"| {e['tension_n']:g} | {_f(e['tether_length_mean_m'], 2)} | "
                         f"{_f(e.get('tether_lowest_min_m'))} | {e.get('floor_contact_trials', 'n/a')}/{e['n_trials']}, "
                         f"{_f(e.get('tether_on_floor_mean_m'), 2)} | "
                         + " | ".join(cells) + f" | {best} |")
        lines += ["", "![tension sweep](tension_sweep.png)", ""]
        lines += regime_lines(result)
    checks = result.get("checks", {})
    if checks:
        lines += ["## Checks against the issue's targets", ""]
        lines += [f"- {k}: {v if not isinstance(v, float) else _f(v, 4)}" for k, v in checks.items()]
        lines.append("")
    failures = [(m, f) for m, s in result["methods"].items() for f in s["failures"]]
    lines += ["## Failed trials", ""]
    if failures:
        lines += [f"- {m} target {f['index']}: {f['reason']}" for m, f in failures]
    else:
        lines.append("None in the closed-loop runs.")
    sweep_fail = [(t["tension_n"], t["index"], t["reason"]) for t in result["trials"]
                  if t["method"] == "truth" and t["failed"]]
    if sweep_fail:
        lines += [f"- sweep T={T:g} N target {i}: {r}" for T, i, r in sweep_fail]
    lines += ["", f"Wall time {result['wall_time_s']:.0f} s.", ""]
    return "\n".join(lines)


#: a method "holds" at a tension when its mean offline localization error there is at most this [m]
HOLDS_M = 0.05


def regime_lines(result: dict) -> list[str]:
    """Where each estimator holds (mean localization error <= ``HOLDS_M``) over the sweep, from
    the measured numbers."""
    sweep = result.get("sweep") or []
    if not sweep:
        return []
    out = ["## Where each method holds (from the sweep)", "",
           f"Tensions at which the mean localization error is at most {HOLDS_M * 100:g} cm:", ""]
    for m in result["offline"]:
        ok = [e["tension_n"] for e in sweep if e["offline"][m]["loc_err_mean_m"] is not None
              and e["offline"][m]["loc_err_mean_m"] <= HOLDS_M]
        out.append(f"- {m}: " + (", ".join(f"{t:g}" for t in ok) + " N" if ok else "none of the tested tensions"))
    out.append("")
    return out


def write_outputs(result: dict, out_dir: Path, command: str = "") -> dict[str, Path]:
    """Write results.json, trials.csv, report.md and the figures into ``out_dir``; return the paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths: dict[str, Path] = {}
    paths["results"] = out_dir / "results.json"
    paths["results"].write_text(json.dumps(result, indent=1, allow_nan=False))
    paths["trials"] = out_dir / "trials.csv"
    cols = ["method", "tension_n", "index", "failed", "reason", "settled", "settle_time_s", "tether_length_m",
            "reel_length_cmd_m", "reel_tension_n", "loc_err_m", "tracking_err_m", "hover_err_m", "hover_std_m",
            "tether_lowest_m", "floor_contact_fraction", "tether_on_floor_m", "valid_fraction", "clamped_fraction"]
    methods = list(result["offline"])
    with paths["trials"].open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols + [f"offline_{m}_m" for m in methods])
        for t in result["trials"]:
            w.writerow([t.get(c) for c in cols] + [t["offline_loc_err_m"].get(m) for m in methods])
    paths["fig7"] = plot_error_vs_length(result, out_dir / "fig7_error_vs_length.png")
    paths["grid"] = plot_grid_plane(result, out_dir / "grid_plane.png")
    sweep = plot_tension_sweep(result, out_dir / "tension_sweep.png")
    if sweep is not None:
        paths["sweep"] = sweep
    paths["report"] = out_dir / "report.md"
    paths["report"].write_text(render_markdown(result, command))
    return paths
