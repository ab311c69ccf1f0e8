"""Statistics of the paper-grid experiment: Table I figures and Fig. 7 linear fits."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

#: Table I of the paper ("average tracking error", its row says "average localization error": the
#: motion-capture hover position against the target, Fotokite Pro in a motion-capture studio).
PAPER_TABLE_I = {"straight_m": 0.5335, "proposed_m": 0.3675, "improvement_pct": 31.12}


def _finite(values: Iterable[float]) -> np.ndarray:
    arr = np.asarray([v for v in values], dtype=float)
    return arr[np.isfinite(arr)]


def _min(values: Iterable[float | None]) -> float:
    arr = _finite(math.nan if v is None else v for v in values)
    return float(arr.min()) if arr.size else math.nan


def median(values: Iterable[float]) -> float:
    """Median of the finite values (NaN when none)."""
    arr = _finite(values)
    return float(np.median(arr)) if arr.size else math.nan


def mean_max(values: Iterable[float]) -> tuple[float, float, int]:
    """``(mean, max, count)`` of the finite values (NaN, NaN, 0 when none)."""
    arr = _finite(values)
    if arr.size == 0:
        return math.nan, math.nan, 0
    return float(arr.mean()), float(arr.max()), int(arr.size)


def linear_fit(x: Sequence[float], y: Sequence[float]) -> dict[str, float]:
    """Least-squares line ``y = slope x + intercept`` over the finite pairs.

    Returns ``{"slope": [y/x], "intercept": [y], "r2": [-], "n": count}``; NaN figures when fewer
    than two distinct x values remain.
    """
    xa, ya = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(xa) & np.isfinite(ya)
    xa, ya = xa[ok], ya[ok]
    if xa.size < 2 or np.ptp(xa) < 1e-12:
        return {"slope": math.nan, "intercept": math.nan, "r2": math.nan, "n": int(xa.size)}
    slope, intercept = np.polyfit(xa, ya, 1)
    pred = slope * xa + intercept
    ss_res = float(np.sum((ya - pred) ** 2))
    ss_tot = float(np.sum((ya - ya.mean()) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else math.nan
    return {"slope": float(slope), "intercept": float(intercept), "r2": float(r2), "n": int(xa.size)}


def improvement_pct(baseline: float, value: float) -> float:
    """Percentage by which ``value`` improves on ``baseline`` (positive = smaller error)."""
    if not (math.isfinite(baseline) and math.isfinite(value)) or baseline <= 0:
        return math.nan
    return 100.0 * (baseline - value) / baseline


def summarize_closed_loop(records: Sequence[dict]) -> dict[str, float | int | list]:
    """Table I figures for the trials flown with one method (records as dicts).

    ``tracking_err_*`` is the paper's Table I metric (true hover position against the target,
    the mean over the hover); ``loc_err_*`` is the localization error (estimate against truth).

    Means and maxima are over every trial that produced a number, failed ones included (a
    failure is reported, not hidden by leaving it out); ``n_failed`` and ``failures`` say which.
    """
    loc = mean_max(r["loc_err_m"] for r in records)
    hov = mean_max(r["hover_err_m"] for r in records)
    ok = [r for r in records if not r["failed"]]
    loc_ok = mean_max(r["loc_err_m"] for r in ok)
    hov_ok = mean_max(r["hover_err_m"] for r in ok)
    fit = linear_fit([r["tether_length_m"] for r in records], [r["loc_err_m"] for r in records])
    tr = mean_max(r.get("tracking_err_m", r["hover_err_m"]) for r in records)
    tr_fit = linear_fit([r["tether_length_m"] for r in records],
                        [r.get("tracking_err_m", r["hover_err_m"]) for r in records])
    return {
        "n_trials": len(records),
        "n_failed": len(records) - len(ok),
        "loc_err_mean_m": loc[0], "loc_err_max_m": loc[1],
        "loc_err_median_m": median(r["loc_err_m"] for r in records),
        "hover_err_mean_m": hov[0], "hover_err_max_m": hov[1],
        "hover_err_median_m": median(r["hover_err_m"] for r in records),
        "tracking_err_mean_m": tr[0], "tracking_err_max_m": tr[1],
        "tracking_err_median_m": median(r.get("tracking_err_m", r["hover_err_m"]) for r in records),
        "loc_err_mean_ok_m": loc_ok[0], "hover_err_mean_ok_m": hov_ok[0],
        "hover_std_mean_m": mean_max(r["hover_std_m"] for r in records)[0],
        "settle_time_mean_s": mean_max(r["settle_time_s"] for r in records)[0],
        "loc_err_vs_length_fit": fit,
        "tracking_err_vs_length_fit": tr_fit,
        "tether_lowest_min_m": _min(r.get("tether_lowest_m") for r in records),
        "floor_contact_trials": sum(1 for r in records if (r.get("floor_contact_fraction") or 0) > 0),
        "tether_on_floor_mean_m": mean_max(r.get("tether_on_floor_m", math.nan) if r.get("tether_on_floor_m")
                                           is not None else math.nan for r in records)[0],
        "failures": [{"index": r["index"], "reason": r["reason"]} for r in records if r["failed"]],
    }


def summarize_offline(records: Sequence[dict], methods: Sequence[str]) -> dict[str, dict]:
    """Every estimator's error on the same recorded streams (all trials in ``records``)."""
    out: dict[str, dict] = {}
    lengths = [r["tether_length_m"] for r in records]
    for m in methods:
        errs = [r["offline_loc_err_m"].get(m, math.nan) for r in records]
        mean, mx, n = mean_max(errs)
        out[m] = {"loc_err_mean_m": mean, "loc_err_max_m": mx, "loc_err_median_m": median(errs), "n": n,
                  "n_no_estimate": len(errs) - n,
                  "loc_err_vs_length_fit": linear_fit(lengths, errs)}
    return out
