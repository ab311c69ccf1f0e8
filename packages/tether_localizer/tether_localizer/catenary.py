"""``catenary``: general catenary through the reel point (this project's estimator).

Geometry (``EQUATIONS.md``, last section). With the tether a catenary of parameter
``a = H / (rho g)`` [m] (``H`` the horizontal tension [N]) through the reel point, arc length ``L``
between reel and UAV, tangent slope ``u1 = tan(theta)`` at the UAV and ``u0 = u1 - L / a`` at the
reel, the UAV sits at horizontal span ``X`` and rise ``Z``:

    X = a (asinh u1 - asinh u0),    Z = a (sqrt(1 + u1^2) - sqrt(1 + u0^2))

and at ``(X cos phi, X sin phi, Z)`` in the reel frame. Both differences cancel catastrophically
for a taut tether (``a -> inf``); they are evaluated instead, with ``c = cos theta``,
``s = sin theta``, ``k = L / a``, ``w = s - k c`` (``= c u0``), ``q = sqrt(c^2 + w^2)``, as

    Z = L (s + w) / (1 + q)
    X = L G asinhc(k G),   asinhc(x) = asinh(x) / x,
    G = c (s + w) / (s q + w)          when s and w have the same sign,
    G = (s q - w) / (k c^2)             when s >= 0 > w (vertex between reel and UAV),

(from ``asinh u1 - asinh u0 = asinh(u1 sqrt(1+u0^2) - u0 sqrt(1+u1^2))``, rationalised so every
sum has terms of one sign). These are exact for any ``a`` and tend to ``(L c, L s)`` smoothly.

The tension figure ``H`` comes from the lean angle (``H1 = G cos(beta) cos(theta) / sin(beta -
theta)``, the paper's force balance), from a reel tension ``T_r`` (``T_r = H sqrt(1 + u0^2)`` is a
quadratic in ``H``: ``H = c (s W +- sqrt(T_r^2 - c^2 W^2))`` with ``W = rho g L`` the tether
weight; the ``+`` root is the taut one, the ``-`` root exists only when ``T_r < W`` and is chosen
when it is closer to ``H1``), or both, fused with inverse-variance weights from the first-order
variances of ``H1`` and ``H2`` (the correlation through ``theta`` is ignored in the weights, not
in the covariance). The covariance of the position is the first-order propagation of length,
elevation, azimuth, lean and tension noise through the whole chain, by analytic Jacobians.

The lean is taken in the tether's vertical plane (:func:`~tether_localizer._common.lean_plane_vec`):
a sideways tilt balances no tether and must not read as tension.

First order is kept only where the shape is close to linear in H over +-``NL_SIGMAS`` sigma_H.
Where it is not (a weak tension), where the reel tension fits two catenaries or disagrees with the
lean, and where the tether would dip below a given floor (``floor_depth``: the touchdown shape of
:mod:`tether_localizer.shape`), the estimate and covariance come from the posterior over H
(:mod:`tether_localizer.posterior`): a local grid for a single weak peak on a free tether, the full
search otherwise.

A reel tension too weak for any free catenary of the length (at or below zero included, down to
``RESCUE_SIGMAS`` of its noise: a slack tether) says the tension is small, and over a known floor
that the tether lies on it; the closed form has no root for it, so the posterior decides. Where the
lean and the reel tension disagree, the posterior reports both (their even mixture, ``bad_tension``).

When no tension figure is usable (bad quaternion and no reel tension, singular or negative
force balance, slack, vertical tether, a broken reel reading) the estimate falls back to
``straight`` with an extra isotropic variance ``(fallback_rel * L)^2`` and the
``fallback_straight`` flag.
"""

from __future__ import annotations

import math

import numpy as np

from tether_localizer import _common as cm
from tether_localizer.params import LocalizerParams, SensorNoise
from tether_localizer.posterior import h_local_vec, h_posterior_vec
from tether_localizer.shape import dip_scalar, dip_vec, free_xz_scalar, free_xz_vec
from tether_localizer.straight import straight_core_scalar, straight_core_vec


