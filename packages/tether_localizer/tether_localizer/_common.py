"""Shared pieces of the three estimators: thresholds, input checks, lean angle, covariance.

Vector helpers take 1-D float64 arrays of equal length; scalar helpers take Python floats and use
only :mod:`math` (the fast path for one reading). Both implement the same formulas.
"""

from __future__ import annotations

import math

import numpy as np

from tether_localizer.status import Status

#: |q|^2 may differ from 1 by this much before the quaternion is rejected (about 1e-3 on |q|).
QUAT_NORM2_TOL = 2e-3
#: cos(elevation) below this counts as a vertical tether [-] (about 1e-6 rad from vertical).
VERTICAL_COS = 1e-6
#: sin(lean - elevation) at or below this counts as a singular force balance [-].
SINGULAR_SIN = 1e-9
#: cos(lean) within this of 0 counts as a level UAV: no tether force, slack [-].
SLACK_COS = 1e-9
#: catenary parameter ratio k = length / a above this counts as slack (degenerate) [-].
K_MAX = 1e8
#: paid-out lengths above this [m] are rejected (``length_out_of_range``): no tether is that long,
#: and variances of such lengths overflow.
MAX_LENGTH_M = 1e4
#: below this |x|, asinh(x)/x is evaluated by its series 1 - x^2/6.
_ASINHC_SERIES = 1e-4

HALF_PI = 0.5 * math.pi

NAN_INPUT = int(Status.NAN_INPUT)
NEGATIVE_LENGTH = int(Status.NEGATIVE_LENGTH)
ELEVATION_OUT_OF_RANGE = int(Status.ELEVATION_OUT_OF_RANGE)
BAD_QUATERNION = int(Status.BAD_QUATERNION)
SINGULAR_TENSION = int(Status.SINGULAR_TENSION)
VERTICAL_TETHER = int(Status.VERTICAL_TETHER)
FALLBACK_STRAIGHT = int(Status.FALLBACK_STRAIGHT)
SLACK_TETHER = int(Status.SLACK_TETHER)
BAD_TENSION = int(Status.BAD_TENSION)
TENSION_AMBIGUOUS = int(Status.TENSION_AMBIGUOUS)
NONPOSITIVE_ELEVATION = int(Status.NONPOSITIVE_ELEVATION)
LENGTH_OUT_OF_RANGE = int(Status.LENGTH_OUT_OF_RANGE)
WEAK_TENSION = int(Status.WEAK_TENSION)
GROUNDED = int(Status.GROUNDED)
MODEL_MISMATCH = int(Status.MODEL_MISMATCH)

NAN3 = (math.nan, math.nan, math.nan)


def flag(mask: np.ndarray, bit: int) -> np.ndarray:
    """``bit`` where ``mask`` is true, else 0 (int32 array)."""
    return mask.astype(np.int32) * np.int32(bit)


# --------------------------------------------------------------------------------------------
# input checks
# --------------------------------------------------------------------------------------------

def check_vec(length, elevation, azimuth):
    """Status of the tether angles/length and sanitized copies (bad entries replaced by benign
    values so later arithmetic raises no warnings). Returns ``status, bad, L, th, ph``."""
    finite = np.isfinite(length) & np.isfinite(elevation) & np.isfinite(azimuth)
    with np.errstate(invalid="ignore"):
        neg = finite & (length < 0.0)
        long = finite & (length > MAX_LENGTH_M)
        oor = finite & (np.abs(elevation) > HALF_PI)
    status = (flag(~finite, NAN_INPUT) | flag(neg, NEGATIVE_LENGTH) | flag(long, LENGTH_OUT_OF_RANGE)
              | flag(oor, ELEVATION_OUT_OF_RANGE))
    bad = status != 0
    if bad.any():
        length = np.where(bad, 1.0, length)
        elevation = np.where(bad, 0.5, elevation)
        azimuth = np.where(bad, 0.0, azimuth)
    return status, bad, length, elevation, azimuth


def check_scalar(length: float, elevation: float, azimuth: float) -> int:
    """Status bits of one reading's length and angles (0 when usable)."""
    if not (math.isfinite(length) and math.isfinite(elevation) and math.isfinite(azimuth)):
        return NAN_INPUT
    st = 0
    if length < 0.0:
        st |= NEGATIVE_LENGTH
    elif length > MAX_LENGTH_M:
        st |= LENGTH_OUT_OF_RANGE
    if abs(elevation) > HALF_PI:
        st |= ELEVATION_OUT_OF_RANGE
    return st


# --------------------------------------------------------------------------------------------
# lean angle (Eqs. 19-20) and tension from the force balance (Eqs. 2-3)
# --------------------------------------------------------------------------------------------

