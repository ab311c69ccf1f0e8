"""``paper``: the published catenary model (Xiao et al., SSRR 2018, Eqs. 2-20).

Steps, exactly as ``EQUATIONS.md`` restates them (REP-103 frame, z up):

1. lean angle ``beta`` from the attitude quaternion (Eqs. 19-20);
2. tether tension from the hover force balance ``T = G cos(beta) / sin(beta - theta)`` (Eq. 3);
3. horizontal tension ``T0 = T cos(theta)`` (Eq. 5) and ``a = T0 / (rho g)``;
4. half catenary from its vertex at the reel: ``Lx = a asinh(tan theta)``,
   ``Ly = a (cosh(Lx / a) - 1)`` (Eqs. 15-16);
5. corrected chord ``theta_r = atan(Ly / Lx)``, ``Lr = hypot(Lx, Ly)`` (Eq. 17), azimuth unchanged;
6. position by Eq. 1 with ``(Lr, theta_r, phi)``, i.e. ``(Lx cos phi, Lx sin phi, Ly)``.

Assumptions: the UAV hovers in equilibrium with no wind and no other force (thrust along the body
z axis), the tether leaves the reel horizontally (the reel is the catenary's lowest point), the
tether is inextensible with uniform density, and the UAV is above the reel (theta > 0).

Where it breaks: the measured length is never used, so whenever the reel is not the vertex (the
usual case: a taut-ish tether leaves the reel upward) the model is wrong by the missing part of
the catenary; ``a`` comes only from the lean angle, which is singular as ``beta -> theta`` (a taut
tether: the tension grows without bound, small lean noise moves the estimate a lot) and zero for a
level UAV; wind, accelerating flight and thrust-model error all corrupt ``beta``. Readings with
``theta <= 0`` (no vertex below the UAV) get ``nonpositive_elevation`` and NaN. The one thing added
to the published steps is a diagnostic that leaves the estimate alone: where the model's own arc
length ``S = a tan(theta)`` (Eq. 18, what the paper's reel is driven to) and the measured length
differ by more than ``MISMATCH_REL`` of it plus 3 sigma, the reading gets the warning
``model_mismatch`` (the vertex is not at the reel; e.g. the demo's taut tether leaving a reel on a
UGV upward, where the estimate is tens of metres off).

``Ly`` is computed in the algebraically equal form ``a tan^2(theta) / (sec(theta) + 1)`` so that
``cosh(.) - 1`` loses no digits for small angles; the covariance is the first-order propagation of
the elevation, lean and azimuth noise (the length is unused, so its noise does not enter).
"""

from __future__ import annotations

import math

import numpy as np

from tether_localizer import _common as cm
from tether_localizer.params import LocalizerParams, SensorNoise

#: relative difference between the model's arc ``S`` (Eq. 18) and the measured length above which
#: a reading gets ``model_mismatch`` (plus 3 sigma of the length) [-]
MISMATCH_REL = 0.25


def _mismatch(s_model, length, sigma_length):
    """Whether Eq. 18's arc ``s_model`` [m] disagrees with the measured ``length`` [m]."""
    return np.abs(s_model - length) > MISMATCH_REL * length + 3.0 * sigma_length


def paper_correction(elevation, lean, params: LocalizerParams | None = None):
    """Eqs. 3-18 for arrays or scalars, without checks.

    Args:
        elevation: sensed tether elevation ``theta_s`` [rad], 0 < theta < beta.
        lean: lean angle ``beta`` [rad].
        params: physical constants (default: the paper's).

    Returns:
        ``(Lr [m], theta_r [rad], S [m])``: corrected chord length and elevation (Eq. 17) and the
        arc length ``S = a tan(theta)`` the paper controls the reel against (Eq. 18).
    """
    p = params or LocalizerParams()
    th = np.asarray(elevation, dtype=float)
    b = np.asarray(lean, dtype=float)
    t = p.uav_weight_n * np.cos(b) / np.sin(b - th)
    a = t * np.cos(th) / p.weight_per_length
    lx = a * np.arcsinh(np.tan(th))
    ly = a * (np.cosh(lx / a) - 1.0)
    return np.hypot(lx, ly), np.arctan(ly / lx), a * np.tan(th)


