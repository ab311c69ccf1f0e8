"""The horizontal tension as an unknown: a 1-D posterior for readings where first order fails.

Given the length ``L`` and the elevation ``theta``, the tether's shape (free or lying on the floor,
:mod:`tether_localizer.shape`) and so the UAV position depend on one unknown, the horizontal
tension ``H`` [N]. Two measurements speak about it:

- the lean angle ``beta`` in the tether plane, through the hover force balance (Eqs. 2-3):
  ``beta(H) = atan2(G + H tan theta, H)`` (the same at the UAV whether or not part of the tether
  lies on the floor);
- the reel tension ``T``: ``sqrt(H^2 + (H tan theta - rho g L)^2)`` for a free tether,
  ``H + rho g h`` when it lies on a floor ``h`` below the reel. Floor friction lets the reel side
  differ from ``H`` by up to ``mu rho g d`` (``d`` the lying length); that enters as the variance
  of a uniform error, ``(mu rho g d)^2 / 3``.

Each has a Gaussian likelihood with the sensor's sigma, widened by the first-order effect of the
elevation (and length) noise on the prediction. Where the first-order estimate is not trustworthy
(``sigma_H / H`` above ``SensorNoise.weak_tension_rel``) or the tether touches the floor, the
likelihood is evaluated on a grid in ``log H`` (a coarse grid over the whole physical range,
``k = L / a`` from ``K_GRID_MIN`` to ``K_GRID_MAX``, then two zooms onto the region within
``ZOOM_LOGLIK`` of the best point; bimodal reel-tension roots stay inside the window).

The estimate is the shape at the maximum-likelihood ``H`` (refined by Gauss-Newton, so
noise-free readings are reproduced exactly). The covariance is the second moment of the shape
about it under the posterior, plus the direct first-order effect of the length and elevation
noise at fixed ``H`` and its cross term with the shift of the maximum-likelihood ``H`` that the
same elevation (length) error causes (:func:`_ml_partials`). The prior (:func:`_log_prior`): the
UAV anywhere in the room with equal probability, ``H`` scale-free (log-uniform) up to about the
UAV's weight; given the measured length and elevation that weights each ``H`` by the density of
readings its position gives, ``|d(X, Z)/d(L, theta)|``. (A prior flat in ``H`` piles its weight
on the taut side: readings whose truth was slack sat far outside their covariance, and those
of a taut truth got one too wide.) Where the posterior is weak (its sigma of ``log H`` above
``weak_rel``) the reading is flagged ``weak_tension``. Where it is narrow (reported ``ok``) the
covariance must also hold its tails (:func:`_cover_tails`): the shape at each end of the
``COVER_SIGMAS`` likelihood interval of ``H``, and at ``RING_POINTS`` points around the
``COVER_SIGMAS`` ellipse of the elevation error and ``H`` jointly, must lie within
``COVER_SIGMAS`` of the estimate. A shape that steepens or bends toward one end (toward slack it
moves faster with ``H``) leaves that end outside the ellipse of a second moment dominated by the
bulk, and a truth out in the tail (a 3-4 sigma reel tension or lean, or a lean and an elevation
error that push ``H`` the same way) would otherwise be reported ``ok`` 5-7 sigma off. A reel
tension that no ``H`` reconciles with the lean (joint chi-square above ``CONSISTENT_CHI2``) is
left out, flagged ``bad_tension``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from tether_localizer.shape import (dip_vec, free_xz_vec, grounded_xz_vec,
                                    reel_tension_model_vec, tether_xz_vec)

#: grid range in ``k = L / a`` [-]: from nearly straight to two hanging strands
K_GRID_MIN = 1e-10
K_GRID_MAX = 300.0
#: points of the coarse grid and of each zoom
N_COARSE = 24
N_ZOOM = 16
#: the zoom keeps the grid points within this many log-likelihood units of the best one [-]
ZOOM_LOGLIK = 10.0
#: the reel tension is left out when the best joint chi-square exceeds the lean-only one by more
#: than this [-] (a 4-sigma disagreement)
CONSISTENT_CHI2 = 16.0
#: the covariance holds the shape at both ends of the likelihood interval of H of this many
#: sigmas within as many sigmas of the estimate (0 = off; the same 4 sigmas over which
#: ``catenary.NL_SIGMAS`` checks first order) [-]
COVER_SIGMAS = 4.0
#: ... and the shape at this many points, evenly spaced in angle, around the COVER_SIGMAS
#: ellipse of the elevation error and H jointly [-]
RING_POINTS = 8
#: the prior on H is log-uniform up to about PRIOR_SCALE times the UAV's weight,
#: exp(-H / (s G)) [-]
PRIOR_SCALE = 1.0
#: the local grid (common case): N_LOCAL points over H +- LOCAL_SPAN sigma, kept when both
#: ends are LOCAL_EDGE_LOGLIK below the best point [-]
N_LOCAL = 21
LOCAL_SPAN = 5.0
LOCAL_FLOOR = 0.05
LOCAL_EDGE_LOGLIK = 8.0
#: offsets of the grid points put around each local maximum, in units of its width [-]
CLUSTER = np.array([-3.0, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 3.0])
#: Gauss-Newton iterations that refine the maximum-likelihood log H
GN_ITERATIONS = 12
#: ... stopping once no step moves log H by more than this [-]
GN_TOL = 1e-11


class HPosterior(NamedTuple):
    """Result of :func:`h_posterior_vec` for M readings (arrays (M,)).

    Attributes:
        h: maximum-likelihood horizontal tension [N].
        x, z: span and rise of the shape at ``h`` [m].
        axx, axz, azz: covariance of (X, Z) [m^2] (posterior spread + length/elevation terms).
        grounded: the shape at ``h`` lies on the floor.
        tension_dropped: a reel tension was given but left out as inconsistent.
        weak: the posterior standard deviation of ``log H`` exceeds ``weak_rel``.
    """

    h: np.ndarray
    x: np.ndarray
    z: np.ndarray
    axx: np.ndarray
    axz: np.ndarray
    azz: np.ndarray
    grounded: np.ndarray
    tension_dropped: np.ndarray
    weak: np.ndarray


def _lean_model_vec(H, L, c, s, t, h, rg, G, vb, vt):
    """What a hovering UAV's lean says for ``H`` [N]: the grounded mask of the shape, the
    predicted lean ``atan2(G + H tan theta, H)`` [rad], ``r2 = H^2 + (G + H tan theta)^2`` [N^2]
    and the lean's variance widened by the elevation noise [rad^2]."""
    k = L * rg / H
    w = s - k * c
    q = np.sqrt(c * c + w * w)
    grounded = (s > 0.0) & (dip_vec(L, c, s, k, w, q) > h)
    gy = G + H * t
    r2 = H * H + gy * gy
    db_dt = H * H / (c * c * r2)
    return grounded, np.arctan2(gy, H), r2, vb + db_dt * db_dt * vt