#: first order is checked for nonlinearity only where sigma_H / H exceeds this [-]
NL_REL_MIN = 0.003
#: ... by comparing the shape at H exp(+-NL_SIGMAS sigma_H / H) with its linear prediction [-]
NL_SIGMAS = 4.0
#: ... a departure of more than this Mahalanobis distance squared (first-order (X, Z)
#: covariance) sends the reading to the posterior [-]
NL_NEES = 0.5
#: below this length [m] or ``k = L / a`` [-] the shape is straight to rounding: first order only
MIN_SHAPED_LENGTH_M = 1e-6
MIN_SHAPED_K = 1e-200
#: a weak reading goes to the local grid (rather than the full search) up to this sigma_H / H [-]
LOCAL_REL_MAX = 0.5
#: a lean more than this many sigmas beyond level or below the tether angle is no hover balance
LEAN_SIGMAS = 1.0
#: lean and reel tensions disagreeing by more than this chi-square go to the posterior [-]
DISAGREE_CHI2 = 16.0
#: a reel tension down to this many of its sigmas below zero still speaks for a slack tether [-]
RESCUE_SIGMAS = 3.0


def _nonlinear_scalar(L, c, s, k, rel, x0, z0, x_a, z_a, a, axx, axz, azz) -> bool:
    """Scalar :func:`_nonlinear_vec`."""
    det = axx * azz - axz * axz
    for sign in (1.0, -1.0):
        f = math.exp(min(sign * NL_SIGMAS * rel, 700.0))
        xk, zk = free_xz_scalar(L, c, s, min(k / f, cm.K_MAX))[:2]
        da = a * (f - 1.0)
        ex = xk - x0 - x_a * da
        ez = zk - z0 - z_a * da
        num = azz * ex * ex - 2.0 * axz * ex * ez + axx * ez * ez
        if not (det > 0.0 and math.isfinite(num) and num <= NL_NEES * det):
            return True
    return False


def _nonlinear_vec(L, c, s, k, rel, x0, z0, x_a, z_a, a, axx, axz, azz):
    """True where the free shape departs from its first-order prediction in H by more than
    ``NL_NEES`` (Mahalanobis, first-order (X, Z) covariance) at ``H exp(+-NL_SIGMAS rel)``.

    ``rel`` = sigma_H / H [-], ``x0, z0`` the estimate [m], ``x_a, z_a`` = dX/da, dZ/da [-],
    ``a`` the catenary parameter [m], ``axx, axz, azz`` [m^2]."""
    det = axx * azz - axz * axz
    worst = np.zeros_like(rel)
    for sign in (1.0, -1.0):
        f = np.exp(np.minimum(sign * NL_SIGMAS * rel, 700.0))
        xk, zk = free_xz_vec(L, c, s, np.minimum(k / f, cm.K_MAX))[:2]
        da = a * (f - 1.0)
        ex = xk - x0 - x_a * da
        ez = zk - z0 - z_a * da
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            m = (azz * ex * ex - 2.0 * axz * ex * ez + axx * ez * ez) / det
        worst = np.maximum(worst, np.where(np.isfinite(m), m, np.inf))
    return worst > NL_NEES


#: the free catenary's span and rise (kept under their old names for callers)
catenary_xz_vec = free_xz_vec
catenary_xz_scalar = free_xz_scalar


def _reel_tension_vec(T, L, c, s, rg, sign_pick_h1, m1):
    """Horizontal tension from the reel tension: ``H2``, partials wrt (T, L, theta), mask, bits."""
    measured = ~np.isnan(T)
    W = rg * L
    cw = c * W
    with np.errstate(invalid="ignore", over="ignore"):
        r2 = T * T - cw * cw
        ok = measured & np.isfinite(T) & (T > 0.0) & (r2 > 0.0)
        r = np.sqrt(np.where(ok, r2, 1.0))
        sw = s * W
        hp = c * (sw + r)
        hm = c * (sw - r)
        ok &= hp > 0.0
        both = ok & (hm > 0.0)
        pick_minus = both & m1 & (np.abs(hm - sign_pick_h1) < np.abs(hp - sign_pick_h1))
        ambiguous = both & ~m1
        sg = np.where(pick_minus, -1.0, 1.0)
        h = np.where(pick_minus, hm, hp)
        Ts = np.where(ok, T, 1.0)
        h_T = sg * c * Ts / r
        h_L = rg * c * (s - sg * c * cw / r)
        h_t = W * (c * c - s * s) + sg * s * (c * cw * W / r - r)
    st = cm.flag(measured & ~ok, cm.BAD_TENSION) | cm.flag(ambiguous, cm.TENSION_AMBIGUOUS)
    return h, h_T, h_L, h_t, ok, st, both


