"""Speed benchmark of the three localizers (``marsupial bench localizer``)."""

from __future__ import annotations

import time

import numpy as np

from tether_localizer.estimate import METHODS, estimate
from tether_localizer.params import SensorNoise
from tether_localizer.synthetic import add_noise, studio_readings


def bench_localizer(batch: int = 1_000_000, repeat: int = 3, single_calls: int = 20_000,
                    seed: int = 0) -> dict[str, dict[str, float]]:
    """Measure throughput on noisy studio readings (``catenary`` with reel tension, the full
    fusion path).

    Returns ``{method: {"batch_per_s": readings/s for one call on ``batch`` readings (best of
    ``repeat``), "single_us": mean microseconds per one-reading call (best of ``repeat`` runs
    of ``single_calls`` calls)}}``.
    """
    rng = np.random.default_rng(seed)
    noise = SensorNoise()
    r = add_noise(studio_readings(batch, rng), noise, rng)
    m = min(single_calls, 1000, batch)
    singles = [(float(r.length[i]), float(r.elevation[i]), float(r.azimuth[i]),
                tuple(float(v) for v in r.quat[i]), float(r.tension[i])) for i in range(m)]
    out: dict[str, dict[str, float]] = {}
    for method in METHODS:
        tension = r.tension if method == "catenary" else None
        best = float("inf")
        for _ in range(repeat):
            t0 = time.perf_counter()
            estimate(method, r.length, r.elevation, r.azimuth, r.quat, tension=tension)
            best = min(best, time.perf_counter() - t0)
        use_t = method == "catenary"
        best_single = float("inf")
        for _ in range(repeat):
            t0 = time.perf_counter()
            for i in range(single_calls):
                L, th, ph, q, T = singles[i % m]
                estimate(method, L, th, ph, q, T if use_t else None)
            best_single = min(best_single, (time.perf_counter() - t0) / single_calls)
        out[method] = {"batch_per_s": batch / best, "single_us": best_single * 1e6}
    return out