def _reel_model_vec(H, L, c, s, t, h, rg, grounded, vt, vl, vT, mu):
    """What the reel's tension says for ``H`` [N]: the predicted reel tension ``Tp`` [N], its
    partials ``dT/dH`` [-], ``dT/dtheta`` [N/rad] and ``dT/dL`` [N/m] (zero on the floor,
    where the reel pulls ``H + rho g h``), and the tension's variance widened by the elevation
    and length noise and, on the floor, by friction over the lying length [N^2]."""
    Tp, dTdH = reel_tension_model_vec(H, L, c, s, rg, h, grounded)
    v = H * t - rg * L
    tf = np.sqrt(H * H + v * v)
    dT_dt = np.where(grounded, 0.0, v * H / (c * c * tf))
    dT_dL = np.where(grounded, 0.0, -v * rg / tf)
    hh = np.where(grounded, h, 0.0)
    d = np.where(grounded, L - H / rg * t - np.sqrt(hh * hh + 2.0 * H / rg * hh), 0.0)
    fr = mu * rg * np.maximum(d, 0.0)
    vTe = vT + dT_dt * dT_dt * vt + dT_dL * dT_dL * vl + fr * fr / 3.0
    return Tp, dTdH, dT_dt, dT_dL, vTe


def _loglik_vec(H, L, c, s, t, beta, lean_on, T, T_on, h, rg, G, vb, vt, vl, vT, mu):
    """Log-likelihood parts (chi-square halves, negated) of ``H`` (broadcast (M, K)): returns
    ``(lean_ll, reel_ll, grounded)`` with 0 where a measurement is off."""
    grounded, bpred, _, vbe = _lean_model_vec(H, L, c, s, t, h, rg, G, vb, vt)
    lean_ll = np.where(lean_on, -0.5 * (beta - bpred) ** 2 / vbe, 0.0)
    Tp, _, _, _, vTe = _reel_model_vec(H, L, c, s, t, h, rg, grounded, vt, vl, vT, mu)
    reel_ll = np.where(T_on, -0.5 * (T - Tp) ** 2 / vTe, 0.0)
    return lean_ll, reel_ll, grounded


def _ml_partials(u, L, c, s, t, lean_on, T_on, h, rg, G, vb, vt, vl, vT, mu):
    """How the maximum-likelihood ``log H`` moves with the measured elevation and length:
    ``(du/dtheta [1/rad], du/dL [1/m])`` at ``u`` (M,), to first order (implicit function of
    the weighted least-squares condition on the lean and reel residuals, each with the variance
    its likelihood uses).

    The elevation enters the lean's prediction ``atan2(G + H tan theta, H)`` and the free reel
    tension, the length only the free reel tension; a tether on the floor pulls ``H + rho g h``
    at the reel, independent of both."""
    H = np.exp(u)
    grounded, _, r2, vbe = _lean_model_vec(H, L, c, s, t, h, rg, G, vb, vt)
    db_du = -G * H / r2
    db_dt = H * H / (c * c * r2)
    _, dTdH, dT_dt, dT_dL, vTe = _reel_model_vec(H, L, c, s, t, h, rg, grounded, vt, vl, vT, mu)
    dT_du = H * dTdH
    with np.errstate(invalid="ignore", divide="ignore"):
        wb = np.where(lean_on, 1.0 / vbe, 0.0)
        wT = np.where(T_on, 1.0 / vTe, 0.0)
        den = wb * db_du * db_du + wT * dT_du * dT_du
        ok = den > 0.0
        dens = np.where(ok, den, 1.0)
        du_dt = np.where(ok, -(wb * db_du * db_dt + wT * dT_du * dT_dt) / dens, 0.0)
        du_dl = np.where(ok, -(wT * dT_du * dT_dL) / dens, 0.0)
    return np.nan_to_num(du_dt), np.nan_to_num(du_dl)


