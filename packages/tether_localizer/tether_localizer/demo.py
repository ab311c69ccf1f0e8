"""Offline demo: the three localizers on readings generated from true catenaries.

This is what ``make demo`` runs until the simulator exists.
"""

from __future__ import annotations

import sys

import numpy as np

from tether_localizer.estimate import estimate
from tether_localizer.params import LocalizerParams, SensorNoise
from tether_localizer.status import status_word
from tether_localizer.synthetic import add_noise, studio_readings


def demo_rows(n: int = 2000, seed: int = 0, params: LocalizerParams | None = None,
              noise: SensorNoise | None = None) -> list[dict]:
    """Position errors [m] of every method on ``n`` noisy studio readings.

    Returns one dict per row: ``name``, ``valid`` (readings with a finite estimate), ``ok``
    (status ok), ``mean``, ``median``, ``p95``, ``max`` Euclidean error [m] over valid readings,
    ``top_status`` (most frequent non-ok status word, or '').
    """
    p = params or LocalizerParams()
    nz = noise or SensorNoise()
    rng = np.random.default_rng(seed)
    truth = studio_readings(n, rng, p)
    meas = add_noise(truth, nz, rng)
    runs = [("straight", "straight", None), ("paper", "paper", None),
            ("catenary", "catenary", None), ("catenary+reel tension", "catenary", meas.tension)]
    rows = []
    for name, method, tension in runs:
        est = estimate(method, meas.length, meas.elevation, meas.azimuth, meas.quat,
                       tension=tension, params=p, noise=nz)
        err = np.linalg.norm(est.position - truth.position, axis=1)
        valid = np.isfinite(err)
        e = err[valid]
        bad = est.status[est.status != 0]
        top = ""
        if bad.size:
            codes, counts = np.unique(bad, return_counts=True)
            top = status_word(int(codes[np.argmax(counts)]))
        rows.append({
            "name": name, "valid": int(valid.sum()), "ok": int((est.status == 0).sum()),
            "mean": float(e.mean()) if e.size else float("nan"),
            "median": float(np.median(e)) if e.size else float("nan"),
            "p95": float(np.percentile(e, 95)) if e.size else float("nan"),
            "max": float(e.max()) if e.size else float("nan"),
            "top_status": top,
        })
    return rows


def format_table(rows: list[dict], n: int) -> str:
    """Plain-text table of :func:`demo_rows`."""
    head = f"{'method':<22} {'valid':>6} {'ok':>6} {'mean':>8} {'median':>8} {'p95':>8} {'max':>8}  most common non-ok status"
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r['name']:<22} {r['valid']:>6} {r['ok']:>6} {r['mean']:>8.3f} "
                     f"{r['median']:>8.3f} {r['p95']:>8.3f} {r['max']:>8.3f}  {r['top_status']}")
    lines.append(f"position error [m] over {n} readings")
    return "\n".join(lines)


def run_demo(n: int = 2000, seed: int = 0) -> int:
    """Generate ``n`` readings, run all methods, write the error table to stdout; exit code 0.

    Readings: reel at the origin, UAV over a studio-like range (span and rise 0.3-2.5 m, any
    azimuth), horizontal tether tension 0.2-3 N, the paper's physical parameters, attitude from
    the hover force balance, and the default :class:`SensorNoise` added.
    """
    if n < 1:
        sys.stderr.write("demo: need at least one reading\n")
        return 2
    nz = SensorNoise()
    rows = demo_rows(n, seed, noise=nz)
    out = sys.stdout
    out.write("Tether localizer on generated readings (true catenaries, paper's G = 6 N, "
              "rho = 0.0061 kg/m; noise 1-sigma: "
              f"length {nz.length_m} m, elevation/azimuth {nz.elevation_rad}/{nz.azimuth_rad} rad, "
              f"lean {nz.lean_rad} rad, tension {nz.tension_n} N)\n")
    out.write(format_table(rows, n) + "\n")
    return 0
