"""Figures of the paper-grid experiment (matplotlib, Agg backend, PNG files)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

COLORS = {"straight": "tab:red", "paper": "tab:orange", "catenary": "tab:green", "truth": "tab:gray",
          "catenary_lean": "tab:olive"}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _nan(v):
    return math.nan if v is None else float(v)


#: Fig. 7 of the paper spans 0 … 1.4 m; errors beyond the cap are drawn on the top edge.
Y_CAP_M = 1.5


def plot_error_vs_length(result: dict, path: Path) -> Path:
    """Fig. 7 style: error against tether length, with a linear fit per method.

    Three panels: the closed-loop tracking error (true hover vs target: the paper's Table I /
    Fig. 7 metric), the closed-loop localization error (estimate vs truth) and the offline
    localization error (every estimator on the same recorded streams).

    The y axis stops at ``Y_CAP_M`` (or just above the largest error when all are smaller); larger
    errors (a diverging estimate) are drawn as triangles on the top edge and counted in the legend.
    """
    plt = _plt()
    methods = list(result["methods"])
    main_t = result["config"]["tension_n"]
    trials = [t for t in result["trials"] if t["method"] in methods]
    every = [_nan(t["loc_err_m"]) for t in trials] + [_nan(v) for t in trials
                                                      for v in t["offline_loc_err_m"].values()] \
        + [_nan(t.get("tracking_err_m", t["hover_err_m"])) for t in trials]
    finite = [v for v in every if math.isfinite(v)]
    top = min(Y_CAP_M, 1.15 * max(finite)) if finite else Y_CAP_M
    top = max(top, 0.05)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2), sharey=True)
    panels = (("tracking error (true hover vs target), closed loop", "tracking"),
              ("localization error, closed loop (each flies on its own estimate)", None),
              ("localization error, offline (same recorded streams)", "offline"))
    for ax, (title, mode) in zip(axes, panels):
        for m in (methods if mode != "offline" else list(result["offline"])):
            if mode == "tracking":
                rows = [t for t in trials if t["method"] == m]
                ys = [_nan(t.get("tracking_err_m", t["hover_err_m"])) for t in rows]
                fit = result["methods"][m].get("tracking_err_vs_length_fit") or {}
            elif mode is None:
                rows = [t for t in trials if t["method"] == m]
                ys = [_nan(t["loc_err_m"]) for t in rows]
                fit = result["methods"][m]["loc_err_vs_length_fit"]
            else:
                rows = trials
                ys = [_nan(t["offline_loc_err_m"].get(m)) for t in rows]
                fit = result["offline"][m]["loc_err_vs_length_fit"]
            xs = [_nan(t["tether_length_m"]) for t in rows]
            inside = [(x, y) for x, y in zip(xs, ys) if math.isfinite(y) and y <= top]
            above = [x for x, y in zip(xs, ys) if math.isfinite(y) and y > top]
            label = m + (f" ({len(above)} above {top:.2g} m)" if above else "")
            ax.scatter([p[0] for p in inside], [p[1] for p in inside], s=18, color=COLORS.get(m), alpha=0.8,
                       label=label)
            if above:
                ax.scatter(above, [top * 0.985] * len(above), s=30, marker="^", color=COLORS.get(m), alpha=0.8)
            slope, icpt = _nan(fit.get("slope")), _nan(fit.get("intercept"))
            finite_x = [x for x in xs if math.isfinite(x)]
            if math.isfinite(slope) and finite_x:
                gx = np.linspace(min(finite_x), max(finite_x), 10)
                ax.plot(gx, slope * gx + icpt, color=COLORS.get(m), lw=1.5,
                        label=f"{m} fit: {slope:+.3f} m/m")
        ax.set_title(title, fontsize=10)
        ax.set_ylim(0.0, top)
        ax.set_xlabel("tether length [m]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("error [m]")
    setup = result.get("setup", {})
    reel = "length-mode reel (each method's model arc length)" if setup.get("reel_mode") == "length" \
        else f"reel tension {main_t:g} N"
    fig.suptitle(f"Error vs tether length, setup {setup.get('name', 'ugv')} ({reel})")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_tension_sweep(result: dict, path: Path) -> Path | None:
    """Mean (and max) offline localization error per estimator against reel tension."""
    sweep = result.get("sweep") or []
    if not sweep:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    tensions = [e["tension_n"] for e in sweep]
    for m in result["offline"]:
        mean = [_nan(e["offline"][m]["loc_err_mean_m"]) for e in sweep]
        mx = [_nan(e["offline"][m]["loc_err_max_m"]) for e in sweep]
        ax.plot(tensions, mean, "o-", color=COLORS.get(m), label=f"{m} mean")
        ax.plot(tensions, mx, ":", color=COLORS.get(m), alpha=0.7, label=f"{m} max")
    if result.get("setup", {}).get("reel_mode", "tension") == "tension":
        ax.axvline(result["config"]["tension_n"], color="k", lw=0.8, ls="--", label="main run's tension")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("reel tension [N] (constant-tension reel)")
    ax.set_ylabel("localization error [m]")
    ax.set_title(f"Estimators on identical recorded data, over reel tension "
                 f"(setup {result.get('setup', {}).get('name', 'ugv')})", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_grid_plane(result: dict, path: Path) -> Path:
    """Fig. 6b style: the −45° plane, targets vs where each method hovered and thought it was."""
    plt = _plt()
    methods = list(result["methods"])
    fig, axes = plt.subplots(1, len(methods), figsize=(4.2 * len(methods), 4), sharey=True, squeeze=False)
    sel = [result["targets_reel"][i] for i in result["selected_indices"]]
    for ax, m in zip(axes[0], methods):
        rows = [t for t in result["trials"] if t["method"] == m]
        reel_z = result.get("setup", {}).get("reel_height_m", 0.0) or 0.0
        ax.scatter([math.hypot(p[0], p[1]) for p in sel], [p[2] + reel_z for p in sel], c="tab:blue",
                   marker="x", label="target")
        for t in rows:
            tgt = t["target_map"]
            tr = t["truth_mean"]
            if None in tgt or None in tr:
                continue
            p0 = np.asarray(result["setup"].get("reel_map", [0, 0, 0]), float)
            d_t = math.hypot(tgt[0] - p0[0], tgt[1] - p0[1])
            d_h = math.hypot(tr[0] - p0[0], tr[1] - p0[1])
            ax.plot([d_t, d_h], [tgt[2], tr[2]], color=COLORS.get(m), lw=1)
            ax.scatter([d_h], [tr[2]], color=COLORS.get(m), s=14,
                       marker="o" if not t["failed"] else "s")
        ax.set_title(f"{m}: true hover position", fontsize=10)
        ax.set_xlabel("horizontal distance from the reel [m]")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("height above the floor [m]")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
