"""Validity of marsupial team states and motions: UGV footprint, reel mount, UAV sphere, tether rules.

:class:`TeamChecker` decides whether states (UGV pose ``x, y, yaw`` + UAV position ``x, y, z``, ``map``
frame) and straight motions between them are valid, vectorized over many states. It is the single
source of truth for the OMPL validity checker and motion validator (:mod:`tether_planner.ompl_setup`);
the independent dense re-check lives in :mod:`tether_planner.revalidate`. Options (units, defaults)
are in :mod:`tether_planner.options`; the conservative tether enclosures in
:mod:`tether_planner.enclosures`.

Validity rules of a state (tether-aware):
  1. UGV footprint (``length x width``, extruded to ``height``) grown by ``UgvModel.clearance``
     inside the world bounds (x-y) and overlapping no box.
  2. UAV sphere of radius ``UavModel.radius + UavModel.clearance`` inside the bounds, off the
     floor, clear of every box and of the UGV body.
  3. Tether from the reel (UGV pose composed with ``UgvModel.reel_offset``) to the UAV, of length
     ``tether_length(chord)`` (the slack rule ``max(min_length, chord * (1 + slack))`` capped at
     ``max_length``: :meth:`TeamChecker.tether_lengths`), with ``chord <= max_length``; its curve (catenary, or straight with ``model="straight"``),
     sampled every ``TetherOptions.resolution`` metres, clear of every box by
     ``TetherOptions.clearance`` and not below ``TetherOptions.ground_margin`` above the floor.
Tether-unaware (baseline) checking applies only rules 1 and 2.

With ``TetherOptions.length_rule = "planned"`` a state may carry its own paid-out length ``L`` [m]
(the ``lengths`` / ``length_a``, ``length_b`` arguments; :mod:`tether_planner.length_variable`): rule 3
then uses that length, and ``L`` below ``max(chord, min_length)`` is ``Reason.TETHER_TOO_SHORT``; along
a motion ``L`` is interpolated linearly and its change is limited by ``TetherOptions.payout_rate``
times the motion's duration. Without lengths every method keeps its rule-based answer.

A motion is checked at interpolated states no farther apart than ``motion_resolution`` metres for
any point of the robots (UAV, reel, footprint corners), so the swept tether surface is sampled on a
grid no coarser than ``max(motion_resolution, TetherOptions.resolution)``: a thin obstacle between
two valid states is caught when that is at most twice the tether clearance.

The checks give the answers of the dense reference (:meth:`TeamChecker.tether_reasons_dense`,
:meth:`TeamChecker.motion_valid_dense`: every state, every box, every sampled tether point) but skip
work that cannot change them: a tether (or a robot's sweep along a motion) is first enclosed in
simple shapes whose distance to each box is bounded from below, and only what an enclosure cannot
clear by ``BOUND_MARGIN`` is sampled and tested exactly.
"""

from __future__ import annotations

import math
from enum import IntEnum

import numpy as np
from marsupial_core import transforms as tf
from numpy.typing import ArrayLike, NDArray

from tether_planner.enclosures import ARC_POINTS, BOUND_MARGIN, screen_tethers
from tether_planner.geometry import BoxSet, footprint_corners, in_bounds
from tether_planner.length_variable import LENGTH_TOLERANCE, motion_duration, payout_ok
from tether_planner.options import TeamModel, TetherOptions, UavModel, UgvModel
from tether_planner.tether_shape import TetherShapes, catenary_shapes, straight_shapes
from tether_planner.world import World

__all__ = ["ARC_POINTS", "BOUND_MARGIN", "REASON_TEXT", "Reason", "TeamChecker", "TeamModel", "TetherOptions",
           "UavModel", "UgvModel", "interpolate_states", "wrap_angle"]


class Reason(IntEnum):
    """Why a state is invalid (0 = valid)."""

    OK = 0
    NOT_FINITE = 1
    UGV_OUT_OF_BOUNDS = 2
    UGV_COLLISION = 3
    UAV_OUT_OF_BOUNDS = 4
    UAV_COLLISION = 5
    UAV_HITS_UGV = 6
    TETHER_TOO_LONG = 7
    TETHER_COLLISION = 8
    TETHER_BELOW_FLOOR = 9
    TETHER_SHAPE = 10
    TETHER_TOO_SHORT = 11


