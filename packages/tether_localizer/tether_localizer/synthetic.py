"""Synthetic tether readings from known catenary geometry (for tests, benchmarks and the demo).

A tether of uniform weight hangs as a catenary ``z = a cosh((x - x0) / a) + const`` in the vertical
plane through the reel and the UAV. Given the UAV's horizontal span ``X`` and rise ``Z`` from the
reel and the horizontal tension ``H`` (so ``a = H / (rho g)``), the vertex form gives everything:

    L  = sqrt(Z^2 + (2 a sinh(X / 2a))^2)             arc length
    x0 = X / 2 - a atanh(Z / L)                        vertex abscissa
    u0 = sinh(-x0 / a),  u1 = sinh((X - x0) / a)       slopes at reel and UAV

This is an independent construction (vertex form, hyperbolic functions of positions), not the
estimator's asinh-difference form. The UAV's attitude follows the hover force balance (Eqs. 2-3):
thrust axis in the tether plane, tilted away from the reel, ``tan(beta) = (H u1 + G) / H``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from marsupial_core.transforms import quat_multiply

from tether_localizer._common import azimuth_var
from tether_localizer.params import LocalizerParams, SensorNoise


@dataclass(frozen=True)
class SyntheticReadings:
    """Readings of N hovering UAVs on true catenaries (all arrays (N,) unless noted).

    Attributes:
        length: arc length reel -> UAV [m].
        elevation: tether tangent elevation at the UAV, oriented reel -> UAV [rad].
        azimuth: azimuth of the tether plane [rad].
        quat: UAV attitude (x, y, z, w), (N, 4).
        tension: tension at the reel [N].
        position: true UAV position in the reel frame [m], (N, 3).
        h_tension: true horizontal tension [N].
        lean: true lean angle beta [rad].
        grounded: part of the tether lies on the floor (only with a ``floor_z``).
        lying: length of tether lying on the floor [m].
    """

    length: np.ndarray
    elevation: np.ndarray
    azimuth: np.ndarray
    quat: np.ndarray
    tension: np.ndarray
    position: np.ndarray
    h_tension: np.ndarray
    lean: np.ndarray
    grounded: np.ndarray | None = None
    lying: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.length.shape[0])


def lean_quaternion(lean, azimuth, yaw=0.0) -> np.ndarray:
    """Quaternions (x, y, z, w), (N, 4), whose body z axis is tilted from vertical toward
    ``azimuth`` [rad] so that its elevation is ``lean`` [rad], after a body yaw ``yaw`` [rad]."""
    lean, azimuth, yaw = np.broadcast_arrays(np.asarray(lean, float), np.asarray(azimuth, float),
                                             np.asarray(yaw, float))
    half = 0.5 * (0.5 * np.pi - lean)
    sa, ca = np.sin(half), np.cos(half)
    tx, ty, tw = -np.sin(azimuth) * sa, np.cos(azimuth) * sa, ca  # tilt about (-sin, cos, 0)
    yz, yw = np.sin(0.5 * yaw), np.cos(0.5 * yaw)
    # q = q_tilt * q_yaw  (q_tilt has tz = 0, q_yaw has only z, w)
    return np.stack([tx * yw + ty * yz, ty * yw - tx * yz, tw * yz, tw * yw], axis=-1)


def readings_from_geometry(span, rise, azimuth, h_tension, params: LocalizerParams | None = None,
                           yaw=0.0, floor_z=None) -> SyntheticReadings:
    """Exact readings of a UAV at horizontal ``span`` [m] (> 0) and ``rise`` [m] from the reel,
    in the vertical plane at ``azimuth`` [rad], with horizontal tether tension ``h_tension`` [N].
    Arguments broadcast; the result's arrays are at least 1-D.

    With ``floor_z`` [m] (<= 0, the floor's height in the reel frame; the UAV must be above it)
    a tether whose free catenary would dip below the floor lies on it instead (touchdown shape,
    frictionless: one horizontal tension): from the reel down to a vertex on the floor
    (``x2 = a acosh(1 + h/a)``, ``h = -floor_z``), along the floor, and up from a second vertex
    to the UAV (``x1 = a acosh(1 + (Z + h)/a)``); reel tension ``H + rho g h``. ``grounded`` in
    the result marks those readings and ``lying`` gives the length on the floor [m].
    """
    p = params or LocalizerParams()
    span, rise, azimuth, h, yaw = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, dtype=float))
                                                        for v in (span, rise, azimuth, h_tension, yaw)))
    rg = p.weight_per_length
    a = h / rg
    half = span / (2.0 * a)
    length = np.hypot(rise, 2.0 * a * np.sinh(half))
    m = np.arctanh(rise / length)
    u1 = np.sinh(half + m)
    u0 = np.sinh(m - half)
    tension = h * np.sqrt(1.0 + u0 * u0)
    grounded = np.zeros(span.shape, dtype=bool)
    lying = np.zeros(span.shape)
    if floor_z is not None:
        depth = np.broadcast_to(-np.asarray(floor_z, dtype=float), span.shape)
        dip = np.where(u0 < 0.0, a * (np.sqrt(1.0 + u0 * u0) - 1.0), 0.0)
        grounded = (u0 < 0.0) & (u1 > 0.0) & (dip > depth) & (rise > -depth)
        if grounded.any():
            g = grounded
            ag, hg = a[g], depth[g]
            x1 = ag * np.arccosh(1.0 + (rise[g] + hg) / ag)
            x2 = ag * np.arccosh(1.0 + hg / ag)
            u1g = np.sinh(x1 / ag)
            lying[g] = span[g] - x1 - x2
            length = length.copy()
            length[g] = ag * u1g + lying[g] + np.sqrt(hg * hg + 2.0 * ag * hg)
            u1 = u1.copy()
            u1[g] = u1g
            tension = tension.copy()
            tension[g] = h[g] + rg * hg
    elevation = np.arctan(u1)
    lean = np.arctan2(h * u1 + p.uav_weight_n, h)
    position = np.stack([span * np.cos(azimuth), span * np.sin(azimuth), rise], axis=-1)
    return SyntheticReadings(length=length, elevation=elevation, azimuth=azimuth,
                             quat=lean_quaternion(lean, azimuth, yaw), tension=tension,
                             position=position, h_tension=h, lean=lean, grounded=grounded,
                             lying=lying)


def add_noise(readings: SyntheticReadings, noise: SensorNoise,
              rng: np.random.Generator) -> SyntheticReadings:
    """A copy with Gaussian sensor noise of the given one-sigmas: length, elevation, azimuth,
    reel tension, and a small random world-frame rotation of the attitude (each axis
    ``lean_rad``). The azimuth's sigma is ``azimuth_rad / cos(elevation)``
    (:func:`~tether_localizer._common.azimuth_var`). Positions and true tensions stay the true ones."""
    n = len(readings)
    rot = rng.normal(0.0, noise.lean_rad, size=(n, 3))
    ang = np.linalg.norm(rot, axis=1)
    axis = rot / np.where(ang > 0, ang, 1.0)[:, None]
    dq = np.concatenate([axis * np.sin(0.5 * ang)[:, None], np.cos(0.5 * ang)[:, None]], axis=1)
    quat = quat_multiply(dq, readings.quat)
    return replace(readings,
                   length=readings.length + rng.normal(0.0, noise.length_m, n),
                   elevation=readings.elevation + rng.normal(0.0, noise.elevation_rad, n),
                   azimuth=readings.azimuth + rng.normal(0.0, 1.0, n) * np.sqrt(
                       azimuth_var(noise.azimuth_rad, np.cos(readings.elevation))),
                   tension=readings.tension + rng.normal(0.0, noise.tension_n, n),
                   quat=quat)


def studio_readings(n: int, rng: np.random.Generator, params: LocalizerParams | None = None,
                    span=(0.3, 2.5), rise=(0.3, 2.5), h_tension=(0.2, 3.0),
                    floor_z=None) -> SyntheticReadings:
    """``n`` exact readings over a studio-like range (the paper's 2.5 m cube): span and rise
    uniform in the given ranges [m], azimuth uniform, horizontal tension log-uniform [N], random
    body yaw; with ``floor_z`` [m] the tethers that would dip below it lie on the floor."""
    span_v = rng.uniform(*span, n)
    rise_v = rng.uniform(*rise, n)
    az = rng.uniform(-np.pi, np.pi, n)
    h = np.exp(rng.uniform(np.log(h_tension[0]), np.log(h_tension[1]), n))
    yaw = rng.uniform(-np.pi, np.pi, n)
    return readings_from_geometry(span_v, rise_v, az, h, params, yaw, floor_z=floor_z)