def thrust_axis_vec(quat: np.ndarray):
    """Body z axis ``n = R(q) [0, 0, 1]`` of (N, 4) quaternions (x, y, z, w): ``(nx, ny, nz, ok)``,
    ``ok`` where the quaternion is finite and of unit norm (within ``QUAT_NORM2_TOL``)."""
    x, y, z, w = quat[:, 0], quat[:, 1], quat[:, 2], quat[:, 3]
    n2 = x * x + y * y + z * z + w * w
    with np.errstate(invalid="ignore"):
        ok = np.abs(n2 - 1.0) <= QUAT_NORM2_TOL  # False for NaN
    return 2.0 * (x * z + w * y), 2.0 * (y * z - w * x), w * w - x * x - y * y + z * z, ok


def thrust_axis_scalar(qx: float, qy: float, qz: float, qw: float):
    """Scalar :func:`thrust_axis_vec`."""
    n2 = qx * qx + qy * qy + qz * qz + qw * qw
    ok = abs(n2 - 1.0) <= QUAT_NORM2_TOL
    return (2.0 * (qx * qz + qw * qy), 2.0 * (qy * qz - qw * qx), qw * qw - qx * qx - qy * qy + qz * qz,
            ok)


def lean_vec(quat: np.ndarray, cph: np.ndarray, sph: np.ndarray):
    """Signed lean angle beta [rad] and a validity mask from (N, 4) quaternions (x, y, z, w).

    ``n = R(q) [0, 0, 1]``; ``beta = atan2(n_z, +-|n_xy|)`` with the sign of the horizontal lean
    along the tether azimuth: equal to the paper's ``asin(n_z / |n|)`` when the UAV leans away
    from the reel (the only case the force balance allows), ``> 90 deg`` when it leans toward it.
    """
    nx, ny, nz, ok = thrust_axis_vec(quat)
    along = nx * cph + ny * sph
    with np.errstate(invalid="ignore"):
        beta = np.arctan2(nz, np.copysign(np.hypot(nx, ny), along))
    return beta, ok


def lean_scalar(qx: float, qy: float, qz: float, qw: float, cph: float, sph: float):
    """Scalar :func:`lean_vec`: ``(beta, ok)``."""
    nx, ny, nz, ok = thrust_axis_scalar(qx, qy, qz, qw)
    if not ok:
        return math.nan, False
    return math.atan2(nz, math.copysign(math.hypot(nx, ny), nx * cph + ny * sph)), True


def lean_plane_vec(quat: np.ndarray, cph: np.ndarray, sph: np.ndarray):
    """Lean angle beta [rad] in the tether's vertical plane and a validity mask, from (N, 4)
    quaternions (x, y, z, w): ``beta = atan2(n_z, n . (cos phi, sin phi, 0))``, ``n = R(q) e_z``.

    Only the tilt toward/away from the reel balances the tether; a sideways tilt (wind, attitude
    noise) would bias the total-tilt angle of :func:`lean_vec` toward a larger tension. Equal to
    :func:`lean_vec` when the UAV leans in the tether plane. Used by ``catenary``; ``paper`` keeps
    Eq. 20's total tilt.
    """
    nx, ny, nz, ok = thrust_axis_vec(quat)
    with np.errstate(invalid="ignore"):
        beta = np.arctan2(nz, nx * cph + ny * sph)
    return beta, ok


def lean_plane_scalar(qx: float, qy: float, qz: float, qw: float, cph: float, sph: float):
    """Scalar :func:`lean_plane_vec`: ``(beta, ok)``."""
    nx, ny, nz, ok = thrust_axis_scalar(qx, qy, qz, qw)
    if not ok:
        return math.nan, False
    return math.atan2(nz, nx * cph + ny * sph), True


def lean_tension_vec(beta, c, s, qok, vertical, elevation, weight_n: float):
    """Horizontal tension from the lean angle, ``H = G cos(beta) cos(theta) / sin(beta - theta)``
    [N], its partials ``dH/dbeta``, ``dH/dtheta`` [N/rad], a validity mask and status bits."""
    with np.errstate(invalid="ignore"):
        den = np.sin(beta - elevation)
        cb = np.cos(beta)
        usable = qok & ~vertical
        singular = usable & ~((den > SINGULAR_SIN) & (cb >= -SLACK_COS))
        ok = usable & ~singular & (cb > SLACK_COS)
        slack = usable & ~singular & ~ok
        dens = np.where(ok, den, 1.0)
        inv2 = 1.0 / (dens * dens)
        h = weight_n * cb * c / dens
        h_beta = -weight_n * c * c * inv2
        h_theta = weight_n * cb * cb * inv2
    st = flag(~qok, BAD_QUATERNION) | flag(singular, SINGULAR_TENSION) | flag(slack, SLACK_TETHER)
    return h, h_beta, h_theta, ok, st