REASON_TEXT = {
    Reason.OK: "valid",
    Reason.NOT_FINITE: "state is not finite (NaN or inf)",
    Reason.UGV_OUT_OF_BOUNDS: "UGV footprint outside the world bounds",
    Reason.UGV_COLLISION: "UGV footprint in collision",
    Reason.UAV_OUT_OF_BOUNDS: "UAV outside the world bounds",
    Reason.UAV_COLLISION: "UAV in collision",
    Reason.UAV_HITS_UGV: "UAV inside the UGV body",
    Reason.TETHER_TOO_LONG: "out of tether reach (needed length exceeds the maximum paid-out length)",
    Reason.TETHER_COLLISION: "tether in collision",
    Reason.TETHER_BELOW_FLOOR: "tether would sag onto the floor",
    Reason.TETHER_SHAPE: "tether shape cannot be computed",
    Reason.TETHER_TOO_SHORT: "planned tether length shorter than the reel-UAV distance (or than the shortest "
                             "paid-out length)",
}


def wrap_angle(a: ArrayLike) -> NDArray[np.float64]:
    """Angles wrapped to ``[-pi, pi)`` [rad], always as an array (``marsupial_core.transforms``)."""
    return np.asarray(tf.wrap_angle(np.asarray(a, dtype=float)), dtype=float)