def _solve_vec(ll_parts, gn_step, L, rg, T_on, m, seeds=None):
    """Grid, zooms and Gauss-Newton for the readings' log-likelihood ``ll_parts(u, T_on)``.

    Returns the final grid ``u`` (M, K) in log H (sorted: the zoomed window's uniform points
    and a cluster of points around each local maximum found, spaced by its own width, so narrow
    peaks are resolved), its log-likelihood and grounded masks, the maximum-likelihood
    ``log H`` and the physical bounds ``lo, hi``."""
    lo0 = np.log(L * rg / K_GRID_MAX)
    hi0 = np.log(L * rg / K_GRID_MIN)
    rows = np.arange(m)
    # the coarse grid and the closed-form candidates (lean, both reel roots) decide the window
    u = _grid(lo0, hi0, N_COARSE)
    if seeds is not None:
        sd = np.clip(np.where(np.isfinite(seeds), seeds, lo0[:, None]), lo0[:, None],
                     hi0[:, None])
        u = np.sort(np.concatenate([u, sd], axis=1), axis=1)
    le, re, _ = ll_parts(u, T_on)
    ll = le + re
    lo, hi = lo0, hi0
    for _ in range(2):
        lo, hi = _zoom(lo, hi, ll, u)
        u = _grid(lo, hi, N_ZOOM)
        le, re, gr = ll_parts(u, T_on)
        ll = le + re
    # Gauss-Newton from the most likely grid point, from the one of least squared residual
    # (they differ where a narrow exact fit hides between grid points next to a broad plateau)
    # and from each candidate, all at once; every local maximum found gets its own cluster of
    # grid points
    radius = (hi - lo) / (N_ZOOM - 1)
    grid_cost = gn_step(u, T_on, grid=True)[1]
    starts = [u[rows, ll.argmax(axis=1)], u[rows, grid_cost.argmin(axis=1)]]
    if seeds is not None:
        starts += [np.where(np.isfinite(seeds[:, j]), np.clip(seeds[:, j], lo0, hi0),
                            starts[0]) for j in range(seeds.shape[1])]
    opts, costs, den = _gauss_newton_vec(
        lambda uu, t_on: gn_step(uu, t_on, grid=True), np.stack(starts, 1), lo0[:, None],
        hi0[:, None], T_on, radius[:, None])
    span = np.maximum(hi - lo, 1e-4)[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        widths = np.clip(1.0 / np.sqrt(den), 1e-4, span)
    widths = np.where(np.isfinite(widths), widths, span)
    ub = opts[rows, costs.argmin(axis=1)]
    # one cluster per distinct maximum (starts that met at the same one add none)
    same = np.abs(opts[:, :, None] - opts[:, None, :]) < 0.25 * widths[:, :, None]
    dup = np.tril(same.transpose(0, 2, 1), k=-1).any(axis=2)
    cluster = opts[:, :, None] + widths[:, :, None] * CLUSTER[None, None, :]
    cluster = np.where(dup[:, :, None], u[:, :1, None], cluster).reshape(m, -1)
    u = np.sort(np.concatenate([u, np.clip(cluster, lo0[:, None], hi0[:, None])], axis=1),
                axis=1)
    le, re, gr = ll_parts(u, T_on)
    return u, le + re, gr, ub, np.minimum(lo, u[:, 0]), np.maximum(hi, u[:, -1])


def _zoom(lo, hi, ll, u):
    """New [lo, hi] in log H around the grid points within ZOOM_LOGLIK of the best, one grid
    step beyond each side (so a peak between two points is kept)."""
    best = ll.max(axis=1, keepdims=True)
    near = ll >= best - ZOOM_LOGLIK
    kk = ll.shape[1]
    idx = np.arange(kk)
    first = np.where(near, idx, kk).min(axis=1)
    last = np.where(near, idx, -1).max(axis=1)
    rows = np.arange(u.shape[0])
    new_lo = u[rows, np.maximum(first - 1, 0)]
    new_hi = u[rows, np.minimum(last + 1, kk - 1)]
    return new_lo, new_hi


def _grid(lo, hi, n):
    f = np.linspace(0.0, 1.0, n)
    return lo[:, None] + (hi - lo)[:, None] * f[None, :]


def h_posterior_vec(L, c, s, beta, lean_ok, T, h, rg: float, G: float, vb: float, vt: float,
                    vl: float, vT: float, mu: float, weak_rel: float,
                    seeds: np.ndarray | None = None) -> HPosterior:
    """Posterior of the horizontal tension for M readings (all arrays (M,)).

    Args:
        L: length [m]; c, s: cos/sin of the elevation at the UAV (c > 0).
        beta: lean angle in the tether plane [rad]; lean_ok: it is usable.
        T: reel tension [N], NaN = none. h: floor depth below the reel [m], inf = no floor.
        rg: tether weight per metre [N/m]; G: UAV weight [N].
        vb, vt, vl, vT: variances of lean [rad^2], elevation [rad^2], length [m^2], tension [N^2].
        mu: floor friction coefficient [-].
        weak_rel: posterior sigma of log H [-] above which a reading counts as weak.
        seeds: optional (M, S) candidate tensions [N] (NaN = none) the maximum-likelihood search
            also starts from.

    Every reading needs ``lean_ok`` or a finite ``T``.
    """
    m = L.shape[0]
    t = s / c
    Tf = np.isfinite(T)
    T0 = np.where(Tf, T, 0.0)
    col = (L[:, None], c[:, None], s[:, None], t[:, None], beta[:, None], lean_ok[:, None],
           T0[:, None])
    hcol = h[:, None]

    def parts(lean_on):
        """The log-likelihood and Gauss-Newton step with the lean used where ``lean_on``."""
        lcol = col[:5] + (lean_on[:, None], col[6])

        def ll_parts(u, t_on):
            return _loglik_vec(np.exp(u), *lcol, t_on[:, None], hcol, rg, G, vb, vt, vl, vT, mu)

        def gn_step(ub, t_on, grid=False):
            if grid:  # (M, K) points
                return _gn_step_vec(ub, *lcol[:6], T0[:, None], t_on[:, None], hcol, rg, G, vb,
                                    vt, vl, vT, mu)
            return _gn_step_vec(ub, L, c, s, t, beta, lean_on, T0, t_on, h, rg, G, vb, vt, vl,
                                vT, mu)
        return ll_parts, gn_step

    useeds = None
    if seeds is not None:
        with np.errstate(invalid="ignore", divide="ignore"):
            useeds = np.log(np.where(seeds > 0.0, seeds, np.nan))
    ll_parts, gn_step = parts(lean_ok)
    u, ll, gr, ub, lo, hi = _solve_vec(ll_parts, gn_step, L, rg, Tf, m, useeds)
    # consistency of the reel tension with the lean: at the joint maximum both residuals must be
    # small. Where they are not (a 4-sigma disagreement) one of them is wrong, and nothing tells
    # which: the reel's sensor, or the lean of a UAV that is not in the hover balance (it
    # manoeuvres, or wind pushes it). Each is solved alone, and the estimate is the even mixture
    # of the two (mean and covariance matched), flagged ``bad_tension``: wide where they differ,
    # never confidently wrong.
    both = Tf & lean_ok
    dropped = np.zeros(m, dtype=bool)
    if both.any():
        le_b, re_b, _ = ll_parts(ub[:, None], Tf)
        dropped = both & (-2.0 * (le_b[:, 0] + re_b[:, 0]) > CONSISTENT_CHI2)
    gu = _ml_partials(ub, L, c, s, t, lean_ok, Tf, h, rg, G, vb, vt, vl, vT, mu)
    joint = _summarize(u, ll, gr, ub, lo, hi, L, c, s, h, rg, G, vl, vt, weak_rel, dropped, True,
                       gu)
    if not dropped.any():
        return joint
    i = np.flatnonzero(dropped)
    sub = (L[i], c[i], s[i], beta[i])
    rest = (h[i], rg, G, vb, vt, vl, vT, mu, weak_rel)
    sd = None if seeds is None else seeds[i]
    lean_alone = h_posterior_vec(*sub, lean_ok[i], np.full(i.size, np.nan), *rest, seeds=sd)
    reel_alone = h_posterior_vec(*sub, np.zeros(i.size, dtype=bool), T[i], *rest, seeds=sd)
    return _mixture(joint, lean_alone, reel_alone, i)


def h_local_vec(L, c, s, beta, lean_ok, T, h, rg: float, G: float, vb: float, vt: float,
                vl: float, vT: float, mu: float, weak_rel: float, h_center, rel):
    """The posterior over H on a short grid around a first-order estimate, for the common case:
    one peak, a free tether, no disagreement between the tension figures.

    Same arguments and result as :func:`h_posterior_vec`, plus ``h_center`` (M,) the first-order
    fused tension [N] (the estimate stays its shape) and ``rel`` (M,) its relative sigma [-]; the
    grid spans ``h_center (1 +- LOCAL_SPAN rel)`` in log H (down to ``LOCAL_FLOOR h_center``). Returns ``(HPosterior, contained)``:
    ``contained`` is False where the grid does not hold the posterior (the likelihood at an end
    within ``LOCAL_EDGE_LOGLIK`` of the best, or a grid point on the floor); those need
    :func:`h_posterior_vec`."""
    m = L.shape[0]
    t = s / c
    Tf = np.isfinite(T)
    T0 = np.where(Tf, T, 0.0)
    uc = np.log(h_center)
    # +- LOCAL_SPAN sigma in H itself (the likelihood is about Gaussian in H, so in log H it
    # reaches further down than up), at most down to LOCAL_FLOOR of the estimate
    lo = uc + np.log(np.maximum(1.0 - LOCAL_SPAN * rel, LOCAL_FLOOR))
    hi = uc + np.log1p(LOCAL_SPAN * rel)
    u = _grid(lo, hi, N_LOCAL)
    le, re, gr = _loglik_vec(np.exp(u), L[:, None], c[:, None], s[:, None], t[:, None],
                             beta[:, None], lean_ok[:, None], T0[:, None], Tf[:, None],
                             h[:, None], rg, G, vb, vt, vl, vT, mu)
    ll = le + re
    best = ll.max(axis=1)
    contained = ((ll[:, 0] < best - LOCAL_EDGE_LOGLIK) & (ll[:, -1] < best - LOCAL_EDGE_LOGLIK)
                 & ~gr.any(axis=1))
    gu = _ml_partials(uc, L, c, s, t, lean_ok, Tf, h, rg, G, vb, vt, vl, vT, mu)
    post = _summarize(u, ll, gr, uc, lo, hi, L, c, s, h, rg, G, vl, vt, weak_rel,
                      np.zeros(m, dtype=bool), False, gu)
    return post, contained


def _summarize(u, ll, gr, ub, lo, hi, L, c, s, h, rg, G, vl, vt, weak_rel, dropped,
               mean_at_edge: bool, gu) -> HPosterior:
    """Estimate and covariance from the log-likelihood ``ll`` on the grid ``u`` (M, K) in log H
    (grounded mask ``gr``) and the chosen ``log H`` ``ub`` (M,): the shape at ``ub`` (or, with
    ``mean_at_edge``, the posterior mean where ``ub`` is the slack end of ``[lo, hi]``); the
    posterior's second moment about it (prior :func:`_log_prior`), the length/elevation terms at
    fixed H and their cross term with the shift of the maximum-likelihood H (``gu``:
    ``(du/dtheta, du/dL)``, :func:`_ml_partials`); a narrow posterior's also widened to hold its
    tails (:func:`_cover_tails`)."""
    # shapes on the window and at the estimate
    H = np.exp(u)
    Lk = np.broadcast_to(L[:, None], u.shape)
    xs, zs, jac = _shapes_vec(Lk, np.broadcast_to(c[:, None], u.shape),
                              np.broadcast_to(s[:, None], u.shape), Lk * rg / H,
                              np.broadcast_to(h[:, None], u.shape), gr)
    hb = np.exp(ub)
    kb = L * rg / hb
    xb, zb, w, q, g = free_xz_vec(L, c, s, kb)
    grb = (s > 0.0) & (dip_vec(L, c, s, kb, w, q) > h)
    # direct partials at fixed H: free (d/dL: c/q, w/q; d/dtheta: -z/q, L g/q), grounded (1, 0;
    # x_t, z_t)
    xl, zl, xt, zt = c / q, w / q, -zb / q, L * g / q
    # and along the shape curve, per unit log H: a dX/da, a dZ/da
    xu, zu = xb - L * c / q, zb - L * w / q
    if grb.any():
        i = np.flatnonzero(grb)
        ag = L[i] / kb[i]
        gx, gz, gxa, gza, gxt, gzt, _ = grounded_xz_vec(L[i], c[i], s[i], ag, h[i])
        xb, zb, xl, zl, xt, zt, xu, zu = (v.copy() for v in (xb, zb, xl, zl, xt, zt, xu, zu))
        xb[i], zb[i], xl[i], zl[i], xt[i], zt[i] = gx, gz, 1.0, 0.0, gxt, gzt
        xu[i], zu[i] = ag * gxa, ag * gza
    # posterior weights: likelihood x prior (the UAV anywhere in the room, H scale-free)
    lw = ll + _log_prior(u, jac, G)
    wgt = np.exp(lw - lw.max(axis=1, keepdims=True))
    wgt /= wgt.sum(axis=1, keepdims=True)
    um = (wgt * u).sum(axis=1)
    su = np.sqrt(np.maximum((wgt * (u - um[:, None]) ** 2).sum(axis=1), 0.0))
    narrow = su <= weak_rel
    # a maximum on the slack edge of the range is no peak but a plateau running out of it (both
    # figures only bound H from above): there the posterior mean is the estimate
    edge = (ub <= lo + 0.01 * (hi - lo)) & mean_at_edge
    if edge.any():
        xb = np.where(edge, (wgt * xs).sum(axis=1), xb)
        zb = np.where(edge, (wgt * zs).sum(axis=1), zb)
        hb = np.where(edge, (wgt * H).sum(axis=1), hb)
    dx = xs - xb[:, None]
    dz = zs - zb[:, None]
    axx = (wgt * dx * dx).sum(axis=1) + xl * xl * vl + xt * xt * vt
    axz = (wgt * dx * dz).sum(axis=1) + xl * zl * vl + xt * zt * vt
    azz = (wgt * dz * dz).sum(axis=1) + zl * zl * vl + zt * zt * vt
    # the same elevation (length) error moves the shape at fixed H and, through the lean's and
    # the reel's predictions, the maximum-likelihood H: the cross term of the two, as first
    # order has it (kept only where the sum stays positive definite)
    ut, ul = gu
    cxx = 2.0 * xu * (xt * ut * vt + xl * ul * vl)
    cxz = (xu * zt + zu * xt) * ut * vt + (xu * zl + zu * xl) * ul * vl
    czz = 2.0 * zu * (zt * ut * vt + zl * ul * vl)
    nx, nxz, nz = axx + cxx, axz + cxz, azz + czz
    pd = (nx > 0.0) & (nz > 0.0) & (nx * nz - nxz * nxz > 0.0)
    axx, axz, azz = (np.where(pd, a1, a0) for a1, a0 in ((nx, axx), (nxz, axz), (nz, azz)))
    if COVER_SIGMAS > 0.0 and narrow.any():
        i = np.flatnonzero(narrow)
        axx, axz, azz = axx.copy(), axz.copy(), azz.copy()
        axx[i], axz[i], azz[i] = _cover_tails(u[i], ll[i], ub[i], L[i], c[i], s[i], h[i], rg,
                                              xb[i], zb[i], axx[i], axz[i], azz[i], ut[i], vt)
    return HPosterior(hb, xb, zb, axx, axz, azz, grb, dropped, su > weak_rel)


def _log_prior(u, jac, G: float):
    """Log prior mass [-] of the grid cells ``u`` (M, K) in log H, given the Jacobian ``jac``
    (M, K) [m/rad] of each cell's position in the measured length and elevation
    (:func:`_shapes_vec`) and the UAV's weight ``G`` [N].

    Before the lean and the reel tension speak, the UAV is as likely anywhere in the room
    (uniform in its span and rise) and the horizontal tension has no scale (log-uniform) up to
    about the UAV's weight (``exp(-H / (PRIOR_SCALE G))``: a hovering UAV cannot hold a
    horizontal pull of many times its weight, and the taut plateau of the lean's likelihood,
    ``beta -> theta`` as ``H -> inf``, must carry no weight out to infinity). Given the measured
    length and elevation, the shape at each H is one position, so the prior of that H is the
    density of readings that position gives: ``|d(X, Z)/d(L, theta)|`` at fixed H. A prior flat
    in H piles its weight on the taut side instead: readings whose truth was slack sat far
    outside their covariance, while those of taut truths got too wide a one."""
    with np.errstate(divide="ignore"):
        return np.log(_cells(u)) + np.log(jac) - np.exp(u) / (PRIOR_SCALE * max(G, 1e-300))


def _mixture(joint: HPosterior, a: HPosterior, b: HPosterior, rows: np.ndarray) -> HPosterior:
    """``joint`` with the readings at indices ``rows`` replaced by the even mixture of ``a`` and
    ``b`` (results for those readings only): mean of the two estimates, covariance the mean of
    theirs plus the spread between them (``(x_a - x_b)(x_a - x_b)^T / 4``); grounded when either
    is, weak when either is."""
    out = {f: getattr(joint, f).copy() for f in HPosterior._fields}
    dx = a.x - b.x
    dz = a.z - b.z
    mix = {"h": 0.5 * (a.h + b.h), "x": 0.5 * (a.x + b.x), "z": 0.5 * (a.z + b.z),
           "axx": 0.5 * (a.axx + b.axx) + 0.25 * dx * dx,
           "axz": 0.5 * (a.axz + b.axz) + 0.25 * dx * dz,
           "azz": 0.5 * (a.azz + b.azz) + 0.25 * dz * dz,
           "grounded": a.grounded | b.grounded, "weak": a.weak | b.weak}
    for f, v in mix.items():
        out[f][rows] = v
    return HPosterior(**out)


def _tail_points(u, ll, ub, level):
    """Where the log-likelihood ``ll`` on the sorted grid ``u`` (M, K) first falls below the
    level ``level`` (M,) going down and going up from ``ub`` (M,) (linear interpolation between
    the grid points). Returns ``(u_lo, has_lo, u_hi, has_hi)``; ``has_*`` is False where the
    likelihood stays above the level to the grid's end on that side (a plateau)."""
    kk = u.shape[1]
    idx = np.arange(kk)[None, :]
    below = ll < level[:, None]
    rows = np.arange(u.shape[0])
    # low side: the last grid point below the level under ub
    jl = np.where(below & (u < ub[:, None]), idx, -1).max(axis=1)
    has_lo = jl >= 0
    j0 = np.maximum(jl, 0)
    j1 = np.minimum(j0 + 1, kk - 1)
    # high side: the first grid point below the level above ub
    jh = np.where(below & (u > ub[:, None]), idx, kk).min(axis=1)
    has_hi = jh < kk
    k1 = np.minimum(jh, kk - 1)
    k0 = np.maximum(k1 - 1, 0)

    def cross(a, b):
        la, lb = ll[rows, a], ll[rows, b]
        ua, ub_ = u[rows, a], u[rows, b]
        with np.errstate(invalid="ignore", divide="ignore"):
            f = np.clip((level - la) / (lb - la), 0.0, 1.0)
        f = np.where(np.isfinite(f), f, 0.0)
        return ua + f * (ub_ - ua)
    return cross(j0, j1), has_lo, cross(k1, k0), has_hi


def _cover_tails(u, ll, ub, L, c, s, h, rg, xb, zb, axx, axz, azz, ut, vt: float):
    """Widen the (X, Z) covariance [m^2] so that the shapes at the posterior's
    ``COVER_SIGMAS`` tails lie within ``COVER_SIGMAS`` of the estimate ``(xb, zb)`` [m].

    The tails: the shape at each end of the ``COVER_SIGMAS`` likelihood interval of H (where
    ``ll`` falls ``COVER_SIGMAS^2 / 2`` below its best), and ``RING_POINTS`` shapes around the
    ``COVER_SIGMAS`` ellipse of the elevation error ``d`` and log H jointly: at the angle
    ``phi``, the elevation ``theta + K sigma_theta cos(phi)``, which moves the
    maximum-likelihood log H by ``ut d`` (``ut`` = du/dtheta [1/rad], ``vt`` the elevation's
    variance [rad^2]), and log H a further ``sin(phi)`` of what is left of the interval's
    half-width ``w`` once that shift is taken out, ``sqrt(w^2 - K^2 ut^2 vt)``.

    For a shape linear in H and the elevation and a Gaussian likelihood these points lie on the
    ``COVER_SIGMAS`` ellipse of the posterior's second moment plus the elevation terms, and
    nothing changes. Where the shape bends or steepens toward one end (toward slack, the shape
    moves faster with H), the second moment about the estimate, dominated by the bulk, leaves
    that end outside: a truth out in H's tail (a 3-4 sigma sensor draw, or a lean and an
    elevation error that push H the same way) would sit 5-10 sigma off. Each offending point
    ``d`` (Mahalanobis ``m = d^T A^-1 d > K^2``) adds the smallest rank-one term along itself
    that brings it onto the ellipse, ``(1 / K^2 - 1 / m) d d^T`` (Sherman-Morrison). A side with
    no end (the likelihood levels off, a plateau the prior bounds) adds nothing."""
    kk = COVER_SIGMAS
    level = ll.max(axis=1) - 0.5 * kk * kk
    u_lo, has_lo, u_hi, has_hi = _tail_points(u, ll, ub, level)
    th = np.arctan2(s, c)
    points = [(u_lo, th, has_lo), (u_hi, th, has_hi)]
    if RING_POINTS > 0 and vt > 0.0:
        every = np.ones(u.shape[0], dtype=bool)
        shift = kk * math.sqrt(vt)
        for phi in 2.0 * math.pi * np.arange(RING_POINTS) / RING_POINTS:
            d = shift * math.cos(phi)
            sn = math.sin(phi)
            if abs(sn) < 1e-9:
                half, has = np.zeros_like(ub), every
            elif sn > 0.0:
                half, has = u_hi - ub, has_hi
            else:
                half, has = ub - u_lo, has_lo
            rest = np.sqrt(np.maximum(half * half - (kk * ut) ** 2 * vt, 0.0))
            points.append((ub + ut * d + sn * rest, th + d, has))
    for ue, the, has in points:
        i = np.flatnonzero(has & np.isfinite(ue))
        if i.size == 0:
            continue
        xe, ze, _ = tether_xz_vec(L[i], np.cos(the[i]), np.sin(the[i]),
                                  L[i] * rg / np.exp(ue[i]), h[i])
        axx, axz, azz = axx.copy(), axz.copy(), azz.copy()
        axx[i], axz[i], azz[i] = _widen_onto(xe - xb[i], ze - zb[i], axx[i], axz[i], azz[i],
                                             kk * kk)
    return axx, axz, azz


def _widen_onto(dx, dz, a, b, d, k2: float):
    """The 2x2 covariance ``(a, b, d)`` = (xx, xz, zz) [m^2] plus the smallest rank-one term
    along the offset ``(dx, dz)`` [m] that puts it at Mahalanobis distance ``sqrt(k2)`` at most
    (unchanged where it already is, or where the offset is not finite)."""
    det = a * d - b * b
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        m = (d * dx * dx - 2.0 * b * dx * dz + a * dz * dz) / det
        add = np.where((det > 0.0) & np.isfinite(m) & (m > k2), 1.0 / k2 - 1.0 / m, 0.0)
    dx = np.where(add > 0.0, dx, 0.0)
    dz = np.where(add > 0.0, dz, 0.0)
    return a + add * dx * dx, b + add * dx * dz, d + add * dz * dz


def _cells(u):
    """Trapezoid cell widths of the sorted grid points ``u`` (M, K) [-]."""
    pad = np.concatenate([u[:, :1], u, u[:, -1:]], axis=1)
    return 0.5 * (pad[:, 2:] - pad[:, :-2])


def _shapes_vec(L, c, s, k, h, grounded):
    """Span and rise [m] of the free or touchdown shape on a (M, K) grid (``grounded`` known),
    and the Jacobian ``|d(X, Z)/d(L, theta)|`` [m/rad] of each at fixed H: ``|c L g + z w| / q^2``
    for a free tether (``d/dL = (c/q, w/q)``, ``d/dtheta = (-z/q, L g/q)``), ``dZ/dtheta =
    a sin(theta) / cos(theta)^2`` for one lying on the floor (``dX/dL = 1``, ``dZ/dL = 0``)."""
    x, z, w, q, g = free_xz_vec(L, c, s, k)
    jac = np.abs(c * L * g + z * w) / (q * q)
    if grounded.any():
        x, z, jac = x.copy(), z.copy(), jac.copy()
        ag = L[grounded] / k[grounded]
        cg, sg = c[grounded], s[grounded]
        x[grounded], z[grounded] = grounded_xz_vec(L[grounded], cg, sg, ag, h[grounded])[:2]
        jac[grounded] = ag * sg / (cg * cg)
    return x, z, jac


def _gn_step_vec(u, L, c, s, t, beta, lean_ok, T, T_on, h, rg, G, vb, vt, vl, vT, mu):
    """Gauss-Newton step in u = log H on the lean and reel residuals, and the cost (sum of
    squared residuals) at ``u``."""
    H = np.exp(u)
    grounded, bpred, r2, vbe = _lean_model_vec(H, L, c, s, t, h, rg, G, vb, vt)
    sb = np.sqrt(vbe)
    r_b = np.where(lean_ok, (beta - bpred) / sb, 0.0)
    j_b = np.where(lean_ok, (G * H / r2) / sb, 0.0)  # d r_b/du; d beta/dH = -G / r2
    Tp, dTdH = reel_tension_model_vec(H, L, c, s, rg, h, grounded)
    sT = math.sqrt(vT) if vT > 0.0 else 1e-12
    r_t = np.where(T_on, (T - Tp) / sT, 0.0)
    j_t = np.where(T_on, -H * dTdH / sT, 0.0)
    num = j_b * r_b + j_t * r_t
    den = j_b * j_b + j_t * j_t
    with np.errstate(invalid="ignore", divide="ignore"):
        du = np.where(den > 0.0, -num / np.where(den > 0.0, den, 1.0), 0.0)
    return np.nan_to_num(du), r_b * r_b + r_t * r_t, den


def _gauss_newton_vec(gn_step, u0, lo, hi, T_on, max_step):
    """Maximum-likelihood ``log H`` from ``u0`` inside ``[lo, hi]``: Gauss-Newton steps of at
    most ``max_step``, each kept only where it lowers the cost (else the trust radius shrinks).
    Returns ``(u, cost, curvature)``, the curvature being the Gauss-Newton Hessian half
    ``sum J^2`` [-] (``1 / sqrt`` of it is the peak's width in log H)."""
    u = u0.copy()
    radius = np.broadcast_to(max_step, u.shape).copy()
    du, cost, den = gn_step(u, T_on)
    active = np.ones(u.shape, dtype=bool)
    for _ in range(GN_ITERATIONS):
        cand = np.clip(u + np.clip(du, -radius, radius), lo, hi)
        du_c, cost_c, den_c = gn_step(cand, T_on)
        better = active & (cost_c < cost)
        # a step that gains next to nothing ends the search (a minimum with residual left,
        # where Gauss-Newton creeps)
        stalled = better & (cost - cost_c <= 1e-12 * (1.0 + cost))
        moved = np.abs(cand - u)
        u = np.where(better, cand, u)
        cost = np.where(better, cost_c, cost)
        den = np.where(better, den_c, den)
        # trust radius: doubles after a good step, halves to the step taken when the next step
        # turns back (a zig-zag about the minimum), shrinks fourfold after a bad one
        flip = better & (du_c * du < 0.0)
        grown = np.where(flip, 0.5 * moved, 2.0 * radius)
        radius = np.where(~active, radius,
                          np.where(better, grown, 0.25 * np.minimum(radius, np.abs(du))))
        # an element stops for good once its step, its proposed step or its trust radius is
        # below tolerance, so a reading's answer does not depend on the others in its batch
        active &= np.where(better, moved > GN_TOL, radius > GN_TOL) & (np.abs(du) > GN_TOL)
        active &= ~stalled
        du = np.where(better, du_c, du)
        if not active.any():
            break
    return u, cost, den
