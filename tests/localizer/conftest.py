"""Fixtures of the localizer tests: mixed good and bad readings."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tether_localizer import SensorNoise
from tether_localizer.synthetic import add_noise, lean_quaternion, studio_readings


def mixed_readings(seed: int = 0, n_good: int = 300):
    """(length, elevation, azimuth, quat (N,4), tension) with noisy good readings followed by
    every kind of bad one."""
    rng = np.random.default_rng(seed)
    r = add_noise(studio_readings(n_good, rng), SensorNoise(), rng)
    L = list(r.length)
    th = list(r.elevation)
    ph = list(r.azimuth)
    q = [tuple(v) for v in r.quat]
    T = list(np.where(rng.random(n_good) < 0.5, r.tension, np.nan))
    good_q = tuple(lean_quaternion(1.2, 0.3))
    level = (0.0, 0.0, 0.0, 1.0)
    toward = tuple(lean_quaternion(1.2, 0.3 + math.pi))
    bad = [
        (math.nan, 0.5, 0.3, good_q, math.nan),
        (2.0, math.nan, 0.3, good_q, 1.0),
        (2.0, 0.5, math.inf, good_q, 1.0),
        (-1.0, 0.5, 0.3, good_q, 1.0),
        (2.0, 1.7, 0.3, good_q, 1.0),
        (2.0, -1.6, 0.3, good_q, math.nan),
        (2.0, math.pi / 2, 0.3, good_q, 1.0),          # vertical
        (2.0, math.pi / 2 - 1e-8, 0.3, level, 1.0),     # vertical
        (2.0, 0.5, 0.3, (0.0, 0.0, 0.0, 0.0), math.nan),  # zero quaternion
        (2.0, 0.5, 0.3, (0.0, 0.0, 0.0, 2.0), 1.0),     # non-unit, with tension
        (2.0, 0.5, 0.3, (math.nan, 0.0, 0.0, 1.0), math.nan),
        (2.0, 0.5, 0.3, level, math.nan),               # level UAV: slack
        (2.0, 0.5, 0.3, toward, math.nan),              # leaning toward the reel
        (2.0, 1.25, 0.3, good_q, math.nan),             # lean below the tether angle
        (2.0, 1.2, 0.3, good_q, math.nan),              # lean equal to the tether angle
        (2.0, 0.5, 0.3, good_q, -1.0),                  # negative tension
        (2.0, 0.5, 0.3, good_q, math.inf),
        (2.0, 0.5, 0.3, good_q, 0.0),
        (2.0, 0.5, 0.3, good_q, 0.05),                  # below what any catenary needs
        (2.0, 0.5, 0.3, good_q, 0.11),                  # two catenaries fit
        (2.0, 0.5, 0.3, level, 0.11),                   # two fit, no lean to choose
        (2.0, -0.3, 0.3, good_q, 2.0),                  # below the reel (paper: nonpositive)
        (0.0, 0.0, 0.0, good_q, math.nan),
        (1e6, 0.5, 0.3, good_q, 1e6),
        (1e-9, 0.5, 0.3, good_q, 1e-3),
    ]
    for row in bad:
        L.append(row[0])
        th.append(row[1])
        ph.append(row[2])
        q.append(row[3])
        T.append(row[4])
    return (np.array(L), np.array(th), np.array(ph), np.array(q, dtype=float), np.array(T))


@pytest.fixture(scope="session")
def mixed():
    """:func:`mixed_readings` with the default seed."""
    return mixed_readings()
