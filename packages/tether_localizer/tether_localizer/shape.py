"""Static tether shapes in the vertical plane through reel and UAV: free catenary and touchdown.

All in the tether plane: horizontal span ``X`` [m] from the reel toward the UAV, rise ``Z`` [m]
above the reel. The tether has arc length ``L`` [m], weight per metre ``rg = rho g`` [N/m] and
horizontal tension ``H`` [N], so catenary parameter ``a = H / rg`` and ``k = L / a``; ``theta``
is the tangent elevation at the UAV (``c = cos theta``, ``s = sin theta``).

**Free** (``EQUATIONS.md``, last section): slopes ``u1 = tan theta`` at the UAV, ``u0 = u1 - k``
at the reel; :func:`free_xz_vec` evaluates ``X = a (asinh u1 - asinh u0)``,
``Z = a (sqrt(1+u1^2) - sqrt(1+u0^2))`` without cancellation. When ``u0 < 0 < u1`` the vertex lies
between reel and UAV, ``a (sqrt(1+u0^2) - 1) = L w^2 / (k c (q + c))`` below the reel
(``w = c u0``, ``q = sqrt(c^2 + w^2)``).

**Touchdown** (``grounded``): when that vertex would be below the floor, ``h = -floor_z`` [m]
below the reel (``h >= 0``), the tether lies on the floor instead. It leaves the reel downward on
a catenary arc whose vertex touches the floor (horizontal extent ``x2 = a acosh(1 + h/a)``, arc
``s2 = sqrt(h^2 + 2 a h)``), lies straight on the floor for ``d = L - s1 - s2``, and rises from a
second vertex on the floor to the UAV (arc ``s1 = a tan theta``, extent ``x1 = a asinh(tan
theta)``, rise ``a (sec theta - 1)``). One horizontal tension holds on both arcs (no friction in
the geometry; friction enters the reel tension's noise, see :mod:`tether_localizer.posterior`):

    X = L + a (asinh t - t) + a acosh(1 + h/a) - sqrt(h^2 + 2 a h),   t = tan theta
    Z = -h + a s^2 / (c (1 + c))

For a reel on the floor (``h = 0``) the last two terms of ``X`` vanish. The free and touchdown
shapes agree where the free vertex just touches the floor (``d = 0``).
"""

from __future__ import annotations

import math

import numpy as np

from tether_localizer import _common as cm


def free_xz_vec(L, c, s, k):
    """Span ``X`` and rise ``Z`` [m] of the free catenary, with the auxiliaries ``w``, ``q``,
    ``G`` (see ``catenary.py``). ``L`` length [m], ``c``/``s`` cosine/sine of the UAV-end
    elevation (c > 0), ``k = L / a`` [-]."""
    w = s - k * c
    q = np.sqrt(c * c + w * w)
    z = L * (s + w) / (1.0 + q)
    opp = (w < 0.0) & (s >= 0.0)
    den = s * q + w
    dens = np.where(den != 0.0, den, 1.0)
    g_same = np.where(den != 0.0, c * (s + w) / dens, c)
    kc2 = np.where(opp, k * c * c, 1.0)
    g = np.where(opp, (s * q - w) / kc2, g_same)
    x = L * g * cm.asinhc_vec(k * g)
    return x, z, w, q, g


def free_xz_scalar(L, c, s, k):
    """Scalar :func:`free_xz_vec`."""
    w = s - k * c
    q = math.sqrt(c * c + w * w)
    z = L * (s + w) / (1.0 + q)
    if w < 0.0 and s >= 0.0:
        g = (s * q - w) / (k * c * c)
    else:
        den = s * q + w
        g = c * (s + w) / den if den != 0.0 else c
    return L * g * cm.asinhc_scalar(k * g), z, w, q, g


def dip_vec(L, c, s, k, w, q):
    """Depth [m] of the free catenary's lowest point below the reel (0 when the tether does not
    dip below the reel: ``u0 >= 0`` or the UAV end itself points down)."""
    dips = (w < 0.0) & (s > 0.0)
    kk = np.where(dips, k, 1.0)
    return np.where(dips, L * w * w / (kk * c * (q + c)), 0.0)


def dip_scalar(L, c, s, k, w, q):
    """Scalar :func:`dip_vec`."""
    if w < 0.0 and s > 0.0:
        return L * w * w / (k * c * (q + c))
    return 0.0


def grounded_xz_vec(L, c, s, a, h):
    """Touchdown shape: span ``X``, rise ``Z`` [m] and the partials ``dX/da``, ``dZ/da`` [-],
    ``dX/dtheta``, ``dZ/dtheta`` [m/rad], and the lying length ``d`` [m].

    ``a`` catenary parameter [m] (> 0), ``h`` floor depth below the reel [m] (>= 0); ``c > 0``,
    ``s > 0``. ``dX/dL = 1``, ``dZ/dL = 0``.
    """
    t = s / c
    ash = np.arcsinh(t)
    hr = h / a
    ach = np.arccosh(1.0 + hr)
    s2 = np.sqrt(h * h + 2.0 * a * h)
    s1 = a * t
    x = L + a * (ash - t) + a * ach - s2
    z = -h + a * s * s / (c * (1.0 + c))
    with np.errstate(invalid="ignore", divide="ignore"):
        reel_da = np.where(h > 0.0, ach - 2.0 * h / np.where(s2 > 0.0, s2, 1.0), 0.0)
    x_a = ash - t + reel_da
    z_a = s * s / (c * (1.0 + c))
    x_t = a * (c - 1.0) / (c * c)
    z_t = a * s / (c * c)
    return x, z, x_a, z_a, x_t, z_t, L - s1 - s2



def tether_xz_vec(L, c, s, k, h):
    """Span and rise [m] of the static tether for ``k = L / a`` (free, or touchdown where the free
    vertex would be below a floor ``h`` [m] under the reel; ``h`` NaN or inf = no floor), and the
    grounded mask."""
    x, z, w, q, _ = free_xz_vec(L, c, s, k)
    with np.errstate(invalid="ignore"):
        down = (s > 0.0) & (dip_vec(L, c, s, k, w, q) > h)
    if down.any():
        i = np.flatnonzero(down)
        xg, zg = grounded_xz_vec(L[i], c[i], s[i], L[i] / k[i], h[i])[:2]
        x = x.copy()
        z = z.copy()
        x[i] = xg
        z[i] = zg
    return x, z, down



def reel_tension_model_vec(H, L, c, s, rg, h, grounded):
    """Tension at the reel exit [N] for horizontal tension ``H`` [N]: ``sqrt(H^2 + (H tan theta -
    rg L)^2)`` for a free tether, ``H + rg h`` when it lies on the floor (frictionless), and its
    derivative ``dT/dH`` [-]."""
    t = s / c
    v = H * t - rg * L
    tf = np.sqrt(H * H + v * v)
    tg = H + rg * np.where(grounded, h, 0.0)
    return np.where(grounded, tg, tf), np.where(grounded, 1.0, (H + v * t) / tf)
