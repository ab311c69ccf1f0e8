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

When no tension figure is usable (bad quaternion and no reel tension, singular or negative
force balance, slack, vertical tether) the estimate falls back to ``straight`` with an extra
isotropic variance ``(fallback_rel * L)^2`` and the ``fallback_straight`` flag.
"""

from __future__ import annotations

import math

import numpy as np

from tether_localizer import _common as cm
from tether_localizer.params import LocalizerParams, SensorNoise
from tether_localizer.straight import straight_core_scalar, straight_core_vec


def catenary_xz_vec(L, c, s, k):
    """Span ``X`` and rise ``Z`` [m] of the catenary, with the auxiliaries ``w``, ``q``, ``G``.

    ``L`` length [m], ``c``/``s`` cosine/sine of the UAV-end elevation (c > 0), ``k = L / a``.
    """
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


def catenary_xz_scalar(L, c, s, k):
    """Scalar :func:`catenary_xz_vec`."""
    w = s - k * c
    q = math.sqrt(c * c + w * w)
    z = L * (s + w) / (1.0 + q)
    if w < 0.0 and s >= 0.0:
        g = (s * q - w) / (k * c * c)
    else:
        den = s * q + w
        g = c * (s + w) / den if den != 0.0 else c
    return L * g * cm.asinhc_scalar(k * g), z, w, q, g


def _weak_spread_vec(L, c, s, k, rel, vh, x0, z0, x_h_dh, z_h_dh):
    """Covariance [m^2] of (X, Z) to ADD for a weakly known horizontal tension: the positive
    semidefinite part of (sigma-point second moment about the estimate) minus (the first-order
    H term ``vh j j^T`` already in the covariance).

    Sigma points ``H exp(+-K rel)`` (``K = WEAK_SIGMA_K``, weights 1/6 each, the centre point is
    the estimate itself), i.e. ``k exp(-+K rel)`` in ``k = L / a``, the upper ``k`` clipped to
    ``K_MAX`` (slack limit); the lower one tends to the straight tether (H -> inf). ``rel`` is
    sigma_H / H [-], ``vh`` the variance of H [N^2], ``x0, z0`` the estimate [m],
    ``x_h_dh, z_h_dh`` the partials dX/dH, dZ/dH [m/N]."""
    e = np.exp(np.minimum(cm.WEAK_SIGMA_K * rel, 700.0))
    kp = k / e
    km = np.minimum(k * e, cm.K_MAX)
    xp, zp = catenary_xz_vec(L, c, s, kp)[:2]
    xm, zm = catenary_xz_vec(L, c, s, km)[:2]
    dxp, dzp, dxm, dzm = xp - x0, zp - z0, xm - x0, zm - z0
    sixth = 1.0 / 6.0
    m00 = (dxp * dxp + dxm * dxm) * sixth - vh * x_h_dh * x_h_dh
    m01 = (dxp * dzp + dxm * dzm) * sixth - vh * x_h_dh * z_h_dh
    m11 = (dzp * dzp + dzm * dzm) * sixth - vh * z_h_dh * z_h_dh
    return cm.psd_part_2x2_vec(m00, m01, m11)


def _weak_spread_scalar(L, c, s, k, rel, vh, x0, z0, x_h_dh, z_h_dh):
    """Scalar :func:`_weak_spread_vec`."""
    e = math.exp(min(cm.WEAK_SIGMA_K * rel, 700.0))
    kp = k / e
    km = min(k * e, cm.K_MAX)
    xp, zp = catenary_xz_scalar(L, c, s, kp)[:2]
    xm, zm = catenary_xz_scalar(L, c, s, km)[:2]
    dxp, dzp, dxm, dzm = xp - x0, zp - z0, xm - x0, zm - z0
    sixth = 1.0 / 6.0
    m00 = (dxp * dxp + dxm * dxm) * sixth - vh * x_h_dh * x_h_dh
    m01 = (dxp * dzp + dxm * dzm) * sixth - vh * x_h_dh * z_h_dh
    m11 = (dzp * dzp + dzm * dzm) * sixth - vh * z_h_dh * z_h_dh
    return cm.psd_part_2x2_scalar(m00, m01, m11)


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
    return h, h_T, h_L, h_t, ok, st


def catenary_vec(length, elevation, azimuth, quat, tension, params: LocalizerParams,
                 noise: SensorNoise):
    """Vectorized general catenary: ``(position (N,3) [m], covariance (N,3,3) [m^2], status)``.

    ``quat`` is (N, 4) (x, y, z, w) or None; ``tension`` is (N,) reel tension [N] with NaN for
    "not measured", or None.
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
    beta, qok = cm.lean_vec(quat, cph, sph)
    h1, h1_b, h1_t, m1, st1 = cm.lean_tension_vec(beta, c, s, qok, vertical, th, params.uav_weight_n)
    h1 = np.where(m1, h1, 0.0)
    h1_b = np.where(m1, h1_b, 0.0)
    h1_t = np.where(m1, h1_t, 0.0)
    v1 = h1_b * h1_b * vb + h1_t * h1_t * vt
    st = st1 | cm.flag(vertical, cm.VERTICAL_TETHER)

    # tension figure 2: reel tension
    if tension is not None:
        h2, h2_T, h2_L, h2_t, m2, st2 = _reel_tension_vec(tension, L, c, s, rg, h1, m1)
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
    fallback = ~bad & ~usable
    st |= cm.flag(fallback, cm.FALLBACK_STRAIGHT)
    status |= st * ~bad

    k = np.where(usable, k, 0.0)
    cs = np.where(usable, c, 1.0)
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
    # weak tension: first order in H is invalid, add the sigma-point spread beyond it
    vh = h_t * h_t * vt + h_b * h_b * vb
    if h_L is not None:
        vh = vh + h_L * h_L * vl + h_T * h_T * vT
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = np.sqrt(vh) / hs
    weak = usable & (rel > noise.weak_tension_rel)
    if weak.any():
        i = np.flatnonzero(weak)
        e00, e01, e11 = _weak_spread_vec(L[i], cs[i], s[i], k[i], rel[i], vh[i], x_h[i], z[i],
                                         x_a[i] / rg, z_a[i] / rg)
        a00, a01, a11 = axx[i], axz[i], azz[i]
        det = a00 * a11 - a01 * a01
        gain = a11 * e00 - 2.0 * a01 * e01 + a00 * e11
        material = ~(gain <= cm.WEAK_MIN_NEES * det)  # NaN or singular A: material
        i = i[material]
        axx = axx.copy()
        axz = axz.copy()
        azz = azz.copy()
        axx[i] += e00[material]
        axz[i] += e01[material]
        azz[i] += e11[material]
        status[i] |= cm.WEAK_TENSION
    pos = np.empty((n, 3))
    pos[:, 0] = x_h * cph
    pos[:, 1] = x_h * sph
    pos[:, 2] = z
    cov = cm.assemble_cov_vec(x_h, cph, sph, axx, axz, azz, noise.azimuth_rad ** 2)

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
                    noise: SensorNoise):
    """One reading with :mod:`math` (same formulas as :func:`catenary_vec`):
    ``(pos tuple, cov nested list | None, status)``. ``quat`` a 4-sequence or None, ``tension``
    a float (NaN = not measured) or None."""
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
        beta, qok = cm.lean_scalar(quat[0], quat[1], quat[2], quat[3], cph, sph)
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
    h2 = h2_T = h2_L = h2_t = 0.0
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
    if rel > noise.weak_tension_rel:
        e00, e01, e11 = _weak_spread_scalar(L, c, s, k, rel, vh, x_h, z, x_a / rg, z_a / rg)
        det = axx * azz - axz * axz
        if not azz * e00 - 2.0 * axz * e01 + axx * e11 <= cm.WEAK_MIN_NEES * det:
            axx += e00
            axz += e01
            azz += e11
            st |= cm.WEAK_TENSION
    cov = cm.assemble_cov_scalar(x_h, cph, sph, axx, axz, azz, noise.azimuth_rad ** 2)
    return (x_h * cph, x_h * sph, z), cov, st