def lean_tension_scalar(beta: float, c: float, s: float, elevation: float, weight_n: float):
    """Scalar :func:`lean_tension_vec` for a usable quaternion and non-vertical tether:
    ``(H, dH/dbeta, dH/dtheta, status_bits)``; ``H`` is NaN when unusable."""
    den = math.sin(beta - elevation)
    cb = math.cos(beta)
    if not (den > SINGULAR_SIN and cb >= -SLACK_COS):
        return math.nan, 0.0, 0.0, SINGULAR_TENSION
    if not cb > SLACK_COS:
        return math.nan, 0.0, 0.0, SLACK_TETHER
    inv2 = 1.0 / (den * den)
    return weight_n * cb * c / den, -weight_n * c * c * inv2, weight_n * cb * cb * inv2, 0


# --------------------------------------------------------------------------------------------
# covariance of (X cos(phi), X sin(phi), Z)
# --------------------------------------------------------------------------------------------

def azimuth_var(azimuth_rad: float, c):
    """Variance of the measured azimuth [rad^2] for a tether at elevation cosine ``c`` (float or
    array): ``(azimuth_rad / cos(elevation))^2``.

    ``SensorNoise.azimuth_rad`` is the angular noise of the tether's direction across its vertical
    plane (the sensor and the tether's own out-of-plane swing); the azimuth of a steep direction
    turns that into a larger angle, by ``1 / cos(elevation)`` (measured in ``make demo``: the
    azimuth error grows from 0.5 deg below 50 deg of elevation to 3.7-5.5 deg above 60 deg).
    ``c`` is floored at ``VERTICAL_COS`` so a vertical tether gives a finite, isotropic spread
    (the span ``X ~ L c`` times this stays ``L azimuth_rad``)."""
    if isinstance(c, np.ndarray):
        return azimuth_rad * azimuth_rad / np.maximum(c * c, VERTICAL_COS * VERTICAL_COS)
    return azimuth_rad * azimuth_rad / max(c * c, VERTICAL_COS * VERTICAL_COS)


def assemble_cov_vec(x_h, cph, sph, axx, axz, azz, var_phi, x_sq=None) -> np.ndarray:
    """(N, 3, 3) covariance of ``(X cos phi, X sin phi, Z)`` given the variances/covariance of
    the horizontal span ``X`` and rise ``Z`` [m^2] (``axx``, ``axz``, ``azz``) from inputs
    independent of the azimuth, and the azimuth variance [rad^2] (float or (N,), see
    :func:`azimuth_var`).

    Across the azimuth the variance is ``x_sq * var_phi``; ``x_sq`` [m^2] defaults to ``X^2``
    (first order). A posterior summary passes ``E[X^2] = X^2 + axx``, the variance of the product
    of two independent errors: where ``X`` itself is barely known (a slack tether whose span may be
    anywhere from 0 to the length), an estimated span near 0 would otherwise say that the azimuth
    moves nothing."""
    n = x_h.shape[0]
    cov = np.empty((n, 3, 3))
    xp = (x_h * x_h if x_sq is None else x_sq) * var_phi
    c2 = cph * cph
    s2 = sph * sph
    cov[:, 0, 0] = c2 * axx + s2 * xp
    cov[:, 1, 1] = s2 * axx + c2 * xp
    cxy = cph * sph * (axx - xp)
    cov[:, 0, 1] = cxy
    cov[:, 1, 0] = cxy
    cxz = cph * axz
    cov[:, 0, 2] = cxz
    cov[:, 2, 0] = cxz
    cyz = sph * axz
    cov[:, 1, 2] = cyz
    cov[:, 2, 1] = cyz
    cov[:, 2, 2] = azz
    return cov


def assemble_cov_scalar(x_h, cph, sph, axx, axz, azz, var_phi):
    """Scalar :func:`assemble_cov_vec`: nested 3x3 lists."""
    xp = x_h * x_h * var_phi
    cxy = cph * sph * (axx - xp)
    cxz = cph * axz
    cyz = sph * axz
    return [[cph * cph * axx + sph * sph * xp, cxy, cxz],
            [cxy, sph * sph * axx + cph * cph * xp, cyz],
            [cxz, cyz, azz]]



def asinhc_vec(x: np.ndarray) -> np.ndarray:
    """``asinh(x) / x`` without 0/0 (series below 1e-4)."""
    small = np.abs(x) < _ASINHC_SERIES
    xs = np.where(small, 1.0, x)
    return np.where(small, 1.0 - x * x / 6.0, np.arcsinh(xs) / xs)


def asinhc_scalar(x: float) -> float:
    """Scalar :func:`asinhc_vec`."""
    if abs(x) < _ASINHC_SERIES:
        return 1.0 - x * x / 6.0
    return math.asinh(x) / x