def interpolate_states(ugv_a: ArrayLike, uav_a: ArrayLike, ugv_b: ArrayLike, uav_b: ArrayLike,
                       t: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """States along the straight motion ``a -> b`` at fractions ``t`` (as OMPL interpolates SE(2) x R^3).

    Args:
        ugv_a, ugv_b: ``(3,)`` UGV poses ``x, y, yaw`` [m, rad]; yaw takes the shorter way round.
        uav_a, uav_b: ``(3,)`` UAV positions [m].
        t: ``(K,)`` fractions in ``[0, 1]``.

    Returns:
        ``(K, 3)`` UGV poses and ``(K, 3)`` UAV positions.
    """
    t = np.asarray(t, dtype=float)[:, None]
    ga, gb = np.asarray(ugv_a, dtype=float), np.asarray(ugv_b, dtype=float)
    ua, ub = np.asarray(uav_a, dtype=float), np.asarray(uav_b, dtype=float)
    dyaw = wrap_angle(gb[2] - ga[2])
    ugv = np.empty((t.shape[0], 3))
    ugv[:, :2] = ga[None, :2] + (gb[:2] - ga[:2])[None, :] * t
    ugv[:, 2] = wrap_angle(ga[2] + dyaw * t[:, 0])
    uav = ua[None, :] + (ub - ua)[None, :] * t
    return ugv, uav


class TeamChecker:
    """Validity of team states and motions in one world (see the module docstring for the rules).

    Args:
        world: the scene (boxes and bounds from the world file).
        model: robots and tether.
        tether_aware: False for the baseline, which ignores the tether entirely.
        check_ugv: False when the UGV is parked (UAV-only problems): its footprint is then not
            re-checked at every state.
    """

    def __init__(self, world: World, model: TeamModel | None = None, tether_aware: bool = True,
                 check_ugv: bool = True) -> None:
        self.world = world
        self.model = model or TeamModel()
        self.tether_aware = tether_aware
        self.check_ugv = check_ugv
        self.boxes = BoxSet.from_world(world)
        self.bounds_min = np.asarray(world.bounds_min, dtype=float)
        self.bounds_max = np.asarray(world.bounds_max, dtype=float)
        self._offset = np.asarray(self.model.ugv.reel_offset, dtype=float)
        ug = self.model.ugv
        # conservative shortcuts (see _cheap_motion_valid): the boxes a UGV body can touch at all (same
        # z test as BoxSet.footprints_clear), the reach of its grown footprint, of its plain body
        zlo = self.boxes.centers[:, 2] - self.boxes.half[:, 2]
        zhi = self.boxes.centers[:, 2] + self.boxes.half[:, 2]
        self._ugv_mask = ~((zhi < -ug.clearance) | (zlo > ug.height + ug.clearance))
        self._ugv_reach = math.hypot(ug.length / 2 + ug.clearance, ug.width / 2 + ug.clearance)
        self._body_reach = math.hypot(ug.length / 2, ug.width / 2)
        self._r_uav = self.model.uav.radius + self.model.uav.clearance
        self._step_radius = max(self._ugv_reach, math.hypot(ug.reel_offset[0], ug.reel_offset[1]))

    # --- geometry of the team ---------------------------------------------------------------
    def reel_positions(self, ugv: ArrayLike) -> NDArray[np.float64]:
        """``(K, 3)`` reel exit points in ``map`` [m] for UGV poses ``(K, 3)`` ``x, y, yaw``."""
        g = np.atleast_2d(np.asarray(ugv, dtype=float))
        c, s = np.cos(g[:, 2]), np.sin(g[:, 2])
        ox, oy, oz = self._offset
        out = np.empty((g.shape[0], 3))
        out[:, 0] = g[:, 0] + c * ox - s * oy
        out[:, 1] = g[:, 1] + s * ox + c * oy
        out[:, 2] = oz
        return out

    def tether_lengths(self, reel: ArrayLike, uav: ArrayLike) -> NDArray[np.float64]:
        """Planned paid-out length [m] by the slack rule ``max(min_length, chord * (1 + slack))``,
        capped at ``max_length`` while the chord is within it (the tether gets tauter near full reach,
        so the reach is the whole ``max_length``, not ``max_length / (1 + slack)``); beyond, the rule's
        length, which exceeds the maximum (out of reach). With ``length_rule="tapered"`` the slack is
        ``slack * (1 - chord / max_length)`` instead (see :class:`~tether_planner.options.TetherOptions`).
        With ``length_rule="planned"`` this is the default length of a state that has none of its own
        (the ``slack`` rule's).

        Args:
            reel: ``(K, 3)`` reel exit points [m]; uav: ``(K, 3)`` UAV positions [m].
        """
        t = self.model.tether
        chord = np.linalg.norm(np.atleast_2d(uav) - np.atleast_2d(reel), axis=1)
        if t.model == "straight":
            return np.maximum(chord, t.min_length)
        rule = np.maximum(chord * (1.0 + t.slack), t.min_length)
        if t.length_rule == "tapered":
            tapered = np.maximum(chord * (1.0 + t.slack * (1.0 - chord / t.max_length)), t.min_length)
            return np.where(chord <= t.max_length, np.minimum(tapered, t.max_length), rule)
        return np.where(chord <= t.max_length, np.minimum(rule, t.max_length), rule)

    def tether_shapes(self, reel: ArrayLike, uav: ArrayLike, resolution: float | None = None,
                      lengths: ArrayLike | None = None) -> TetherShapes:
        """Tether curves from ``reel`` to ``uav`` (``(K, 3)`` each) at the planned lengths.

        Args:
            resolution: spacing of the returned points [m] (default ``TetherOptions.resolution``).
            lengths: override the slack rule with explicit lengths [m].
        """
        t = self.model.tether
        res = t.resolution if resolution is None else resolution
        L = self.tether_lengths(reel, uav) if lengths is None else np.asarray(lengths, dtype=float)
        finite_L = L[np.isfinite(L)]
        longest = float(finite_L.max()) if finite_L.size else 0.0
        n = int(min(max(2, math.ceil(longest / res) + 1), t.max_points))
        if t.model == "straight":
            return straight_shapes(reel, uav, n)
        return catenary_shapes(reel, uav, L, n)

    # --- state validity ---------------------------------------------------------------------
    def reasons(self, ugv: ArrayLike, uav: ArrayLike, with_tether: bool | None = None,
                lengths: ArrayLike | None = None) -> NDArray[np.int_]:
        """Per-state :class:`Reason` code (0 = valid), first failing rule wins.

        Args:
            ugv: ``(K, 3)`` or ``(3,)`` UGV poses ``x, y, yaw`` [m, rad].
            uav: ``(K, 3)`` or ``(3,)`` UAV positions [m].
            with_tether: check the tether rules (default: ``tether_aware``).
            lengths: ``(K,)`` (or one) paid-out tether lengths [m] of the states (the planned length
                variable); None: the length rule's.
        """
        g = np.atleast_2d(np.asarray(ugv, dtype=float))
        u = np.atleast_2d(np.asarray(uav, dtype=float))
        g, u = np.broadcast_arrays(g, u)
        k = g.shape[0]
        L = None if lengths is None else self._as_lengths(lengths, k)
        code = np.zeros(k, dtype=int)

        def mark(mask: NDArray[np.bool_], reason: Reason) -> None:
            code[(code == 0) & mask] = int(reason)

        finite = np.isfinite(g).all(axis=1) & np.isfinite(u).all(axis=1)
        mark(~finite, Reason.NOT_FINITE)
        g = np.where(finite[:, None], g, 0.0)
        u = np.where(finite[:, None], u, 0.0)
        m = self.model
        if self.check_ugv:
            corners = footprint_corners(g, m.ugv.length + 2 * m.ugv.clearance, m.ugv.width + 2 * m.ugv.clearance)
            mark(~in_bounds(corners, self.bounds_min[:2], self.bounds_max[:2]).all(axis=1), Reason.UGV_OUT_OF_BOUNDS)
            mark(~self.boxes.footprints_clear(g, m.ugv.length, m.ugv.width, m.ugv.height, m.ugv.clearance),
                 Reason.UGV_COLLISION)
        r_uav = m.uav.radius + m.uav.clearance
        mark(~in_bounds(u, self.bounds_min, self.bounds_max, r_uav), Reason.UAV_OUT_OF_BOUNDS)
        mark(~self.boxes.points_clear(u, r_uav), Reason.UAV_COLLISION)
        mark(self._uav_hits_ugv(g, u, r_uav), Reason.UAV_HITS_UGV)
        if not (self.tether_aware if with_tether is None else with_tether):
            return code
        todo = np.flatnonzero(code == 0)
        if todo.size:
            code[todo] = self.tether_reasons(g[todo], u[todo], lengths=None if L is None else L[todo])
        return code

    @staticmethod
    def _as_lengths(lengths: ArrayLike, k: int) -> NDArray[np.float64]:
        """``(k,)`` float copy of ``lengths`` [m] (one value is repeated); ValueError on another size."""
        L = np.asarray(lengths, dtype=float).reshape(-1)
        if L.size == 1:
            return np.full(k, float(L[0]))
        if L.size != k:
            raise ValueError(f"lengths: expected 1 or {k} tether lengths, got {L.size}")
        return L.copy()

    def tether_reasons(self, ugv: NDArray[np.float64], uav: NDArray[np.float64],
                       lengths: ArrayLike | None = None) -> NDArray[np.int_]:
        """Tether rules only (reach, shape, floor, collision) for ``(K, 3)`` UGV poses and UAV positions
        [m, rad], with the states' own lengths ``lengths`` [m] (``(K,)``, planned) or the rule's (None).

        Same codes as :meth:`tether_reasons_dense`; see :meth:`_tether_codes` for how.
        """
        g = np.atleast_2d(np.asarray(ugv, dtype=float))
        return self._tether_codes(g, np.atleast_2d(np.asarray(uav, dtype=float)), early_exit=False,
                                  lengths=None if lengths is None else self._as_lengths(lengths, g.shape[0]))

    def _length_codes(self, reel: NDArray[np.float64], u: NDArray[np.float64],
                      lengths: NDArray[np.float64] | None) -> tuple[NDArray[np.float64], NDArray[np.int_]]:
        """Lengths [m] and their codes before any shape is computed: the rule's lengths (``lengths``
        None; ``TETHER_TOO_LONG`` beyond ``max_length``) or the given ones (``NOT_FINITE`` if not
        finite, ``TETHER_TOO_LONG`` when the chord or the length exceeds ``max_length``,
        ``TETHER_TOO_SHORT`` below ``max(chord, min_length)``)."""
        t = self.model.tether
        sub = np.zeros(u.shape[0], dtype=int)
        if lengths is None:
            L = self.tether_lengths(reel, u)
            sub[L > t.max_length] = int(Reason.TETHER_TOO_LONG)
            return L, sub
        L = lengths
        finite = np.isfinite(L)
        chord = np.linalg.norm(u - reel, axis=1)
        sub[~finite] = int(Reason.NOT_FINITE)
        L = np.where(finite, L, 0.0)
        long_ = (chord > t.max_length) | (L > t.max_length)
        sub[(sub == 0) & long_] = int(Reason.TETHER_TOO_LONG)
        short = L < np.maximum(chord, t.min_length) - LENGTH_TOLERANCE
        sub[(sub == 0) & short] = int(Reason.TETHER_TOO_SHORT)
        return L, sub

    def _tether_codes(self, g: NDArray[np.float64], u: NDArray[np.float64], early_exit: bool,
                      lengths: NDArray[np.float64] | None = None) -> NDArray[np.int_]:
        """Tether codes for ``(K, 3)`` UGV poses and UAV positions; with ``early_exit`` it returns as soon
        as one tether fails (the other codes may then be left 0: only "all valid?" is meaningful).

        The same codes as :meth:`tether_reasons_dense` (the same sampled points, the same test), with
        sampling only where it can matter. Each tether is enclosed without sampling, in two levels:
        (0) the vertical strip over its plan-view chord between the lowest point of its focal
        spheroid and its higher end, below the chord (:func:`~tether_planner.tether_shape.lowest_bound`,
        no solve);
        (1) for the doubtful ones, ``ARC_POINTS`` points of the curve (one solve each) split it into
        sub-arcs, each in a narrower strip (:func:`~tether_planner.tether_shape.arc_bounds`).
        A tether whose enclosure keeps ``clearance + BOUND_MARGIN`` [m] from every box and whose
        enclosure bottom is ``BOUND_MARGIN`` above the floor margin is valid as is (its sampled
        points, inside the enclosure, would all pass); the others are sampled with the spacing the
        dense check uses for this batch and tested against the boxes their enclosure comes near.
        ``lengths`` [m]: the states' own (planned) lengths, None for the rule's (:meth:`_length_codes`).
        """
        m = self.model
        reel = self.reel_positions(g)
        L, sub = self._length_codes(reel, u, lengths)
        too_long = sub != 0
        if early_exit and too_long.any():
            return sub
        idx = np.flatnonzero(~too_long)
        if idx.size == 0:
            return sub
        straight = m.tether.model == "straight"
        screen = screen_tethers(self.boxes, reel[idx], u[idx], None if straight else L[idx], m.tether.clearance,
                                m.tether.ground_margin if self.world.ground else None,
                                most_suspicious_first=early_exit)
        doubt, near = screen.doubt, screen.near
        c = m.tether.clearance
        todo = doubt
        if todo.size == 0:
            return sub
        # sample the doubtful tethers with the spacing the dense check would use for this batch
        res = m.tether.resolution
        finite_L = L[idx][np.isfinite(L[idx])]
        longest = float(finite_L.max()) if finite_L.size else 0.0
        n = int(min(max(2, math.ceil(longest / res) + 1), m.tether.max_points))
        # when only "all valid?" is asked: the most suspicious few first, then the rest
        head = max(4, todo.size // 8)
        chunks = [todo[:head], todo[head:]] if early_exit and todo.size > head else [todo]
        for chunk in chunks:
            sel = idx[chunk]
            shapes = (straight_shapes(reel[sel], u[sel], n) if straight
                      else catenary_shapes(reel[sel], u[sel], L[sel], n))
            s2 = np.zeros(chunk.size, dtype=int)
            s2[~shapes.valid] = int(Reason.TETHER_SHAPE)
            if self.world.ground:
                s2[(s2 == 0) & (shapes.lowest_z < m.tether.ground_margin)] = int(Reason.TETHER_BELOW_FLOOR)
            hit = self.boxes.points_hit_boxes(shapes.points, near[chunk], c)
            s2[(s2 == 0) & hit] = int(Reason.TETHER_COLLISION)
            sub[sel] = s2
            if early_exit and s2.any():
                return sub
        return sub

    def tether_reasons_dense(self, ugv: NDArray[np.float64], uav: NDArray[np.float64],
                             lengths: ArrayLike | None = None) -> NDArray[np.int_]:
        """Reference for :meth:`tether_reasons`: every tether sampled and tested against every box
        (``lengths`` [m]: the states' own lengths, None for the rule's)."""
        m = self.model
        g = np.atleast_2d(ugv)
        u = np.atleast_2d(uav)
        reel = self.reel_positions(g)
        L, sub = self._length_codes(reel, u, None if lengths is None else self._as_lengths(lengths, g.shape[0]))
        ok = sub == 0
        if ok.any():
            idx = np.flatnonzero(ok)
            shapes = self.tether_shapes(reel[idx], u[idx], lengths=L[idx])
            s2 = np.zeros(idx.size, dtype=int)
            s2[~shapes.valid] = int(Reason.TETHER_SHAPE)
            if self.world.ground:
                s2[(s2 == 0) & (shapes.lowest_z < m.tether.ground_margin)] = int(Reason.TETHER_BELOW_FLOOR)
            clear = self.boxes.points_clear(shapes.points, m.tether.clearance).all(axis=1)
            s2[(s2 == 0) & ~clear] = int(Reason.TETHER_COLLISION)
            sub[idx] = s2
        return sub

    def valid(self, ugv: ArrayLike, uav: ArrayLike, lengths: ArrayLike | None = None) -> NDArray[np.bool_]:
        """Per-state validity (see :meth:`reasons`; ``lengths`` [m] the states' own, or None)."""
        return self.reasons(ugv, uav, lengths=lengths) == 0

    def explain(self, ugv: ArrayLike, uav: ArrayLike, lengths: ArrayLike | None = None) -> str:
        """A human-readable reason for one state (``"valid"`` when it is), naming the box hit
        (``lengths`` [m]: the state's own paid-out length, or None for the rule's)."""
        code = Reason(int(self.reasons(ugv, uav, lengths=lengths)[0]))
        text = REASON_TEXT[code]
        g = np.atleast_2d(np.asarray(ugv, dtype=float))
        u = np.atleast_2d(np.asarray(uav, dtype=float))
        if code == Reason.UAV_COLLISION:
            hit = self.boxes.first_hit(u, self.model.uav.radius + self.model.uav.clearance)
            text += f" with {hit!r}" if hit else ""
        elif code == Reason.TETHER_COLLISION:
            reel = self.reel_positions(g)
            shapes = self.tether_shapes(reel, u, lengths=None if lengths is None else self._as_lengths(lengths, 1))
            hit = self.boxes.first_hit(shapes.points[0], self.model.tether.clearance)
            text += f" with {hit!r}" if hit else ""
        elif code in (Reason.TETHER_TOO_LONG, Reason.TETHER_TOO_SHORT):
            reel = self.reel_positions(g)
            chord = float(np.linalg.norm(u[0] - reel[0]))
            if lengths is None:
                L = float(self.tether_lengths(reel, u)[0])
                text += f": needs {L:.2f} m, max {self.model.tether.max_length:.2f} m"
            else:
                L = float(self._as_lengths(lengths, 1)[0])
                text += (f": {L:.2f} m paid out, chord {chord:.2f} m, allowed "
                         f"{self.model.tether.min_length:.2f}-{self.model.tether.max_length:.2f} m")
        return text

    def _uav_hits_ugv(self, g: NDArray[np.float64], u: NDArray[np.float64], r: float) -> NDArray[np.bool_]:
        ugv = self.model.ugv
        c, s = np.cos(g[:, 2]), np.sin(g[:, 2])
        dx, dy = u[:, 0] - g[:, 0], u[:, 1] - g[:, 1]
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        q = np.stack([np.maximum(np.abs(lx) - ugv.length / 2, 0.0), np.maximum(np.abs(ly) - ugv.width / 2, 0.0),
                      np.maximum(np.abs(u[:, 2] - ugv.height / 2) - ugv.height / 2, 0.0)], axis=1)
        return (q * q).sum(axis=1) <= r * r

    # --- motions ----------------------------------------------------------------------------
    def motion_steps(self, ugv_a: ArrayLike, uav_a: ArrayLike, ugv_b: ArrayLike, uav_b: ArrayLike,
                     resolution: float | None = None, length_a: float | None = None,
                     length_b: float | None = None) -> int:
        """Number of segments a motion is split into so no robot point moves more than
        ``resolution`` [m] (default ``TeamModel.motion_resolution``) between checked states, nor the
        planned length (``length_a -> length_b`` [m], when given) changes by more."""
        res = self.model.motion_resolution if resolution is None else resolution
        dl = 0.0 if length_a is None or length_b is None else abs(float(length_b) - float(length_a))
        return self._steps(np.asarray(ugv_a, dtype=float), np.asarray(uav_a, dtype=float),
                           np.asarray(ugv_b, dtype=float), np.asarray(uav_b, dtype=float), res, dl)

    def _steps(self, ga: NDArray[np.float64], ua: NDArray[np.float64], gb: NDArray[np.float64],
               ub: NDArray[np.float64], res: float, dl: float = 0.0) -> int:
        """:meth:`motion_steps` in scalar arithmetic (the same formula, for the hot path); ``dl`` the
        change of the planned length [m]."""
        d_uav = math.sqrt(float((ub[0] - ua[0]) ** 2 + (ub[1] - ua[1]) ** 2 + (ub[2] - ua[2]) ** 2))
        d_xy = math.hypot(float(gb[0] - ga[0]), float(gb[1] - ga[1]))
        dyaw = abs(float(wrap_angle(gb[2] - ga[2])))
        d = max(d_uav, d_xy + self._step_radius * dyaw, dl)
        if not math.isfinite(d):
            return -1
        return max(1, math.ceil(d / max(res, 1e-6)))

    def motion_duration(self, ugv_a: ArrayLike, uav_a: ArrayLike, ugv_b: ArrayLike, uav_b: ArrayLike) -> float:
        """Duration [s] of the motion ``a -> b`` at the robots' nominal speeds
        (:func:`~tether_planner.length_variable.motion_duration`; poses [m, rad], positions [m])."""
        return motion_duration(self.model, ugv_a, uav_a, ugv_b, uav_b)

    def payout_ok(self, ugv_a: ArrayLike, uav_a: ArrayLike, ugv_b: ArrayLike, uav_b: ArrayLike,
                  length_a: float, length_b: float) -> bool:
        """True when ``|length_b - length_a|`` [m] is within ``payout_rate`` [m/s] times the motion's
        duration [s] (:func:`~tether_planner.length_variable.payout_ok`)."""
        return payout_ok(self.model, ugv_a, uav_a, ugv_b, uav_b, length_a, length_b)

    @staticmethod
    def _end_lengths(length_a: float | None, length_b: float | None) -> tuple[float, float] | None:
        """Both planned end lengths [m] as floats, or None when neither is given."""
        if length_a is None and length_b is None:
            return None
        if length_a is None or length_b is None:
            raise ValueError("length_a, length_b: give both planned tether lengths of a motion or neither")
        return float(length_a), float(length_b)

    def motion_valid(self, ugv_a: ArrayLike, uav_a: ArrayLike, ugv_b: ArrayLike, uav_b: ArrayLike,
                     resolution: float | None = None, length_a: float | None = None,
                     length_b: float | None = None) -> bool:
        """True if every interpolated state of ``a -> b`` is valid, the end state included.

        With the planned lengths ``length_a``, ``length_b`` [m] of the two states (both or neither),
        the length is interpolated linearly, each state is checked with its own, and the change
        must be within the reel's pay-out limit (:meth:`payout_ok`; tether-aware only).

        The start state is assumed valid (OMPL only asks from valid states); it is not re-checked.
        Same answer as :meth:`motion_valid_dense`, faster: the UGV, UAV and UGV-body rules are first
        decided for the whole motion at once by conservative sweeps (:meth:`_cheap_motion_valid`),
        per state only when those are not conclusive; then every state's tether by :meth:`_tether_codes`
        (enclosures first; only tethers whose enclosure comes near a box are sampled, the most
        suspicious first).
        """
        ga, gb = np.asarray(ugv_a, dtype=float), np.asarray(ugv_b, dtype=float)
        ua, ub = np.asarray(uav_a, dtype=float), np.asarray(uav_b, dtype=float)
        ends = self._end_lengths(length_a, length_b)
        dl = 0.0
        if ends is not None:
            dl = abs(ends[1] - ends[0])
            if not math.isfinite(dl):
                return False
            if self.tether_aware and not self.payout_ok(ga, ua, gb, ub, *ends):
                return False
        n = self._steps(ga, ua, gb, ub, self.model.motion_resolution if resolution is None else resolution, dl)
        if n < 0:
            return False
        t = np.arange(1, n + 1, dtype=float) / n
        ugv, uav = interpolate_states(ga, ua, gb, ub, t)
        if not self._cheap_motion_valid(ga, ua, gb, ub, ugv, uav):
            return False
        if not self.tether_aware:
            return True
        lengths = None if ends is None else ends[0] + (ends[1] - ends[0]) * t
        return not bool(self._tether_codes(ugv, uav, early_exit=True, lengths=lengths).any())

    def motion_valid_dense(self, ugv_a: ArrayLike, uav_a: ArrayLike, ugv_b: ArrayLike, uav_b: ArrayLike,
                           resolution: float | None = None, length_a: float | None = None,
                           length_b: float | None = None) -> bool:
        """Reference for :meth:`motion_valid`: every interpolated state checked by every rule, each
        tether sampled (spacing from the motion's longest tether) against every box (planned lengths
        ``length_a``, ``length_b`` [m] interpolated linearly, pay-out limit checked, when given)."""
        ends = self._end_lengths(length_a, length_b)
        if ends is not None and self.tether_aware and not self.payout_ok(ugv_a, uav_a, ugv_b, uav_b, *ends):
            return False
        n = self.motion_steps(ugv_a, uav_a, ugv_b, uav_b, resolution, *(ends or (None, None)))
        if n < 0:
            return False
        t = np.arange(1, n + 1, dtype=float) / n
        ugv, uav = interpolate_states(ugv_a, uav_a, ugv_b, uav_b, t)
        if not bool((self.reasons(ugv, uav, with_tether=False) == 0).all()):
            return False
        if not self.tether_aware:
            return True
        lengths = None if ends is None else ends[0] + (ends[1] - ends[0]) * t
        return bool((self.tether_reasons_dense(ugv, uav, lengths=lengths) == 0).all())

    def state_valid(self, ugv: ArrayLike, uav: ArrayLike, length: float | None = None) -> bool:
        """Validity of one state (``(3,)`` UGV pose [m, rad], ``(3,)`` UAV position [m], its own
        paid-out ``length`` [m] or None for the rule's): the answer of
        ``reasons(ugv, uav, lengths=length)[0] == 0``, with the conservative shortcuts of :meth:`motion_valid`."""
        g = np.asarray(ugv, dtype=float).reshape(3)
        u = np.asarray(uav, dtype=float).reshape(3)
        if not self._cheap_motion_valid(g, u, g, u, g[None, :], u[None, :]):
            return False
        if not self.tether_aware:
            return True
        lengths = None if length is None else np.array([float(length)])
        return not bool(self._tether_codes(g[None, :], u[None, :], early_exit=True, lengths=lengths).any())

    def _cheap_motion_valid(self, ga: NDArray[np.float64], ua: NDArray[np.float64], gb: NDArray[np.float64],
                            ub: NDArray[np.float64], ugv: NDArray[np.float64], uav: NDArray[np.float64]) -> bool:
        """Rules 1-2 (UGV footprint, UAV sphere, UAV vs UGV body) at the states ``ugv``, ``uav``
        (``(K, 3)``) of the straight motion ``a -> b``: the answer of
        ``(reasons(ugv, uav, with_tether=False) == 0).all()``, mostly without per-state work.

        The UGV's grown footprint stays within ``_ugv_reach`` [m] of its centre, which moves on the
        plan segment ``ga -> gb``; the UAV moves on the segment ``ua -> ub``; the plan offset between
        them moves on a segment too. Each sweep is tested against the world bounds and each box
        with a lower bound of the distance (:meth:`BoxSet.strip_distance_bound`) and ``BOUND_MARGIN``
        to spare; only a rule (and only the boxes) the sweep cannot clear is checked state by state.
        """
        if not (np.isfinite(ugv).all() and np.isfinite(uav).all()):
            return False
        eps = BOUND_MARGIN
        lo, hi = self.bounds_min, self.bounds_max
        m = self.model
        ug = m.ugv
        r = self._r_uav
        zmin, zmax = min(ua[2], ub[2]), max(ua[2], ub[2])
        if self.check_ugv:
            R = self._ugv_reach
            if (min(ga[0], gb[0]) - R < lo[0] + eps or max(ga[0], gb[0]) + R > hi[0] - eps
                    or min(ga[1], gb[1]) - R < lo[1] + eps or max(ga[1], gb[1]) + R > hi[1] - eps):
                corners = footprint_corners(ugv, ug.length + 2 * ug.clearance, ug.width + 2 * ug.clearance)
                if not bool(in_bounds(corners, lo[:2], hi[:2]).all()):
                    return False
        if any(min(ua[i], ub[i]) < lo[i] + r + eps or max(ua[i], ub[i]) > hi[i] - r - eps for i in range(3)):
            if not bool(in_bounds(uav, lo, hi, r).all()):
                return False
        if len(self.boxes):
            # both sweeps in one call: row 0 the UAV segment, row 1 the UGV centre's plan segment
            lb = self.boxes.strip_distance_bound(np.array([ua[:2], ga[:2]]), np.array([ub[:2], gb[:2]]),
                                                 np.array([zmin, -ug.clearance]),
                                                 np.array([zmax, ug.height + ug.clearance]))
            if self.check_ugv:
                close = self._ugv_mask & ~(lb[1] > self._ugv_reach + eps)
                if close.any():
                    boxes = self.boxes.subset_cached(close)
                    if not bool(boxes.footprints_clear(ugv, ug.length, ug.width, ug.height, ug.clearance).all()):
                        return False
            close = ~(lb[0] > r + eps)
            if close.any() and not bool(self.boxes.subset_cached(close).points_clear(uav, r).all()):
                return False
        if zmin - ug.height <= r + eps:
            # plan offset UAV - UGV centre moves linearly: its least norm against the body's reach
            d0 = ua[:2] - ga[:2]
            dd = (ub[:2] - gb[:2]) - d0
            den = float(dd @ dd)
            tt = min(max(-float(d0 @ dd) / den, 0.0), 1.0) if den > 0 else 0.0
            if math.hypot(*(d0 + tt * dd)) <= self._body_reach + r + eps:
                if bool(self._uav_hits_ugv(ugv, uav, r).any()):
                    return False
        return True
