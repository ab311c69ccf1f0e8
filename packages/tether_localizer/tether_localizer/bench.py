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


def throughput_curve(batches: tuple[int, ...] = (1, 10, 100, 1_000, 10_000, 100_000, 1_000_000, 10_000_000),
                     seed: int = 0, min_time_s: float = 0.2, max_repeat: int = 1000) -> dict[str, list[dict[str, float]]]:
    """Throughput of one ``estimate`` call against its batch size, for each method (``catenary``
    with reel tension), on noisy studio readings.

    Each size is timed by calling ``estimate`` on that many readings repeatedly until ``min_time_s``
    [s] has passed (at least once, at most ``max_repeat`` calls), taking the best call.

    Returns ``{method: [{"batch": n, "per_s": readings per second, "call_s": best call [s]}, ...]}``.
    """
    rng = np.random.default_rng(seed)
    n_max = max(int(b) for b in batches)
    r = add_noise(studio_readings(n_max, rng), SensorNoise(), rng)
    out: dict[str, list[dict[str, float]]] = {}
    for method in METHODS:
        rows = []
        for n in sorted(int(b) for b in batches):
            args = (r.length[:n], r.elevation[:n], r.azimuth[:n], r.quat[:n])
            tension = r.tension[:n] if method == "catenary" else None
            best = float("inf")
            spent = 0.0
            calls = 0
            while calls < 1 or (spent < min_time_s and calls < max_repeat):
                t0 = time.perf_counter()
                estimate(method, *args, tension=tension)
                dt = time.perf_counter() - t0
                best = min(best, dt)
                spent += dt
                calls += 1
            rows.append({"batch": n, "per_s": n / best, "call_s": best})
        out[method] = rows
    return out