def catenary_vec(length, elevation, azimuth, quat, tension, params: LocalizerParams,
                 noise: SensorNoise, floor_depth=None):
    """Vectorized general catenary: ``(position (N,3) [m], covariance (N,3,3) [m^2], status)``.

    ``quat`` is (N, 4) (x, y, z, w) or None; ``tension`` is (N,) reel tension [N] with NaN for
    "not measured", or None; ``floor_depth`` is (N,) depth of the floor below the reel [m]
    (``-floor_z``; inf = no floor) or None.
    """
    status, bad, L, th, ph = cm.check_vec(length, elevation, azimuth)
    n = L.shape[0]
    c, s = np.cos(th), np.sin(th)
    cph, sph = np.cos(ph), np.sin(ph)
    vertical = c < cm.VERTICAL_COS
    rg = params.weight_per_length
    vl = noise.length_m ** 2
    vt = noise.elevation_rad ** 2
    vb = noise.lean_rad ** 2
    vT = noise.tension_n ** 2

    # tension figure 1: lean angle
    if quat is None:
        quat = np.full((n, 4), np.nan)
    beta, qok = cm.lean_plane_vec(quat, cph, sph)
    h1, h1_b, h1_t, m1, st1 = cm.lean_tension_vec(beta, c, s, qok, vertical, th, params.uav_weight_n)
    h1 = np.where(m1, h1, 0.0)
    h1_b = np.where(m1, h1_b, 0.0)
    h1_t = np.where(m1, h1_t, 0.0)
    v1 = h1_b * h1_b * vb + h1_t * h1_t * vt
    st = st1 | cm.flag(vertical, cm.VERTICAL_TETHER)

    # tension figure 2: reel tension
    if tension is not None:
        h2, h2_T, h2_L, h2_t, m2, st2, two_roots = _reel_tension_vec(tension, L, c, s, rg, h1, m1)
        m2 &= ~vertical
        with np.errstate(invalid="ignore", over="ignore"):
            v2 = h2_T * h2_T * vT + h2_t * h2_t * vt + h2_L * h2_L * vl
        fin = np.isfinite(v2) & np.isfinite(h2)
        st2 |= cm.flag(m2 & ~fin, cm.BAD_TENSION)
        m2 &= fin
        st |= st2
        h2 = np.where(m2, h2, 0.0)
        h2_T = np.where(m2, h2_T, 0.0)
        h2_L = np.where(m2, h2_L, 0.0)
        h2_t = np.where(m2, h2_t, 0.0)
        v2 = np.where(m2, v2, 0.0)
        both = m1 & m2
        vs = v1 + v2
        two_roots &= m2
        with np.errstate(invalid="ignore"):
            disagree = both & ((h1 - h2) ** 2 > DISAGREE_CHI2 * vs)
        w1 = np.where(both, np.where(vs > 0.0, v2 / np.where(vs > 0.0, vs, 1.0), 0.5),
                      m1.astype(float))
        w2 = np.where(m2, 1.0 - w1, 0.0)
        h = w1 * h1 + w2 * h2
        h_L = w2 * h2_L
        h_t = w1 * h1_t + w2 * h2_t
        h_b = w1 * h1_b
        h_T = w2 * h2_T
        usable = m1 | m2
    else:
        h, h_t, h_b = h1, h1_t, h1_b
        h_L = h_T = None
        usable = m1
    usable &= ~bad
    hs = np.where(usable, h, 1.0)
    k = L * rg / hs
    slack = usable & ~(k <= cm.K_MAX)
    st |= cm.flag(slack, cm.SLACK_TETHER)
    usable &= ~slack
    # a reel tension measured but of no use in closed form (too weak for any free catenary of this
    # length, or at or below zero within RESCUE_SIGMAS of its noise: a slack tether) still says
    # the tension is small, and over a known floor that the tether lies on it: the posterior,
    # which models both, decides whatever the lean says (it may be singular, or a noisy taut
    # figure). A reading far below zero is a broken sensor and stays ``bad_tension``.
    rescue = np.zeros(n, dtype=bool)
    if tension is not None and math.isfinite(noise.weak_tension_rel):
        with np.errstate(invalid="ignore"):
            rescue = (~bad & ~vertical & (L > MIN_SHAPED_LENGTH_M) & ~m2
                      & (tension < c * rg * L) & (tension > -RESCUE_SIGMAS * noise.tension_n))
    fallback = ~bad & ~usable & ~rescue
    st |= cm.flag(fallback, cm.FALLBACK_STRAIGHT)
    status |= st * ~bad

    k = np.where(usable, k, 0.0)
    cs = np.where(usable | rescue, c, 1.0)
    x_h, z, w, q, g = catenary_xz_vec(L, cs, s, k)
    a = hs / rg
    inv_q = 1.0 / q
    x_a = (x_h - L * cs * inv_q) / a
    z_a = (z - L * w * inv_q) / a
    dx_t = -z * inv_q + x_a * (h_t / rg)
    dz_t = L * g * inv_q + z_a * (h_t / rg)
    dx_b = x_a * (h_b / rg)
    dz_b = z_a * (h_b / rg)
    if h_L is not None:
        dx_l = cs * inv_q + x_a * (h_L / rg)
        dz_l = w * inv_q + z_a * (h_L / rg)
        dx_T = x_a * (h_T / rg)
        dz_T = z_a * (h_T / rg)
        axx = dx_l * dx_l * vl + dx_t * dx_t * vt + dx_b * dx_b * vb + dx_T * dx_T * vT
        azz = dz_l * dz_l * vl + dz_t * dz_t * vt + dz_b * dz_b * vb + dz_T * dz_T * vT
        axz = dx_l * dz_l * vl + dx_t * dz_t * vt + dx_b * dz_b * vb + dx_T * dz_T * vT
    else:
        dx_l = cs * inv_q + x_a * 0.0
        dz_l = w * inv_q
        axx = dx_l * dx_l * vl + dx_t * dx_t * vt + dx_b * dx_b * vb
        azz = dz_l * dz_l * vl + dz_t * dz_t * vt + dz_b * dz_b * vb
        axz = dx_l * dz_l * vl + dx_t * dz_t * vt + dx_b * dz_b * vb
    # weak tension (first order in H invalid) or a tether on the floor: the posterior over H
    vh = h_t * h_t * vt + h_b * h_b * vb
    if h_L is not None:
        vh = vh + h_L * h_L * vl + h_T * h_T * vT
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = np.sqrt(vh) / hs
    # first order holds where the shape is close to linear in H over +-NL_SIGMAS sigma_H; the
    # rest (and both-root or disagreeing reel tensions) go to the posterior
    # (a tether of micrometres, or k so small the shape is straight to rounding, never needs it)
    shaped = usable & (L > MIN_SHAPED_LENGTH_M) & (k > MIN_SHAPED_K)
    post = shaped & (rel > NL_REL_MIN) & math.isfinite(noise.weak_tension_rel)
    if post.any():
        i = np.flatnonzero(post)
        post[i] = _nonlinear_vec(L[i], cs[i], s[i], k[i], rel[i], x_h[i], z[i], x_a[i], z_a[i],
                                 hs[i] / rg, axx[i], axz[i], azz[i])
    # the hard cases need the full search over H; a single weak peak on a free tether only the
    # local grid around the first-order estimate
    hard = np.zeros(n, dtype=bool)
    if tension is not None and math.isfinite(noise.weak_tension_rel):
        hard |= shaped & (two_roots | disagree)
    if floor_depth is not None:
        # on the floor by the fused tension, or by the lean's alone (the fused one may hold a
        # reel-tension root of the free model, which does not hold on the floor)
        hf = np.asarray(floor_depth, dtype=float)
        with np.errstate(invalid="ignore"):
            down = dip_vec(L, cs, s, k, w, q) > hf
            k1 = L * rg / np.where(m1, h1, 1.0)
            x1, z1, w1_, q1, _ = free_xz_vec(L, cs, s, k1)
            down |= m1 & (dip_vec(L, cs, s, k1, w1_, q1) > hf)
        hard |= shaped & (s > 0.0) & down
    hard |= post & ~(rel <= LOCAL_REL_MAX)
    hard |= rescue
    # readings whose estimate and covariance come from the posterior over H (not first order)
    summarized = np.zeros(n, dtype=bool)
    if post.any() or hard.any():
        x_h, z, axx, axz, azz = (v.copy() for v in (x_h, z, axx, axz, azz))
        # the lean speaks for H only where a hovering UAV can lean so: between the tether angle
        # and level, give or take LEAN_SIGMAS of noise; beyond (leaning toward the reel, or below
        # the tether) the UAV is not in the hover balance (it accelerates, or wind pushes it)
        slack_lean = LEAN_SIGMAS * noise.lean_rad
        lean_on = qok & ~vertical & (beta <= cm.HALF_PI + slack_lean) & (beta >= th - slack_lean)
        T_all = np.full(n, np.nan) if tension is None else np.where(np.isfinite(tension),
                                                                     tension, np.nan)
        h_all = np.full(n, np.inf) if floor_depth is None else hf
        extra = (rg, params.uav_weight_n, vb, vt, vl, vT, params.floor_friction,
                 noise.weak_tension_rel)
        local = post & ~hard
        if local.any():
            i = np.flatnonzero(local)
            r, contained = h_local_vec(L[i], cs[i], s[i], beta[i], lean_on[i], T_all[i],
                                       h_all[i], *extra, hs[i], rel[i])
            j = i[contained]
            x_h[j], z[j], axx[j], axz[j], azz[j] = (v[contained] for v in
                                                    (r.x, r.z, r.axx, r.axz, r.azz))
            summarized[j] = True
            status[j] |= cm.flag(r.weak[contained] | (rel[j] > noise.weak_tension_rel),
                                 cm.WEAK_TENSION)
            hard[i[~contained]] = True
    if hard.any():
        i = np.flatnonzero(hard)
        T_i = T_all[i]
        # seeds: the lean's tension and both roots of the free reel-tension quadratic
        Li, ci, si = L[i], cs[i], s[i]
        with np.errstate(invalid="ignore"):
            root = np.sqrt(T_i * T_i - (ci * rg * Li) ** 2)
        seeds = np.stack([np.where(m1[i], h1[i], np.nan), ci * (si * rg * Li + root),
                          ci * (si * rg * Li - root), hs[i],
                          np.where(T_i - rg * h_all[i] > 0.0, T_i - rg * h_all[i], np.nan)],
                         axis=1)
        r = h_posterior_vec(Li, ci, si, beta[i], lean_on[i], T_i, h_all[i], *extra, seeds)
        x_h[i], z[i], axx[i], axz[i], azz[i] = r.x, r.z, r.axx, r.axz, r.azz
        summarized[i] = True
        # the posterior judges the reel tension itself (a tether on the floor pulls less than any
        # free catenary allows, so the free model's bad_tension does not apply; both roots of an
        # ambiguous one are in it, and the flag stays to say so)
        st_i = status[i] & ~cm.flag(np.isfinite(T_i), cm.BAD_TENSION)
        weak = r.weak | (rel[i] > noise.weak_tension_rel)
        st_i |= cm.flag(weak, cm.WEAK_TENSION) | cm.flag(r.grounded, cm.GROUNDED)
        st_i |= cm.flag(r.tension_dropped, cm.BAD_TENSION)
        status[i] = st_i
    pos = np.empty((n, 3))
    pos[:, 0] = x_h * cph
    pos[:, 1] = x_h * sph
    pos[:, 2] = z
    cov = cm.assemble_cov_vec(x_h, cph, sph, axx, axz, azz, cm.azimuth_var(noise.azimuth_rad, c),
                              x_sq=x_h * x_h + np.where(summarized, axx, 0.0))

    if fallback.any():
        idx = np.flatnonzero(fallback)
        fp, fc = straight_core_vec(L[idx], c[idx], s[idx], cph[idx], sph[idx], noise)
        extra = (noise.fallback_rel * L[idx]) ** 2
        fc[:, 0, 0] += extra
        fc[:, 1, 1] += extra
        fc[:, 2, 2] += extra
        pos[idx] = fp
        cov[idx] = fc
    if bad.any():
        pos[bad] = np.nan
        cov[bad] = np.nan
    return pos, cov, status


