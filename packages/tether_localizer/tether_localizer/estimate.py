"""The public entry point: :func:`estimate` for one reading or arrays of readings."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from tether_localizer.catenary import catenary_scalar, catenary_vec
from tether_localizer.frames import readings_to_level
from tether_localizer.paper import paper_scalar, paper_vec
from tether_localizer.params import LocalizerParams, SensorNoise
from tether_localizer.status import Status, status_words
from tether_localizer.straight import straight_scalar, straight_vec

#: Method names accepted by :func:`estimate`.
METHODS: tuple[str, ...] = ("straight", "paper", "catenary")

_DEFAULT_PARAMS = LocalizerParams()
_DEFAULT_NOISE = SensorNoise()
_NAN_COV = ((math.nan,) * 3,) * 3


class Estimate(NamedTuple):
    """Result of :func:`estimate`.

    Attributes:
        position: UAV position in the reel frame [m], shape (3,) or (N, 3); NaN when no estimate.
        covariance: position covariance [m^2], shape (3, 3) or (N, 3, 3); NaN with the position.
        status: :class:`~tether_localizer.status.Status` bits, an ``int`` or an (N,) int array.
    """

    position: np.ndarray
    covariance: np.ndarray
    status: int | np.ndarray

    def status_words(self) -> list[str] | str:
        """Short words for the status: ``'ok'`` / ``'bad_quaternion+fallback_straight'`` ... (a
        str for one reading, a list for arrays)."""
        return status_words(self.status)

    @property
    def valid(self) -> bool | np.ndarray:
        """True where the position is finite (an estimate exists, possibly a fallback)."""
        return np.isfinite(self.position).all(axis=-1)


def _is_scalar(x) -> bool:
    return isinstance(x, (float, int)) and not isinstance(x, bool)


def estimate(method: str, length, elevation, azimuth, quat_xyzw=None, tension=None,
             params: LocalizerParams | None = None, noise: SensorNoise | None = None,
             reel_attitude=None, floor_z=None) -> Estimate:
    """Localize the UAV in the reel frame (REP-103, z up) from tether readings.

    Args:
        method: ``"straight"`` (Eq. 1), ``"paper"`` (published catenary, Eqs. 2-20) or
            ``"catenary"`` (general catenary through the reel, tension fused).
        length: paid-out tether length [m], scalar or (N,).
        elevation: tether elevation at the UAV end above the reel's x-y plane [rad], tangent
            oriented from the reel toward the UAV; scalar or (N,).
        azimuth: tether azimuth from reel +x toward +y [rad]; scalar or (N,).
        quat_xyzw: UAV attitude quaternion (x, y, z, w) relative to the reel frame, (4,) or
            (N, 4); unused by ``straight``; None counts as a bad quaternion for the others.
        tension: reel tension [N] (``catenary`` only), None, a scalar or (N,); NaN = not measured.
        params: physical constants (default :class:`LocalizerParams`, the paper's).
        noise: one-sigma sensor noise for the covariance (default :class:`SensorNoise`).
        reel_attitude: orientation of the reel frame in a gravity-aligned z-up frame, quaternion
            (x, y, z, w), (4,) or (N, 4); None (default) = the reel frame is level. Given, the
            readings are rotated into the level frame, localized there (the catenary hangs along
            gravity) and the result rotated back into the reel frame. Its own uncertainty is not
            propagated.
        floor_z: height of the floor in the (level) reel frame [m], ``<= 0`` (0 for a reel on
            the floor, ``-h`` for a reel ``h`` above it), scalar or (N,); ``None`` (default) or
            NaN = no floor. ``catenary`` only: where the free catenary would pass below the floor
            the estimate is the touchdown shape (flag ``grounded``).

    Returns:
        :class:`Estimate`; scalar inputs give position (3,), covariance (3, 3) and an int status,
        arrays give (N, 3), (N, 3, 3), (N,). Bad input never raises: it gets a status and a NaN
        (or, for ``catenary``, a fallback) position.

    Raises:
        ValueError: unknown method, array shapes that do not broadcast, or a ``floor_z`` above
            the reel or infinite upward (programming or configuration errors).
    """
    p = params or _DEFAULT_PARAMS
    nz = noise or _DEFAULT_NOISE
    floor_depth = floor_depth_of(floor_z)
    if reel_attitude is not None:
        return _estimate_tilted(method, length, elevation, azimuth, quat_xyzw, tension, p, nz,
                                reel_attitude, floor_depth)
    if _is_scalar(length) and _is_scalar(elevation) and _is_scalar(azimuth) and (
            tension is None or _is_scalar(tension)) and (
            quat_xyzw is None or (len(quat_xyzw) == 4 and np.ndim(quat_xyzw) == 1)) and (
            floor_depth is None or isinstance(floor_depth, float)):
        return _estimate_scalar(method, float(length), float(elevation), float(azimuth),
                                quat_xyzw, tension, p, nz, floor_depth)
    return _estimate_vec(method, length, elevation, azimuth, quat_xyzw, tension, p, nz,
                         floor_depth)


def floor_depth_of(floor_z) -> float | np.ndarray | None:
    """Depth of the floor below the reel [m] (``-floor_z``; ``inf`` where there is no floor) from
    ``floor_z`` [m] (None, a number or an array; NaN and ``-inf`` = no floor).

    Raises:
        ValueError: ``floor_z > 0`` (a floor above the reel) or ``+inf``.
    """
    if floor_z is None:
        return None
    if _is_scalar(floor_z) or np.ndim(floor_z) == 0:
        fz = float(floor_z)
        if fz > 0.0:
            raise ValueError(f"floor_z must be <= 0 m (the floor's height in the reel frame), "
                             f"got {fz!r}")
        return math.inf if math.isnan(fz) else -fz
    fz = np.asarray(floor_z, dtype=float)
    if fz.ndim != 1:
        raise ValueError(f"floor_z must be a scalar or a 1-D array, got shape {fz.shape}")
    with np.errstate(invalid="ignore"):
        if (fz > 0.0).any():
            raise ValueError("floor_z must be <= 0 m (the floor's height in the reel frame); "
                             f"got {float(fz[fz > 0.0][0])!r}")
    return np.where(np.isnan(fz), np.inf, -fz)


def _estimate_scalar(method, length, elevation, azimuth, quat, tension, p, nz,
                     floor_depth=None) -> Estimate:
    if quat is not None:
        try:
            quat = (float(quat[0]), float(quat[1]), float(quat[2]), float(quat[3]))
        except (TypeError, ValueError):
            quat = None
    if method == "catenary":
        pos, cov, st = catenary_scalar(length, elevation, azimuth, quat,
                                       None if tension is None else float(tension), p, nz,
                                       floor_depth)
    elif method == "straight":
        pos, cov, st = straight_scalar(length, elevation, azimuth, nz)
    elif method == "paper":
        pos, cov, st = paper_scalar(length, elevation, azimuth,
                                    quat if quat is not None else (math.nan,) * 4, p, nz)
    else:
        raise ValueError(f"unknown method {method!r}; expected one of {METHODS}")
    return Estimate(np.array(pos), np.array(cov if cov is not None else _NAN_COV), st)


def _estimate_tilted(method, length, elevation, azimuth, quat, tension, p, nz, reel_attitude,
                     floor_depth=None):
    """Localize readings of a tilted reel in the level frame and rotate the result back."""
    att = np.asarray(reel_attitude, dtype=float)
    if att.shape[-1:] != (4,):
        raise ValueError(f"reel_attitude must have shape (4,) or (N, 4), got {att.shape}")
    scalar_out = all(np.ndim(v) == 0 for v in (length, elevation, azimuth, tension)) and (
        quat is None or np.ndim(quat) == 1) and att.ndim == 1
    n = np.broadcast_shapes(*(np.shape(v) for v in (length, elevation, azimuth)),
                            () if tension is None else np.shape(tension),
                            () if quat is None else np.shape(quat)[:-1], att.shape[:-1])
    n = n[0] if n else 1
    el = np.broadcast_to(np.asarray(elevation, dtype=float), (n,))
    az = np.broadcast_to(np.asarray(azimuth, dtype=float), (n,))
    q = None if quat is None else np.broadcast_to(np.asarray(quat, dtype=float), (n, 4))
    norm2 = np.sum(att * att, axis=-1, keepdims=True)
    with np.errstate(all="ignore"):
        att_ok = np.isfinite(att).all(axis=-1) & (np.abs(norm2[..., 0] - 1.0) <= 2e-3)
        att_use = np.where(att_ok[..., None], att, np.array([0.0, 0.0, 0.0, 1.0]))
        el_l, az_l, q_l, R = readings_to_level(el, az, q, att_use)
    est = _estimate_vec(method, np.broadcast_to(np.asarray(length, dtype=float), (n,)),
                        el_l, az_l, q_l, tension, p, nz, floor_depth)
    pos = np.einsum("nji,nj->ni", R, est.position)
    cov = np.einsum("nji,njk,nkl->nil", R, est.covariance, R)
    status = np.asarray(est.status).copy()
    # a tilt that cannot be used makes the reading unusable, never silently level
    bad = ~np.broadcast_to(att_ok, (n,))
    if bad.any():
        pos[bad] = np.nan
        cov[bad] = np.nan
        status[bad] = int(Status.BAD_REEL_ATTITUDE)
    if scalar_out:
        return Estimate(pos[0], cov[0], int(status[0]))
    return Estimate(pos, cov, status)


def _estimate_vec(method, length, elevation, azimuth, quat, tension, p, nz,
                  floor_depth=None) -> Estimate:
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; expected one of {METHODS}")
    arrays = [np.asarray(length, dtype=float), np.asarray(elevation, dtype=float),
              np.asarray(azimuth, dtype=float)]
    if tension is not None:
        arrays.append(np.asarray(tension, dtype=float))
    q = None
    if quat is not None:
        q = np.asarray(quat, dtype=float)
        if q.shape[-1:] != (4,):
            raise ValueError(f"quat_xyzw must have shape (4,) or (N, 4), got {q.shape}")
        arrays.append(q[..., 0])
    bshape = np.broadcast_shapes(*(a.shape for a in arrays))
    if len(bshape) > 1:
        raise ValueError(f"readings must be scalars or 1-D arrays, got shape {bshape}")
    scalar_out = bshape == ()
    n = 1 if scalar_out else bshape[0]
    L, th, ph = (np.ascontiguousarray(np.broadcast_to(a, (n,))) for a in arrays[:3])
    T = None if tension is None else np.ascontiguousarray(np.broadcast_to(arrays[3], (n,)))
    if q is not None:
        q = np.ascontiguousarray(np.broadcast_to(q, (n, 4)))
    fd = None if floor_depth is None else np.ascontiguousarray(
        np.broadcast_to(np.asarray(floor_depth, dtype=float), (n,)))
    # bad readings are expected: they get a status, not a floating-point warning
    with np.errstate(all="ignore"):
        if method == "catenary":
            pos, cov, st = catenary_vec(L, th, ph, q, T, p, nz, fd)
        elif method == "straight":
            pos, cov, st = straight_vec(L, th, ph, nz)
        else:
            if q is None:
                q = np.full((n, 4), np.nan)
            pos, cov, st = paper_vec(L, th, ph, q, p, nz)
    if scalar_out:
        return Estimate(pos[0], cov[0], int(st[0]))
    return Estimate(pos, cov, st)
