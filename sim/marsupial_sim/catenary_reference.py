"""Analytic catenary through two points with a given arc length: the sim's validation reference.

Independent of the localizer on purpose: the simulated chain is checked against this curve, so it
must not share code with what is being evaluated.

A uniform, perfectly flexible, inextensible cable of length ``L`` hanging between ``p0`` and ``p1``
(``L`` > chord) lies in the vertical plane through both points. With horizontal coordinate ``x``
(from ``p0`` toward ``p1``) and height ``z``::

    z(x) = z0 + a (cosh((x - xv) / a) - cosh(-xv / a))
    s(x) = a (sinh((x - xv) / a) - sinh(-xv / a))            # arc length from p0

where ``a = H / (rho g)`` [m] is the catenary parameter and ``xv`` the vertex abscissa. With span
``X`` and rise ``Z``: ``sqrt(L^2 - Z^2) = 2 a sinh(X / (2a))`` fixes ``a``, and
``xv = X/2 - a atanh(Z / L)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


class CatenaryError(ValueError):
    """Geometry for which no hanging catenary exists (too short, vertical, non-finite input)."""


@dataclass(frozen=True)
class CatenaryReference:
    """A solved catenary between two points.

    Attributes:
        p0: first end point (the reel) [m], world frame, z up.
        p1: second end point (the UAV) [m].
        length: arc length [m].
        a: catenary parameter ``H / (rho g)`` [m].
        x_vertex: abscissa of the lowest point from ``p0`` along the horizontal direction [m]
            (may lie outside ``[0, span]``).
        span: horizontal distance between the ends [m].
        horizontal_dir: unit horizontal vector from ``p0`` toward ``p1`` (3,).
    """

    p0: np.ndarray
    p1: np.ndarray
    length: float
    a: float
    x_vertex: float
    span: float
    horizontal_dir: np.ndarray

    def x_at_arc_length(self, s: np.ndarray | float) -> np.ndarray:
        """Horizontal abscissa [m] of the point at arc length ``s`` [m] from ``p0``."""
        s = np.asarray(s, dtype=float)
        a, xv = self.a, self.x_vertex
        return xv + a * np.arcsinh(s / a + math.sinh(-xv / a))

    def point_at_arc_length(self, s: np.ndarray | float) -> np.ndarray:
        """World points [m] at arc lengths ``s`` [m] from ``p0``; shape ``(..., 3)``."""
        s = np.asarray(s, dtype=float)
        x = self.x_at_arc_length(s)
        a, xv = self.a, self.x_vertex
        z = self.p0[2] + a * (np.cosh((x - xv) / a) - math.cosh(-xv / a))
        out = self.p0 + x[..., None] * self.horizontal_dir
        out = np.array(out, dtype=float)
        out[..., 2] = z
        return out

    def tangent_at_arc_length(self, s: float) -> np.ndarray:
        """Unit tangent (3,) at arc length ``s`` [m], pointing from ``p0`` toward ``p1``."""
        x = float(self.x_at_arc_length(s))
        slope = math.sinh((x - self.x_vertex) / self.a)
        t = self.horizontal_dir + np.array([0.0, 0.0, slope])
        return t / np.linalg.norm(t)

    def horizontal_tension(self, linear_density_kg_m: float, g: float = 9.81) -> float:
        """Horizontal tension component ``H = a rho g`` [N] for a density [kg/m]."""
        return self.a * linear_density_kg_m * g


def solve_catenary(p0, p1, length: float, tol: float = 1e-12) -> CatenaryReference:
    """Solve the catenary of arc length ``length`` [m] hanging between ``p0`` and ``p1`` [m].

    Args:
        p0: first end point (3,) [m], z up.
        p1: second end point (3,) [m].
        length: arc length [m]; must exceed the chord.
        tol: relative tolerance on ``a`` for the bisection.

    Raises:
        CatenaryError: non-finite input, length not longer than the chord, or (nearly) vertical
            chord (span < 1e-9 m) where the hanging cable folds and no catenary exists.
    """
    p0 = np.asarray(p0, dtype=float).reshape(3)
    p1 = np.asarray(p1, dtype=float).reshape(3)
    if not (np.all(np.isfinite(p0)) and np.all(np.isfinite(p1)) and math.isfinite(length)):
        raise CatenaryError("end points and length must be finite")
    d = p1 - p0
    horiz = np.array([d[0], d[1], 0.0])
    span = float(np.linalg.norm(horiz))
    rise = float(d[2])
    chord = math.hypot(span, rise)
    if span < 1e-9:
        raise CatenaryError(f"vertical chord (span {span:.3g} m): no catenary")
    if length <= chord * (1.0 + 1e-12):
        raise CatenaryError(f"length {length} m must exceed the chord {chord} m")
    # sqrt(L^2 - Z^2) = 2 a sinh(X / 2a); with u = X / (2a): sinh(u)/u = sqrt(L^2-Z^2)/X =: r > 1.
    r = math.sqrt(length * length - rise * rise) / span
    lo, hi = 1e-12, 1.0
    while math.sinh(hi) / hi < r:
        hi *= 2.0
        if hi > 700.0:
            raise CatenaryError("length far too long for the span: catenary parameter underflows")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if math.sinh(mid) / mid < r:
            lo = mid
        else:
            hi = mid
        if hi - lo <= tol * hi:
            break
    u = 0.5 * (lo + hi)
    a = span / (2.0 * u)
    x_vertex = 0.5 * span - a * math.atanh(rise / length)
    return CatenaryReference(p0=p0, p1=p1, length=float(length), a=a, x_vertex=x_vertex,
                             span=span, horizontal_dir=horiz / span)