def catenary_scalar(length, elevation, azimuth, quat, tension, params: LocalizerParams,
                    noise: SensorNoise, floor_depth: float | None = None):
    """One reading with :mod:`math` (same formulas as :func:`catenary_vec`):
    ``(pos tuple, cov nested list | None, status)``. ``quat`` a 4-sequence or None, ``tension``
    a float (NaN = not measured) or None, ``floor_depth`` the floor's depth below the reel [m]
    (inf or None = no floor).

    The first-order path is pure :mod:`math`; a reading that needs the posterior over H (weak or
    disagreeing tension figures, a tether on the floor) is handed to :func:`catenary_vec`."""
    st = cm.check_scalar(length, elevation, azimuth)
    if st:
        return cm.NAN3, None, st
    L = length
    c, s = math.cos(elevation), math.sin(elevation)
    cph, sph = math.cos(azimuth), math.sin(azimuth)
    rg = params.weight_per_length
    vl = noise.length_m ** 2
    vt = noise.elevation_rad ** 2
    vb = noise.lean_rad ** 2
    vertical = c < cm.VERTICAL_COS
    if vertical:
        st |= cm.VERTICAL_TETHER

    m1 = False
    h1 = h1_b = h1_t = v1 = 0.0
    if quat is None:
        st |= cm.BAD_QUATERNION
    else:
        beta, qok = cm.lean_plane_scalar(quat[0], quat[1], quat[2], quat[3], cph, sph)
        if not qok:
            st |= cm.BAD_QUATERNION
        elif not vertical:
            hh, hb, ht, st1 = cm.lean_tension_scalar(beta, c, s, elevation, params.uav_weight_n)
            if st1:
                st |= st1
            else:
                m1 = True
                h1, h1_b, h1_t = hh, hb, ht
                v1 = h1_b * h1_b * vb + h1_t * h1_t * vt

    m2 = False
    two_roots = False
    h2 = h2_T = h2_L = h2_t = v2 = 0.0
    if tension is not None and not math.isnan(tension):
        T = tension
        W = rg * L
        cw = c * W
        r2 = T * T - cw * cw if math.isfinite(T) else math.nan
        ok = math.isfinite(T) and T > 0.0 and r2 > 0.0
        if ok:
            r = math.sqrt(r2)
            sw = s * W
            hp = c * (sw + r)
            hm = c * (sw - r)
            ok = hp > 0.0
        if not ok:
            st |= cm.BAD_TENSION
        else:
            sg = 1.0
            hh = hp
            two_roots = hm > 0.0
            if hm > 0.0:
                if m1:
                    if abs(hm - h1) < abs(hp - h1):
                        sg, hh = -1.0, hm
                else:
                    st |= cm.TENSION_AMBIGUOUS
            if not vertical:
                d_T = sg * c * T / r
                d_L = rg * c * (s - sg * c * cw / r)
                d_t = W * (c * c - s * s) + sg * s * (c * cw * W / r - r)
                v2 = d_T * d_T * noise.tension_n ** 2 + d_t * d_t * vt + d_L * d_L * vl
                if math.isfinite(v2) and math.isfinite(hh):
                    m2 = True
                    h2, h2_T, h2_L, h2_t = hh, d_T, d_L, d_t
                else:
                    st |= cm.BAD_TENSION

    if m1 and m2:
        vs = v1 + v2
        w1 = v2 / vs if vs > 0.0 else 0.5
        w2 = 1.0 - w1
    elif m1:
        w1, w2 = 1.0, 0.0
    elif m2:
        w1, w2 = 0.0, 1.0
    else:
        w1 = w2 = 0.0
    if (not m2 and tension is not None and -RESCUE_SIGMAS * noise.tension_n < tension < c * rg * L
            and not vertical
            and L > MIN_SHAPED_LENGTH_M and math.isfinite(noise.weak_tension_rel)):
        # a reel tension too weak for a free catenary (or slack): the posterior decides
        return _via_vec(length, elevation, azimuth, quat, tension, params, noise, floor_depth)
    usable = m1 or m2
    if usable:
        h = w1 * h1 + w2 * h2
        k = L * rg / h
        if not k <= cm.K_MAX:
            st |= cm.SLACK_TETHER
            usable = False
    if not usable:
        st |= cm.FALLBACK_STRAIGHT
        pos, cov = straight_core_scalar(L, c, s, cph, sph, noise)
        extra = (noise.fallback_rel * L) ** 2
        cov[0][0] += extra
        cov[1][1] += extra
        cov[2][2] += extra
        return pos, cov, st

    h_t = w1 * h1_t + w2 * h2_t
    h_b = w1 * h1_b
    h_L = w2 * h2_L
    h_T = w2 * h2_T
    x_h, z, w, q, g = catenary_xz_scalar(L, c, s, k)
    a = h / rg
    inv_q = 1.0 / q
    x_a = (x_h - L * c * inv_q) / a
    z_a = (z - L * w * inv_q) / a
    dx_t = -z * inv_q + x_a * (h_t / rg)
    dz_t = L * g * inv_q + z_a * (h_t / rg)
    dx_b = x_a * (h_b / rg)
    dz_b = z_a * (h_b / rg)
    dx_l = c * inv_q + x_a * (h_L / rg)
    dz_l = w * inv_q + z_a * (h_L / rg)
    dx_T = x_a * (h_T / rg)
    dz_T = z_a * (h_T / rg)
    vT = noise.tension_n ** 2
    axx = dx_l * dx_l * vl + dx_t * dx_t * vt + dx_b * dx_b * vb + dx_T * dx_T * vT
    azz = dz_l * dz_l * vl + dz_t * dz_t * vt + dz_b * dz_b * vb + dz_T * dz_T * vT
    axz = dx_l * dz_l * vl + dx_t * dz_t * vt + dx_b * dz_b * vb + dx_T * dz_T * vT
    vh = h_t * h_t * vt + h_b * h_b * vb + h_L * h_L * vl + h_T * h_T * vT
    rel = math.sqrt(vh) / h
    weak_on = (math.isfinite(noise.weak_tension_rel) and L > MIN_SHAPED_LENGTH_M
               and k > MIN_SHAPED_K)
    post = weak_on and rel > NL_REL_MIN and _nonlinear_scalar(L, c, s, k, rel, x_h, z, x_a, z_a, a, axx, axz,
                                                  azz)
    if weak_on and m2 and (two_roots or (m1 and (h1 - h2) ** 2 > DISAGREE_CHI2 * (v1 + v2))):
        post = True
    if (not post and floor_depth is not None and s > 0.0 and L > MIN_SHAPED_LENGTH_M
            and k > MIN_SHAPED_K):
        post = dip_scalar(L, c, s, k, w, q) > floor_depth
        if not post and m1:
            k1 = L * rg / h1
            _, _, w1_, q1, _ = free_xz_scalar(L, c, s, k1)
            post = dip_scalar(L, c, s, k1, w1_, q1) > floor_depth
    if post:
        return _via_vec(length, elevation, azimuth, quat, tension, params, noise, floor_depth)
    cov = cm.assemble_cov_scalar(x_h, cph, sph, axx, axz, azz, cm.azimuth_var(noise.azimuth_rad, c))
    return (x_h * cph, x_h * sph, z), cov, st


def _via_vec(length, elevation, azimuth, quat, tension, params: LocalizerParams,
             noise: SensorNoise, floor_depth: float | None):
    """One reading through :func:`catenary_vec` (the posterior over H), in the scalar result
    form ``(pos tuple, cov nested list, status)``."""
    fd = None if floor_depth is None else np.array([floor_depth])
    with np.errstate(all="ignore"):
        p_, c_, s_ = catenary_vec(np.array([length]), np.array([elevation]),
                                  np.array([azimuth]),
                                  None if quat is None else np.array([quat], dtype=float),
                                  None if tension is None else np.array([tension]), params,
                                  noise, fd)
    return tuple(p_[0].tolist()), c_[0].tolist(), int(s_[0])
