"""A small analytic stand-in for the simulator, for testing the experiment pipeline only.

Same SimHandle interface as the PyBullet adapter: the UAV follows its set point with a first-order
lag plus a little wobble; the tether is the exact catenary between the reel and the UAV whose reel
tension equals the constant-tension set point (the taut branch); the UAV leans against the tether's
pull by the paper's free-body diagram. Sensors get Gaussian noise. It is *not* physics: the real
experiment uses marsupial_sim.
"""

from __future__ import annotations

import math

import numpy as np

RHO, G = 0.0061, 9.81
MASS = 0.61


def _catenary(span: float, rise: float, a: float) -> tuple[float, float, float]:
    """(u0, u1, length) of the catenary of parameter a through (0,0) and (span, rise)."""
    half = span / (2.0 * a)
    m = a * math.asinh(rise / (2.0 * a * math.sinh(half))) if half > 1e-12 else 0.0
    u0 = math.sinh((m - span / 2.0) / a)
    u1 = math.sinh((m + span / 2.0) / a)
    return u0, u1, a * (u1 - u0)


def _reel_tension(span: float, rise: float, a: float) -> float:
    u0, _, _ = _catenary(span, rise, a)
    return RHO * G * a * math.sqrt(1.0 + u0 * u0)


def solve_catenary(span: float, rise: float, tension: float) -> tuple[float, float, float, float]:
    """(a, u0, u1, length) on the taut branch with reel tension ``tension`` [N]."""
    span = max(span, 1e-6)
    lo, hi = math.log(span / 50.0), math.log(span * 1e6)
    # golden-section for the minimum tension
    f = lambda la: _reel_tension(span, rise, math.exp(la))  # noqa: E731
    a_, b_ = lo, hi
    for _ in range(80):
        c1 = b_ - (b_ - a_) * 0.618
        c2 = a_ + (b_ - a_) * 0.618
        if f(c1) < f(c2):
            b_ = c2
        else:
            a_ = c1
    la_min = (a_ + b_) / 2.0
    if f(la_min) >= tension:
        a = math.exp(la_min)
    else:
        lo2, hi2 = la_min, hi
        for _ in range(80):
            mid = (lo2 + hi2) / 2.0
            if f(mid) < tension:
                lo2 = mid
            else:
                hi2 = mid
        a = math.exp((lo2 + hi2) / 2.0)
    u0, u1, length = _catenary(span, rise, a)
    return a, u0, u1, length


class StandInSim:
    """Parked reel at ``reel_p`` (level, heading +x), UAV, constant-tension reel."""

    def __init__(self, tension: float, seed: int, reel_p=(-1.2, 1.2, 0.45), dt: float = 0.05,
                 bounds=((-1.25, -1.25, 0.0), (1.25, 1.25, 2.5)), noise: float = 1.0,
                 diverge_method_after: float | None = None) -> None:
        self.bounds_min = np.asarray(bounds[0], float)
        self.bounds_max = np.asarray(bounds[1], float)
        self._reel_p = np.asarray(reel_p, float)
        self._t = 0.0
        self._dt = dt
        self._rng = np.random.default_rng(seed)
        self._uav = self._reel_p + np.array([0.5, -0.5, 0.8])
        self._sp = self._uav.copy()
        self._tension = tension
        self._noise = noise
        self.closed = False

    @property
    def time(self) -> float:
        return self._t

    def step(self) -> None:
        alpha = min(1.0, self._dt / 0.4)
        self._uav = self._uav + alpha * (self._sp - self._uav) + self._rng.normal(0, 0.003, 3)
        self._t += self._dt

    def reading(self):
        from marsupial.paper_experiment.runner import Reading

        d = self._uav - self._reel_p
        span, rise = math.hypot(d[0], d[1]), d[2]
        a, u0, u1, length = solve_catenary(span, rise, self._tension)
        th1 = math.atan(u1)
        az = math.atan2(d[1], d[0])
        h = RHO * G * a
        t1 = h * math.sqrt(1 + u1 * u1)
        hdir = np.array([math.cos(az), math.sin(az), 0.0])
        thrust = np.array([0, 0, MASS * G]) + t1 * (math.cos(th1) * hdir + np.array([0, 0, math.sin(th1)]))
        zb = thrust / np.linalg.norm(thrust)
        axis = np.cross([0, 0, 1.0], zb)
        s = np.linalg.norm(axis)
        ang = math.atan2(s, zb[2])
        q = (0.0, 0.0, 0.0, 1.0) if s < 1e-12 else (*(axis / s * math.sin(ang / 2)), math.cos(ang / 2))
        n = self._noise
        r = self._rng
        return Reading(self._t, length + r.normal(0, 0.002 * n), th1 + r.normal(0, 0.005 * n),
                       az + r.normal(0, 0.005 * n), tuple(float(v) for v in q),
                       self._tension + r.normal(0, 0.02 * n))

    def uav_truth(self) -> np.ndarray:
        return self._uav.copy()

    def reel_pose(self):
        return self._reel_p.copy(), np.eye(3)

    def command_uav(self, position_map, velocity_map) -> None:
        self._sp = np.asarray(position_map, float).copy()

    def command_reel_tension(self, tension: float) -> None:
        self._tension = float(tension)

    def close(self) -> None:
        self.closed = True
