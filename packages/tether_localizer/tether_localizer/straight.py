"""``straight``: the paper's preliminary localizer (Eq. 1), a taut straight tether.

In the reel frame (REP-103, z up): ``x = L cos(theta) cos(phi)``, ``y = L cos(theta) sin(phi)``,
``z = L sin(theta)`` with ``L`` the paid-out length [m], ``theta`` the elevation [rad] and
``phi`` the azimuth [rad]. The covariance is the first-order propagation of the length,
elevation and azimuth noise.
"""

from __future__ import annotations

import math

import numpy as np

from tether_localizer import _common as cm
from tether_localizer.params import SensorNoise


def straight_vec(length, elevation, azimuth, noise: SensorNoise):
    """Vectorized Eq. 1: ``(position (N,3) [m], covariance (N,3,3) [m^2], status (N,))``."""
    status, bad, L, th, ph = cm.check_vec(length, elevation, azimuth)
    c, s = np.cos(th), np.sin(th)
    cph, sph = np.cos(ph), np.sin(ph)
    status |= cm.flag(c < cm.VERTICAL_COS, cm.VERTICAL_TETHER) * ~bad
    pos, cov = straight_core_vec(L, c, s, cph, sph, noise)
    if bad.any():
        pos[bad] = np.nan
        cov[bad] = np.nan
    return pos, cov, status


def straight_core_vec(L, c, s, cph, sph, noise: SensorNoise):
    """Position and covariance of Eq. 1 on clean inputs (cosines/sines given)."""
    x_h = L * c
    z = L * s
    pos = np.empty((L.shape[0], 3))
    pos[:, 0] = x_h * cph
    pos[:, 1] = x_h * sph
    pos[:, 2] = z
    vl = noise.length_m ** 2
    vt = noise.elevation_rad ** 2
    axx = c * c * vl + z * z * vt
    azz = s * s * vl + x_h * x_h * vt
    axz = c * s * vl - z * x_h * vt
    cov = cm.assemble_cov_vec(x_h, cph, sph, axx, axz, azz, cm.azimuth_var(noise.azimuth_rad, c))
    return pos, cov


def straight_scalar(length: float, elevation: float, azimuth: float, noise: SensorNoise):
    """One reading of Eq. 1 with :mod:`math`: ``(pos tuple, cov nested list | None, status)``."""
    st = cm.check_scalar(length, elevation, azimuth)
    if st:
        return cm.NAN3, None, st
    c, s = math.cos(elevation), math.sin(elevation)
    if c < cm.VERTICAL_COS:
        st = cm.VERTICAL_TETHER
    pos, cov = straight_core_scalar(length, c, s, math.cos(azimuth), math.sin(azimuth), noise)
    return pos, cov, st


def straight_core_scalar(L, c, s, cph, sph, noise: SensorNoise):
    """Scalar :func:`straight_core_vec`."""
    x_h = L * c
    z = L * s
    vl = noise.length_m ** 2
    vt = noise.elevation_rad ** 2
    cov = cm.assemble_cov_scalar(x_h, cph, sph, c * c * vl + z * z * vt,
                                 c * s * vl - z * x_h * vt, s * s * vl + x_h * x_h * vt,
                                 cm.azimuth_var(noise.azimuth_rad, c))
    return (x_h * cph, x_h * sph, z), cov
