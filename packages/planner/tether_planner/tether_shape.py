"""Shape of a tether between two points: a catenary of given length, or a straight segment.

Pure numpy, vectorized over many tethers at once. Frames: any right-handed frame with z up
(the planner uses ``map``). All lengths in metres.

The catenary through ``p0`` (reel exit) and ``p1`` (UAV attachment) with arc length ``L`` lies
in the vertical plane through both points. With horizontal span ``h``, rise ``v = z1 - z0`` and
``A = h / (2 a)`` the shape parameter solves ``sinh(A) / A = sqrt(L^2 - v^2) / h``; the vertex sits
at horizontal distance ``s_m = h/2 - a atanh(v / L)`` from ``p0``. Points are returned uniformly
spaced in arc length, so a dense collision check of them has a known resolution ``L / (n - 1)``.

Degenerate input is handled, never crashes: a tether shorter than (or equal to) the chord is
returned straight and flagged ``taut``; a nearly vertical one uses a floored span ``MIN_SPAN``
(the U shape of a slack tether hanging below the higher point); non-finite input gives NaN
points and ``valid = False``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Smallest horizontal span used by the solver [m]; closer-to-vertical tethers use it.
MIN_SPAN = 1e-4
#: Relative slack ``L / chord - 1`` under which a tether is treated as straight.
TAUT_SLACK = 1e-9
_NEWTON_ITERATIONS = 80
_POLISH_ITERATIONS = 3


@dataclass(frozen=True)
class TetherShapes:
    """A batch of tether curves.

    Attributes:
        points: ``(K, n, 3)`` points from ``p0`` to ``p1`` along each tether [m], uniform in arc length.
        length: ``(K,)`` arc length of each tether [m] (the chord where ``taut``).
        taut: ``(K,)`` True where the requested length did not exceed the chord (straight shape).
        valid: ``(K,)`` False where input was non-finite or the solver could not represent the shape.
        lowest_z: ``(K,)`` lowest height of each curve [m].
    """

    points: NDArray[np.float64]
    length: NDArray[np.float64]
    taut: NDArray[np.bool_]
    valid: NDArray[np.bool_]
    lowest_z: NDArray[np.float64]


def solve_catenary_parameter(ratio: ArrayLike) -> NDArray[np.float64]:
    """Solve ``sinh(A) / A = ratio`` for ``A >= 0`` (vectorized).

    Args:
        ratio: values ``>= 1`` (``sqrt(L^2 - v^2) / h``, dimensionless). Values ``<= 1`` give 0.

    Returns:
        ``A`` (dimensionless); NaN where ``ratio`` is NaN.

    Newton's method on the convex increasing ``f(A) = ln(sinh A / A) - ln(ratio)`` started from an
    upper bound of the root converges monotonically, so a fixed iteration count is safe.
    """
    r = np.asarray(ratio, dtype=float)
    r_safe = np.where(np.isfinite(r) & (r > 1.0), r, 1.0 + 1e-12)
    x = np.log(r_safe - 1.0)
    a = np.interp(x, _TABLE_X, _TABLE_A)
    log_r = np.log(r_safe)
    for _ in range(_POLISH_ITERATIONS):
        a = np.maximum(a, 1e-12)
        f = _log_sinhc(a) - log_r
        df = np.where(a < 1e-4, a / 3.0, 1.0 / np.tanh(a) - 1.0 / a)
        a = a - f / np.maximum(df, 1e-300)
    a = np.where(r > 1.0, np.maximum(a, 0.0), 0.0)
    return np.where(np.isnan(r), np.nan, a)


def _newton_from_upper_bound(ratio: NDArray[np.float64]) -> NDArray[np.float64]:
    """Reference solver: Newton on the convex increasing ``f(A) = ln(sinh A / A) - ln(ratio)``.

    Started from an upper bound of the root it converges monotonically, so a fixed iteration count
    is safe. Used to build the lookup table that :func:`solve_catenary_parameter` polishes.
    """
    r = np.asarray(ratio, dtype=float)
    # Both are upper bounds of the root: sinh(A)/A >= 1 + A^2/6, and for B = 2 ln(2r) + 1,
    # sinh(B)/B >= e^B / (4B) >= r.
    a = np.minimum(np.sqrt(6.0 * (r - 1.0)), 2.0 * np.log(2.0 * r) + 1.0)
    log_r = np.log(r)
    for _ in range(_NEWTON_ITERATIONS):
        a = np.maximum(a, 1e-12)
        f = _log_sinhc(a) - log_r
        df = np.where(a < 1e-4, a / 3.0, 1.0 / np.tanh(a) - 1.0 / a)
        a = a - f / np.maximum(df, 1e-300)
    return a


def _log_sinhc(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """``ln(sinh(a) / a)`` for ``a > 0``, stable for small and large ``a``."""
    small = a < 1e-3
    a_big = np.where(small, 1.0, a)
    big = a_big + np.log1p(-np.exp(-2.0 * a_big)) - np.log(2.0) - np.log(a_big)
    a2 = a * a
    series = a2 / 6.0 - a2 * a2 / 180.0
    return np.where(small, series, big)


def straight_shapes(p0: ArrayLike, p1: ArrayLike, n: int) -> TetherShapes:
    """Straight tethers from ``p0`` to ``p1``.

    Args:
        p0: ``(K, 3)`` or ``(3,)`` start points [m].
        p1: ``(K, 3)`` or ``(3,)`` end points [m].
        n: points per tether (>= 2).
    """
    p0a, p1a = _pair(p0, p1)
    n = max(int(n), 2)
    t = np.linspace(0.0, 1.0, n)
    pts = p0a[:, None, :] + (p1a - p0a)[:, None, :] * t[None, :, None]
    chord = np.linalg.norm(p1a - p0a, axis=1)
    valid = np.isfinite(pts).all(axis=(1, 2))
    return TetherShapes(points=pts, length=chord, taut=np.ones(len(chord), bool), valid=valid,
                        lowest_z=np.minimum(p0a[:, 2], p1a[:, 2]))


def _fit_catenaries(d: np.ndarray, chord: np.ndarray, lengths: np.ndarray, taut: np.ndarray):
    """The catenaries of arc ``lengths`` [m] between end points ``d`` apart ((K, 3) [m], chord
    ``chord``): horizontal span ``h_true`` and ``h`` (at least ``MIN_SPAN``), rise ``v``, the length
    used ``L`` (just over the chord where ``taut``), catenary parameter ``a`` [m], the vertex's
    horizontal offset from the first end ``s_m`` [m] and ``cosh(s_m / a)``. Call inside
    ``np.seterr(all="ignore")``."""
    h_true = np.hypot(d[:, 0], d[:, 1])
    h = np.maximum(h_true, MIN_SPAN)
    v = d[:, 2]
    L = np.where(taut, chord * (1.0 + 1e-6) + 1e-9, lengths)
    A = np.maximum(solve_catenary_parameter(np.sqrt(np.maximum(L * L - v * v, 0.0)) / h), 1e-12)
    a = h / (2.0 * A)
    s_m = h / 2.0 - a * np.arctanh(np.clip(v / L, -1.0 + 1e-15, 1.0 - 1e-15))
    return h_true, h, v, L, a, s_m, np.cosh(s_m / a)


def catenary_shapes(p0: ArrayLike, p1: ArrayLike, length: ArrayLike, n: int) -> TetherShapes:
    """Catenaries of arc length ``length`` from ``p0`` to ``p1``, sampled at ``n`` points each.

    Args:
        p0: ``(K, 3)`` or ``(3,)`` reel exit points [m].
        p1: ``(K, 3)`` or ``(3,)`` UAV attachment points [m].
        length: ``(K,)`` or scalar tether arc lengths [m]; where ``length <= chord`` the tether is
            straight (``taut`` set, ``length`` reported as the chord).
        n: points per tether (>= 2).

    Returns:
        :class:`TetherShapes` with points uniform in arc length.
    """
    p0a, p1a = _pair(p0, p1)
    k = p0a.shape[0]
    n = max(int(n), 2)
    lengths = np.broadcast_to(np.asarray(length, dtype=float), (k,))
    if k == 1:
        one = _catenary_one(p0a[0], p1a[0], float(lengths[0]), n)
        if one is not None:
            return one
    d = p1a - p0a
    chord = np.sqrt((d * d).sum(axis=1))
    finite = np.isfinite(chord) & np.isfinite(lengths)
    taut = ~(lengths > chord * (1.0 + TAUT_SLACK))
    t = _unit_grid(n)
    if taut.all():
        out = straight_shapes(p0a, p1a, n)
        return TetherShapes(out.points, out.length, taut, out.valid & finite, out.lowest_z)
    old = np.seterr(all="ignore")
    try:
        h_true, h, v, L, a, s_m, cm = _fit_catenaries(d, chord, lengths, taut)
        # arc length measured from the vertex; the curve runs from sigma0 to sigma0 + L
        sigma = a * np.sinh(-s_m / a)
        sigma = sigma[:, None] + L[:, None] * t[None, :]
        ac = a[:, None]
        sa = sigma / ac
        s = (s_m[:, None] + ac * np.arcsinh(sa)) * (h_true / h)[:, None]
        z = ac * (np.sqrt(1.0 + sa * sa) - cm[:, None])
        safe_h = np.where(h_true > 0, h_true, 1.0)
        ux = np.where(h_true > 0, d[:, 0] / safe_h, 1.0)
        uy = np.where(h_true > 0, d[:, 1] / safe_h, 0.0)
        pts = np.empty((k, n, 3))
        pts[:, :, 0] = p0a[:, None, 0] + ux[:, None] * s
        pts[:, :, 1] = p0a[:, None, 1] + uy[:, None] * s
        pts[:, :, 2] = p0a[:, None, 2] + z
        pts[:, -1, :] = p1a
        pts[:, 0, :] = p0a
        inside = (s_m > 0) & (s_m < h)
        lowest = np.where(inside, p0a[:, 2] + a * (1.0 - cm), np.minimum(p0a[:, 2], p1a[:, 2]))
    finally:
        np.seterr(**old)
    if taut.any():
        st = p0a[:, None, :] + d[:, None, :] * t[None, :, None]
        pts = np.where(taut[:, None, None], st, pts)
        lowest = np.where(taut, np.minimum(p0a[:, 2], p1a[:, 2]), lowest)
    out_len = np.where(taut, chord, lengths)
    valid = finite & np.isfinite(pts).all(axis=(1, 2)) & np.isfinite(lowest)
    if not valid.all():
        pts = np.where(valid[:, None, None], pts, np.nan)
    return TetherShapes(points=pts, length=out_len, taut=taut, valid=valid, lowest_z=lowest)


def _solve_one(r: float) -> float:
    """Scalar ``sinh(A) / A = r`` by Newton from an upper bound (see :func:`solve_catenary_parameter`)."""
    a = min(math.sqrt(6.0 * (r - 1.0)), 2.0 * math.log(2.0 * r) + 1.0)
    log_r = math.log(r)
    for _ in range(_NEWTON_ITERATIONS):
        a = max(a, 1e-12)
        if a < 1e-3:
            a2 = a * a
            f = a2 / 6.0 - a2 * a2 / 180.0 - log_r
        else:
            f = a + math.log1p(-math.exp(-2.0 * a)) - math.log(2.0) - math.log(a) - log_r
        df = a / 3.0 if a < 1e-4 else 1.0 / math.tanh(a) - 1.0 / a
        step = f / max(df, 1e-300)
        a -= step
        if abs(step) <= 1e-14 * max(a, 1.0):
            break
    return max(a, 0.0)


def _catenary_one(p0: NDArray[np.float64], p1: NDArray[np.float64], length: float, n: int) -> TetherShapes | None:
    """Fast path for one tether (scalar set-up, numpy only for the points); None defers to the batch code."""
    dx, dy, dz = (float(p1[0] - p0[0]), float(p1[1] - p0[1]), float(p1[2] - p0[2]))
    chord = math.sqrt(dx * dx + dy * dy + dz * dz)
    if not (math.isfinite(chord) and math.isfinite(length)) or not length > chord * (1.0 + TAUT_SLACK):
        return None
    h_true = math.hypot(dx, dy)
    h = max(h_true, MIN_SPAN)
    L = length
    try:
        A = max(_solve_one(math.sqrt(max(L * L - dz * dz, 0.0)) / h), 1e-12)
        a = h / (2.0 * A)
        s_m = h / 2.0 - a * math.atanh(min(max(dz / L, -1.0 + 1e-15), 1.0 - 1e-15))
        cm = math.cosh(s_m / a)
        sigma0 = a * math.sinh(-s_m / a)
    except (OverflowError, ValueError):
        return None
    sa = (sigma0 + L * _unit_grid(n)) / a
    s = (s_m + a * np.arcsinh(sa)) * (h_true / h)
    z = a * (np.sqrt(1.0 + sa * sa) - cm)
    ux, uy = (dx / h_true, dy / h_true) if h_true > 0 else (1.0, 0.0)
    pts = np.empty((1, n, 3))
    pts[0, :, 0] = p0[0] + ux * s
    pts[0, :, 1] = p0[1] + uy * s
    pts[0, :, 2] = p0[2] + z
    pts[0, -1] = p1
    pts[0, 0] = p0
    lowest = p0[2] + a * (1.0 - cm) if 0.0 < s_m < h else min(p0[2], p1[2])
    if not (np.isfinite(pts).all() and math.isfinite(lowest)):
        return None
    return TetherShapes(points=pts, length=np.array([L]), taut=np.array([False]), valid=np.array([True]),
                        lowest_z=np.array([float(lowest)]))


_GRIDS: dict[int, NDArray[np.float64]] = {}


def _unit_grid(n: int) -> NDArray[np.float64]:
    grid = _GRIDS.get(n)
    if grid is None:
        grid = np.linspace(0.0, 1.0, n)
        if len(_GRIDS) < 512:
            _GRIDS[n] = grid
    return grid


# Lookup table of the root over x = ln(ratio - 1), polished by Newton steps at run time.
_TABLE_X = np.linspace(-30.0, 32.0, 4000)
_TABLE_A = _newton_from_upper_bound(1.0 + np.exp(_TABLE_X))


def polyline_length(points: ArrayLike, scratch: "Scratch | None" = None) -> NDArray[np.float64]:
    """Length of each polyline in ``(K, n, 3)`` points [m] (for checks of a shape's arc length).

    Summed one coordinate at a time (``dx^2 + dy^2 + dz^2`` per segment, in that order), which reads
    each coordinate's block contiguously when ``points`` is a coordinate-major view (as
    :func:`catenary_polylines` returns); ``scratch`` (a :class:`Scratch`) holds the work arrays.
    """
    p = np.asarray(points, dtype=float)
    if p.shape[-1] == 0 or p.shape[-2] < 2:
        return np.zeros(p.shape[:-2])
    seg = p.shape[:-2] + (p.shape[-2] - 1,)
    acc = np.empty(seg) if scratch is None else scratch.get("poly_acc", seg)
    d = np.empty(seg) if scratch is None else scratch.get("poly_d", seg)
    for i in range(p.shape[-1]):
        c = p[..., i]
        np.subtract(c[..., 1:], c[..., :-1], out=acc if i == 0 else d)
        if i == 0:
            acc *= acc
        else:
            d *= d
            acc += d
    np.sqrt(acc, out=acc)
    return acc.sum(axis=-1)


def _pair(p0: ArrayLike, p1: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    a = np.atleast_2d(np.asarray(p0, dtype=float))
    b = np.atleast_2d(np.asarray(p1, dtype=float))
    if a.shape[-1] != 3 or b.shape[-1] != 3:
        raise ValueError(f"tether end points must have 3 coordinates, got shapes {a.shape} and {b.shape}")
    a, b = np.broadcast_arrays(a, b)
    return np.ascontiguousarray(a), np.ascontiguousarray(b)


def lowest_bound(p0: NDArray[np.float64], p1: NDArray[np.float64], length: NDArray[np.float64]) -> NDArray[np.float64]:
    """A lower bound of the lowest height [m] of any curve of arc length ``length`` from ``p0`` to
    ``p1`` (``(K, 3)``, ``(K, 3)``, ``(K,)``), without solving the catenary.

    Every point ``x`` of such a curve has ``|x - p0| + |x - p1| <= length``, so the curve lies in
    the prolate spheroid with foci ``p0``, ``p1`` and major axis ``length``; this is the lowest
    point of that spheroid. NaN for non-finite input.
    """
    d = p1 - p0
    chord2 = (d * d).sum(axis=1)
    half_major = 0.5 * np.maximum(length, np.sqrt(chord2))
    minor2 = np.maximum(half_major * half_major - 0.25 * chord2, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        wz2 = np.where(chord2 > 0, d[:, 2] * d[:, 2] / chord2, 0.0)
    return 0.5 * (p0[:, 2] + p1[:, 2]) - np.sqrt(half_major * half_major * wz2 + minor2 * (1.0 - wz2))


@dataclass(frozen=True)
class ArcBounds:
    """Enclosure of tethers by ``m - 1`` sub-arcs between ``m`` coarse points (see :func:`arc_bounds`).

    Attributes:
        a_xy, b_xy: ``(K * (m - 1), 2)`` plan-view ends of each sub-arc [m] (tether-major order).
        a3, b3: ``(K * (m - 1), 3)`` the sub-arcs' end points [m] (each sub-arc lies below this chord).
        z_lo, z_hi: ``(K * (m - 1),)`` height range of each sub-arc [m].
        lowest_z: ``(K,)`` lowest height of each curve [m] (as :func:`catenary_shapes`).
        ok: ``(K,)`` False where the shape is not valid (such tethers must be sampled).
    """

    a_xy: NDArray[np.float64]
    b_xy: NDArray[np.float64]
    a3: NDArray[np.float64]
    b3: NDArray[np.float64]
    z_lo: NDArray[np.float64]
    z_hi: NDArray[np.float64]
    lowest_z: NDArray[np.float64]
    ok: NDArray[np.bool_]


def arc_bounds(p0: NDArray[np.float64], p1: NDArray[np.float64], length: NDArray[np.float64] | None,
               m: int = 9) -> ArcBounds:
    """Enclose each tether ``p0 -> p1`` (``(K, 3)``; arc length ``length``, None for straight) by the
    ``m - 1`` sub-arcs between ``m`` points uniform in arc length.

    A catenary is convex in height along its arc and monotone in plan position, so a sub-arc that
    does not hold the vertex lies in the vertical strip over the plan segment between its end points,
    between their heights; the vertex lies in one of the two sub-arcs next to the lowest coarse point,
    whose strips are extended down to the curve's lowest height; every sub-arc lies below its chord.
    The sampled points of the dense check lie on these sub-arcs.
    """
    shapes = straight_shapes(p0, p1, m) if length is None else catenary_shapes(p0, p1, length, m)
    pts = shapes.points
    k = pts.shape[0]
    z = pts[:, :, 2]
    z_lo = np.minimum(z[:, :-1], z[:, 1:])
    z_hi = np.maximum(z[:, :-1], z[:, 1:])
    if length is not None:
        j = np.argmin(np.where(np.isfinite(z), z, np.inf), axis=1)
        rows = np.arange(k)
        low = shapes.lowest_z
        z_lo[rows, np.maximum(j - 1, 0)] = np.minimum(z_lo[rows, np.maximum(j - 1, 0)], low)
        z_lo[rows, np.minimum(j, m - 2)] = np.minimum(z_lo[rows, np.minimum(j, m - 2)], low)
    a3 = pts[:, :-1].reshape(-1, 3)
    b3 = pts[:, 1:].reshape(-1, 3)
    return ArcBounds(a_xy=a3[:, :2], b_xy=b3[:, :2], a3=a3, b3=b3, z_lo=z_lo.reshape(-1), z_hi=z_hi.reshape(-1), lowest_z=shapes.lowest_z,
                     ok=shapes.valid & np.isfinite(shapes.lowest_z))


class Scratch:
    """Work arrays reused across calls of the same batch computation (the dense re-check's batches).

    Large fresh temporaries cost more than the arithmetic done on them (each call touches new pages);
    :meth:`get` hands out views of buffers kept between calls and grown when a call needs more. An
    array from :meth:`get` is valid until the next request of the same name.
    """

    def __init__(self) -> None:
        self._buffers: dict[str, NDArray] = {}

    def get(self, name: str, shape: tuple[int, ...], dtype: type = np.float64) -> NDArray:
        """An uninitialised array of ``shape`` and ``dtype`` stored under ``name``."""
        size = math.prod(shape)
        buf = self._buffers.get(name)
        if buf is None or buf.dtype != np.dtype(dtype) or buf.size < size:
            grown = size if buf is None or buf.dtype != np.dtype(dtype) else max(size, buf.size + buf.size // 4)
            buf = self._buffers[name] = np.empty(grown, dtype=dtype)
        return buf[:size].reshape(shape)


def _arcsinh_with_root(x: NDArray[np.float64], root: NDArray[np.float64], scratch: Scratch,
                       out: NDArray[np.float64]) -> NDArray[np.float64]:
    """``arcsinh(x)`` (dimensionless) into ``out``, given ``root = sqrt(1 + x^2)``: within 2 ulp of
    ``np.arcsinh`` and several times faster (one vectorised ``log`` instead of the scalar ``asinh``).

    ``arcsinh|x| = log1p(w)`` with ``w = |x| + x^2 / (1 + root)`` (exact algebra, no cancellation), and
    ``log1p(w) = log(u) * w / (u - 1)`` with ``u = 1 + w`` rounded (Goldberg's formula, accurate to a few
    ulp), ``w`` itself where ``u`` rounds to 1. Meant for finite ``root`` (elsewhere the caller's
    curve is not finite either). Call inside ``np.seterr(all="ignore")``.
    """
    y = np.abs(x, out=scratch.get("asinh_y", x.shape))
    w = np.multiply(y, y, out=scratch.get("asinh_w", x.shape))
    u = np.add(root, 1.0, out=scratch.get("asinh_u", x.shape))
    w /= u
    w += y
    np.add(w, 1.0, out=u)
    np.log(u, out=out)
    u -= 1.0
    tiny = np.equal(u, 0.0, out=scratch.get("asinh_tiny", x.shape, np.bool_))   # log1p(w) = w there
    np.divide(w, u, out=u)                                  # w / (u - 1): 1 up to rounding
    out *= u
    if tiny.any():
        np.copyto(out, w, where=tiny)
    return np.copysign(out, x, out=out)


def catenary_polylines(p0: ArrayLike, p1: ArrayLike, length: ArrayLike, n: int,
                       scratch: Scratch | None = None) -> TetherShapes:
    """Catenaries like :func:`catenary_shapes` (``n`` points uniform in arc length), with the lowest
    point (the vertex) inserted in order as one more point: ``(K, n + 1, 3)`` points.

    A slack tether between nearly vertically aligned ends hangs in a U whose bottom is a fold far
    sharper than any sampling step; uniform samples cut that fold off, so their polyline is shorter
    than the curve by up to twice the sample spacing. With the vertex a sample, every sub-arc between
    consecutive points is monotone in height and in plan position, and the polyline falls short of the
    arc length only by curvature terms (a fraction of a millimetre on the fold, whose radius of
    curvature is the catenary parameter). Used by the dense re-check for the length test and the
    floor and box tests. Where the vertex is not inside the curve (monotone tethers) or the tether is
    taut, the extra point duplicates the start.

    The points are a coordinate-major view (``points[..., i]`` is one contiguous ``(K, n + 1)``
    block per coordinate), which the re-check's per-coordinate passes read contiguously.

    Args:
        p0, p1: ``(K, 3)`` or ``(3,)`` end points [m].
        length: ``(K,)`` or scalar arc lengths [m].
        n: uniform points per tether (>= 2), before the vertex is added.
        scratch: work arrays to reuse across calls (the points then live in it and are overwritten
            by the next call with the same ``scratch``); None: fresh arrays.
    """
    p0a, p1a = _pair(p0, p1)
    k = p0a.shape[0]
    n = max(int(n), 2)
    own = scratch is None
    scratch = Scratch() if own else scratch
    lengths = np.broadcast_to(np.asarray(length, dtype=float), (k,))
    d = p1a - p0a
    chord = np.sqrt((d * d).sum(axis=1))
    finite = np.isfinite(chord) & np.isfinite(lengths)
    taut = ~(lengths > chord * (1.0 + TAUT_SLACK))
    t = _unit_grid(n)
    shape = (k, n + 1)
    old = np.seterr(all="ignore")
    try:
        h_true, h, v, L, a, s_m, cm = _fit_catenaries(d, chord, lengths, taut)
        sigma0 = a * np.sinh(-s_m / a)                      # arc position of p0 from the vertex
        inside = (s_m > 0) & (s_m < h) & ~taut
        f_v = np.where(inside, -sigma0 / L, 0.0)            # arc fraction of the vertex
        # the vertex goes after the j uniform fractions not above it (j >= 1: p0 stays first)
        j = np.clip(np.floor(f_v * (n - 1)).astype(np.int64) + 1, 1, n)
        col = np.arange(n + 1)
        tt = np.concatenate([t, [1.0]])
        frac = scratch.get("frac", shape)
        frac[...] = tt[None, :]
        after = np.greater_equal(col[None, :], j[:, None], out=scratch.get("after", shape, np.bool_))
        np.copyto(frac, tt[np.maximum(col - 1, 0)][None, :], where=after)
        frac[np.arange(k), j] = f_v
        # sa = (sigma0 + L frac) / a, in place
        sa = frac
        sa *= (L / a)[:, None]
        sa += (sigma0 / a)[:, None]
        # coordinate-major storage: each coordinate is one contiguous (K, n + 1) block
        coords = np.empty((3,) + shape) if own else scratch.get("coords", (3,) + shape)
        root = np.multiply(sa, sa, out=scratch.get("root", shape))   # sqrt(1 + sa^2): z and arcsinh
        root += 1.0
        np.sqrt(root, out=root)
        z = np.subtract(root, cm[:, None], out=coords[2])
        z *= a[:, None]
        z += p0a[:, None, 2]
        s = _arcsinh_with_root(sa, root, scratch, out=root)
        s *= a[:, None]
        s += s_m[:, None]
        s *= (h_true / h)[:, None]
        safe_h = np.where(h_true > 0, h_true, 1.0)
        ux = np.where(h_true > 0, d[:, 0] / safe_h, 1.0)
        uy = np.where(h_true > 0, d[:, 1] / safe_h, 0.0)
        np.multiply(ux[:, None], s, out=coords[0])
        coords[0] += p0a[:, None, 0]
        np.multiply(uy[:, None], s, out=coords[1])
        coords[1] += p0a[:, None, 1]
        pts = coords.transpose(1, 2, 0)                     # (K, n + 1, 3) view
        lowest = np.where(inside, p0a[:, 2] + a * (1.0 - cm), np.minimum(p0a[:, 2], p1a[:, 2]))
        if taut.any():
            rows = np.flatnonzero(taut)
            pts[rows] = p0a[rows, None, :] + d[rows, None, :] * tt[None, :, None]
        pts[:, -1, :] = p1a
        pts[:, 0, :] = p0a
    finally:
        np.seterr(**old)
    out_len = np.where(taut, chord, lengths)
    valid = finite & np.isfinite(lowest)
    fin = scratch.get("after", shape, np.bool_)
    for c in coords:
        valid &= np.isfinite(c, out=fin).all(axis=1)
    if not valid.all():
        coords[:, ~valid, :] = np.nan
    return TetherShapes(points=pts, length=out_len, taut=taut, valid=valid, lowest_z=lowest)