def paper_vec(length, elevation, azimuth, quat, params: LocalizerParams, noise: SensorNoise):
    """Vectorized published model: ``(position (N,3) [m], covariance (N,3,3), status (N,))``."""
    status, bad, L, th, ph = cm.check_vec(length, elevation, azimuth)
    c, s = np.cos(th), np.sin(th)
    cph, sph = np.cos(ph), np.sin(ph)
    vertical = c < cm.VERTICAL_COS
    beta, qok = cm.lean_vec(quat, cph, sph)
    h, h_b, h_t, hok, st = cm.lean_tension_vec(beta, c, s, qok, vertical, th, params.uav_weight_n)
    nonpos = th <= 0.0
    status |= (cm.flag(vertical, cm.VERTICAL_TETHER) | st | cm.flag(nonpos, cm.NONPOSITIVE_ELEVATION)) * ~bad
    ok = (status == 0)
    rg = params.weight_per_length
    a = np.where(ok, h, 1.0) / rg
    cs = np.where(ok, c, 1.0)
    ss = np.where(ok, s, 0.5)
    ash = np.arcsinh(ss / cs)
    lx = a * ash
    ly = a * ss * ss / (cs * (1.0 + cs))
    pos = np.empty((L.shape[0], 3))
    pos[:, 0] = lx * cph
    pos[:, 1] = lx * sph
    pos[:, 2] = ly
    a_t = h_t / rg
    a_b = h_b / rg
    lya = ly / a
    dx_t = a / cs + ash * a_t
    dx_b = ash * a_b
    dz_t = a * ss / (cs * cs) + lya * a_t
    dz_b = lya * a_b
    vt = noise.elevation_rad ** 2
    vb = noise.lean_rad ** 2
    axx = dx_t * dx_t * vt + dx_b * dx_b * vb
    azz = dz_t * dz_t * vt + dz_b * dz_b * vb
    axz = dx_t * dz_t * vt + dx_b * dz_b * vb
    cov = cm.assemble_cov_vec(lx, cph, sph, axx, axz, azz, cm.azimuth_var(noise.azimuth_rad, cs))
    if not ok.all():
        pos[~ok] = np.nan
        cov[~ok] = np.nan
    status |= cm.flag(ok & _mismatch(a * ss / cs, L, noise.length_m), cm.MODEL_MISMATCH)
    return pos, cov, status


def paper_scalar(length, elevation, azimuth, quat, params: LocalizerParams, noise: SensorNoise):
    """One reading of the published model with :mod:`math`: ``(pos, cov | None, status)``."""
    st = cm.check_scalar(length, elevation, azimuth)
    if st:
        return cm.NAN3, None, st
    c, s = math.cos(elevation), math.sin(elevation)
    cph, sph = math.cos(azimuth), math.sin(azimuth)
    beta, qok = cm.lean_scalar(quat[0], quat[1], quat[2], quat[3], cph, sph)
    if c < cm.VERTICAL_COS:
        st |= cm.VERTICAL_TETHER
    if not qok:
        st |= cm.BAD_QUATERNION
    elif not st:
        h, h_b, h_t, st = cm.lean_tension_scalar(beta, c, s, elevation, params.uav_weight_n)
    if elevation <= 0.0:
        st |= cm.NONPOSITIVE_ELEVATION
    if st:
        return cm.NAN3, None, st
    rg = params.weight_per_length
    a = h / rg
    ash = math.asinh(s / c)
    lx = a * ash
    ly = a * s * s / (c * (1.0 + c))
    a_t = h_t / rg
    a_b = h_b / rg
    lya = ly / a
    dx_t = a / c + ash * a_t
    dx_b = ash * a_b
    dz_t = a * s / (c * c) + lya * a_t
    dz_b = lya * a_b
    vt = noise.elevation_rad ** 2
    vb = noise.lean_rad ** 2
    cov = cm.assemble_cov_scalar(lx, cph, sph, dx_t * dx_t * vt + dx_b * dx_b * vb,
                                 dx_t * dz_t * vt + dx_b * dz_b * vb,
                                 dz_t * dz_t * vt + dz_b * dz_b * vb,
                                 cm.azimuth_var(noise.azimuth_rad, c))
    st = cm.MODEL_MISMATCH if bool(_mismatch(a * s / c, length, noise.length_m)) else 0
    return (lx * cph, lx * sph, ly), cov, st
