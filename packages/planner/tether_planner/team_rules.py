"""Validity between marsupial teams sharing a world: tethers that never cross, UAVs that keep apart.

Each team (UGV + reel + tether + UAV) is checked on its own by a
:class:`~tether_planner.checker.TeamChecker`; :class:`MultiTeamChecker` adds the rules between teams
``i != j`` at the same instant (all in ``map``, metres):

1. UGV bodies: the footprints grown by half the inter-team clearance each do not overlap
   (separating-axis test of two rectangles; bodies share the floor, so no height test);
2. UAV ``i`` keeps ``uav.radius + clearance`` from UGV ``j``'s body (a box ``length x width x height``);
3. UAV ``i`` keeps ``2 * uav.radius + clearance`` from UAV ``j``;
4. tether ``i`` keeps ``clearance`` from UGV ``j``'s body;
5. UAV ``i`` keeps ``uav.radius + clearance`` from tether ``j`` (its catenary);
6. tether ``i`` keeps ``clearance`` from tether ``j`` (catenary against catenary).

Tether-unaware (baseline) checking applies rules 1-3 only. Along a motion of the joint state every team
moves on its straight motion with the same fraction ``t``; the rules are checked at ``t = k / n`` with
``n`` the largest step count of the teams' motions (no robot point moves more than
``motion_resolution`` between checked states).

Curves (tethers, UAV centres as degenerate curves) are compared in three levels, each conservative:
(0) a tether lies in the vertical strip over its plan chord, between the lowest point of its focal
spheroid (:func:`~tether_planner.tether_shape.lowest_bound`) and its higher end, so the plan distance
of the chords and the gap of the height ranges bound the distance from below;
(1) ``ARC_POINTS`` points of the curve split it into sub-arcs, each in a narrower strip
(:func:`~tether_planner.tether_shape.arc_bounds`); only sub-arc pairs that level cannot clear go on;
(2) those sub-arcs are sampled every ``TetherOptions.resolution`` (same shape code as the planner) and
the polylines compared segment against segment (exact distance of 3-D segments).

:meth:`MultiTeamChecker.state_valid` and :meth:`MultiTeamChecker.motion_valid` (the planner's checks) give
the verdicts of the plain rules with shortcuts that cannot change them (each conservative with a margin far
above rounding, or the same element-wise arithmetic): a quick screen of the robots against the boxes (a
grid of the plan distance, then box by box), the robot rules between teams in scalar arithmetic or by the
least distances of linear sweeps, a team's tether accepted when its first enclosure level clears it, the
level-0 bounds of all tether rules between teams in one pass (the finer levels on the same batches, so
every tether keeps its sampled points), and verdicts remembered per joint state and per team state.
``tests/planner/test_team_rules_fast.py`` compares them with the plain implementation.
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tether_planner.checker import TeamChecker, interpolate_states
from tether_planner.enclosures import ARC_POINTS, BOUND_MARGIN
from tether_planner.options import TeamModel
from tether_planner.tether_shape import arc_bounds, catenary_shapes, lowest_bound, straight_shapes
from tether_planner.world import World

#: Inter-team reason codes (0 = valid), after the per-team :class:`~tether_planner.checker.Reason` codes.
TEAM_REASON_TEXT: dict[int, str] = {
    0: "valid",
    20: "UGVs of two teams collide",
    21: "a UAV comes within the clearance of another team's UGV",
    22: "two UAVs come within the clearance of each other",
    23: "a tether comes within the clearance of another team's UGV",
    24: "a UAV comes within the clearance of another team's tether",
    25: "two teams' tethers come within the clearance of each other",
}
UGV_UGV, UAV_UGV, UAV_UAV, TETHER_UGV, UAV_TETHER, TETHER_TETHER = 20, 21, 22, 23, 24, 25


@dataclass(frozen=True)
class InterTeamRules:
    """Clearances between teams [m].

    Attributes:
        clearance: least distance between a team's tether and another team's tether or UGV body, and
            between a UAV's sphere and another team's tether, UAV or UGV body (default 0.10 m).
    """

    clearance: float = 0.10

    def __post_init__(self) -> None:
        if not (isinstance(self.clearance, (int, float)) and math.isfinite(self.clearance) and 0 <= self.clearance <= 1):
            raise ValueError(f"InterTeamRules.clearance: expected 0 <= metres <= 1, got {self.clearance!r}")


def segment_distance_2d(a0: NDArray, a1: NDArray, b0: NDArray, b1: NDArray) -> NDArray[np.float64]:
    """Plan-view distance [m] between segments ``a0 -> a1`` and ``b0 -> b1`` (``(..., 2)`` arrays, broadcast):
    0 where they cross, else the least of the four end-point-to-segment distances. The four point tests
    (and the four orientation tests of the crossing) run as one stacked array operation."""
    a0, a1, b0, b1 = np.broadcast_arrays(a0, a1, b0, b1)
    p = np.stack([a0, a1, b0, b1])                  # the points, each against the other segment
    s0 = np.stack([b0, b0, a0, a0])
    s1 = np.stack([b1, b1, a1, a1])
    dx, dy = s1[..., 0] - s0[..., 0], s1[..., 1] - s0[..., 1]
    rx, ry = p[..., 0] - s0[..., 0], p[..., 1] - s0[..., 1]
    den = dx * dx + dy * dy
    pos = den > 0
    t = np.clip(np.where(pos, (rx * dx + ry * dy) / np.where(pos, den, 1.0), 0.0), 0.0, 1.0)
    ex, ey = p[..., 0] - (s0[..., 0] + dx * t), p[..., 1] - (s0[..., 1] + dy * t)
    dist = np.sqrt(ex * ex + ey * ey)
    side = dx * ry - dy * rx                        # orientation of each point against the other segment
    proper = (side[0] * side[1] < 0) & (side[2] * side[3] < 0)
    d = np.minimum(np.minimum(dist[0], dist[1]), np.minimum(dist[2], dist[3]))
    return np.where(proper, 0.0, d)


def segment_distance_3d(p0: NDArray, p1: NDArray, q0: NDArray, q1: NDArray) -> NDArray[np.float64]:
    """Distance [m] between 3-D segments ``p0 -> p1`` and ``q0 -> q1`` (broadcast ``(..., 3)`` arrays),
    by the clamped closest-point parameters (Ericson, Real-Time Collision Detection 5.1.9)."""
    d1 = p1 - p0
    d2 = q1 - q0
    r = p0 - q0
    a = (d1 * d1).sum(-1)
    e = (d2 * d2).sum(-1)
    f = (d2 * r).sum(-1)
    c = (d1 * r).sum(-1)
    b = (d1 * d2).sum(-1)
    tiny = 1e-18
    with np.errstate(invalid="ignore", divide="ignore"):
        den = a * e - b * b
        s = np.where(den > tiny, np.clip((b * f - c * e) / np.where(den > tiny, den, 1.0), 0.0, 1.0), 0.0)
        s = np.where(a <= tiny, 0.0, s)
        t = np.where(e > tiny, (b * s + f) / np.where(e > tiny, e, 1.0), 0.0)
        # t outside [0, 1]: clamp and recompute s
        t_c = np.clip(t, 0.0, 1.0)
        s = np.where((t < 0.0) | (t > 1.0), np.clip(np.where(a > tiny, (t_c * b - c) / np.where(a > tiny, a, 1.0), 0.0),
                                                    0.0, 1.0), s)
        t = t_c
    cp = p0 + d1 * s[..., None]
    cq = q0 + d2 * t[..., None]
    return np.sqrt(((cp - cq) ** 2).sum(-1))


def _boxes_distance_local(pts_local: NDArray, half: NDArray) -> NDArray[np.float64]:
    """Distance [m] from points given in a box's frame (centred) to the box of half extents ``half``."""
    q = np.maximum(np.abs(pts_local) - half, 0.0)
    return np.sqrt((q * q).sum(-1))


def rects_overlap(pa: NDArray, pb: NDArray, length: float, width: float, grow: float) -> NDArray[np.bool_]:
    """``(K,)`` True where rectangles ``length x width`` [m] grown by ``grow`` [m] at poses ``pa`` and
    ``pb`` (``(K, 3)`` ``x, y, yaw``) overlap (separating-axis test over the four edge normals)."""
    h0, h1 = length / 2 + grow, width / 2 + grow
    ca, sa, cb, sb = np.cos(pa[:, 2]), np.sin(pa[:, 2]), np.cos(pb[:, 2]), np.sin(pb[:, 2])
    dx, dy = pb[:, 0] - pa[:, 0], pb[:, 1] - pa[:, 1]
    sep = np.zeros(pa.shape[0], dtype=bool)
    # each axis (x, y) against both rectangles' axes (ca, sa), (-sa, ca) and (cb, sb), (-sb, cb)
    for x, y in ((ca, sa), (-sa, ca), (cb, sb), (-sb, cb)):
        ra = h0 * np.abs(x * ca + y * sa) + h1 * np.abs(x * -sa + y * ca)
        rb = h0 * np.abs(x * cb + y * sb) + h1 * np.abs(x * -sb + y * cb)
        sep |= np.abs(dx * x + dy * y) > ra + rb
    return ~sep


class MultiTeamChecker:
    """Validity of joint states of ``N`` teams (see the module docstring for the rules).

    Args:
        world: the scene.
        teams: number of teams ``N`` (>= 1).
        model: robots and tether of every team.
        tether_aware: False for the baseline: no tether rules, neither a team's own nor between teams.
        rules: inter-team clearances.
    """

    def __init__(self, world: World, teams: int, model: TeamModel | None = None, tether_aware: bool = True,
                 rules: InterTeamRules | None = None) -> None:
        if teams < 1:
            raise ValueError(f"teams: expected >= 1, got {teams}")
        self.world = world
        self.n = int(teams)
        self.model = model or TeamModel()
        self.tether_aware = tether_aware
        self.rules = rules or InterTeamRules()
        self.team = TeamChecker(world, self.model, tether_aware=tether_aware, check_ugv=True)
        ug = self.model.ugv
        self._ugv_half = np.array([ug.length / 2, ug.width / 2, ug.height / 2])
        self._ugv_reach = math.hypot(ug.length / 2, ug.width / 2)
        self._r_uav = self.model.uav.radius
        # the pairs i < j of teams, in the order the rules visit them
        pairs = [(i, j) for i in range(self.n) for j in range(i + 1, self.n)]
        self._pair_i = np.array([p[0] for p in pairs], dtype=np.int64)
        self._pair_j = np.array([p[1] for p in pairs], dtype=np.int64)
        # the tether rules between teams in the order inter_reasons visits them: per pair (i, j), tether i -
        # UGV j, UAV i - tether j, tether j - UGV i, UAV j - tether i, tether i - tether j; as rows of the
        # table of curves of _inter_tethers_valid (tether t: row t, UGV t: N + t, UAV t: 2 N + t)
        self._tests = []
        for i, j in pairs:
            self._tests += [("tg", i, j), ("ut", i, j), ("tg", j, i), ("ut", j, i), ("tt", i, j)]
        c = self.rules.clearance
        n = self.n
        rows = {"tg": lambda a, b: (a, n + b), "ut": lambda a, b: (b, 2 * n + a), "tt": lambda a, b: (a, b)}
        self._tests_tables = (np.array([rows[k](a, b)[0] for k, a, b in self._tests], dtype=np.int64),
                              np.array([rows[k](a, b)[1] for k, a, b in self._tests], dtype=np.int64),
                              np.array([self._ugv_reach if k == "tg" else 0.0 for k, _, _ in self._tests]),
                              np.array([(self._r_uav + c if k == "ut" else c) + BOUND_MARGIN for k, _, _ in self._tests]))
        # verdicts already computed (the checker's world, model and rules never change): joint states,
        # and one team's own rules at one state (a team standing still is checked again and again)
        self._joint_cache: dict[bytes, bool] = {}
        self._own_cache: dict[bytes, int] = {}
        # quick screen of a state (conservative, see _quick_screen): disks inside each grown UGV
        # footprint along its long axis, against the boxes a UGV body can touch (plan view)
        grown = (ug.length / 2 + ug.clearance, ug.width / 2 + ug.clearance)
        self._disk_r = min(grown)
        along = max(grown) - self._disk_r
        self._disk_offsets = (0.0, along, -along) if along > 0 else (0.0,)
        self._disk_axis = 2 if ug.length >= ug.width else 3   # robot x (cos, sin) or robot y (-sin, cos)
        bx = self.team.boxes
        self._qr_boxes = (bx.centers[:, 0], bx.centers[:, 1], bx.centers[:, 2], bx.cos_yaw, bx.sin_yaw, bx.half[:, 0],
                          bx.half[:, 1], bx.half[:, 2])
        # squared plan distance under which a disk overlaps a box (-1: a box the UGV body cannot touch)
        self._qr_disk2 = np.where(self.team._ugv_mask, (self._disk_r - QUICK_MARGIN) ** 2, -1.0)
        self._qr_uav2 = (self.team._r_uav - QUICK_MARGIN) ** 2
        # ... and over which the UGV centre's disk of the grown footprint's reach, and the UAV sphere, are clear
        self._qr_reach2 = np.where(self.team._ugv_mask, (self.team._ugv_reach + QUICK_MARGIN) ** 2, -1.0)
        self._qr_uav_clear2 = (self.team._r_uav + QUICK_MARGIN) ** 2
        # the plan distance from a UGV centre to the boxes its body can touch, on a grid (see _plan_field)
        self._field = _plan_field(bx, self.team._ugv_mask, self.team.bounds_min, self.team.bounds_max,
                                  self.team._ugv_reach + 1.0)

    # --- joint states ------------------------------------------------------------------------
    def team_reasons(self, ugv: NDArray[np.float64], uav: NDArray[np.float64]) -> NDArray[np.int_]:
        """``(K, N)`` per-team :class:`~tether_planner.checker.Reason` codes for ``(K, N, 3)`` states."""
        k = ugv.shape[0]
        codes = self.team.reasons(ugv.reshape(-1, 3), uav.reshape(-1, 3))
        return codes.reshape(k, self.n)

    def inter_reasons(self, ugv: NDArray[np.float64], uav: NDArray[np.float64], early_exit: bool = False,
                      robots: bool = True) -> NDArray[np.int_]:
        """``(K,)`` inter-team codes (:data:`TEAM_REASON_TEXT`, 0 = valid) for ``(K, N, 3)`` states;
        with ``early_exit`` only "all valid?" is meaningful (it stops at the first failure); ``robots=False``
        skips rules 1-3 (already known to hold)."""
        k = ugv.shape[0]
        code = np.zeros(k, dtype=int)
        if self.n < 2:
            return code
        c = self.rules.clearance
        m = self.model
        curves = [self._curves(ugv[:, i], uav[:, i]) for i in range(self.n)] if self.tether_aware else None
        for i in range(self.n):
            for j in range(i + 1, self.n):
                todo = code == 0
                if not todo.any():
                    return code
                gi, gj, ui, uj = ugv[:, i], ugv[:, j], uav[:, i], uav[:, j]
                if robots:
                    bad = rects_overlap(gi, gj, m.ugv.length, m.ugv.width, c / 2)
                    code[todo & bad] = UGV_UGV
                    bad = (self._uav_body_distance(ui, gj) < self._r_uav + c) | (self._uav_body_distance(uj, gi) < self._r_uav + c)
                    code[(code == 0) & bad] = UAV_UGV
                    bad = np.linalg.norm(ui - uj, axis=1) < 2 * self._r_uav + c
                    code[(code == 0) & bad] = UAV_UAV
                    if early_exit and code.any():
                        return code
                if curves is None:
                    continue
                for a, b in ((i, j), (j, i)):
                    sel = np.flatnonzero(code == 0)
                    if sel.size:
                        bad = self._tether_near_body(curves[a], sel, ugv[sel, b], c)
                        code[sel[bad]] = TETHER_UGV
                    sel = np.flatnonzero(code == 0)
                    if sel.size:
                        bad = self._curve_near(curves[b], sel, _point_curves(uav[sel, a]), self._r_uav + c)
                        code[sel[bad]] = UAV_TETHER
                if early_exit and code.any():
                    return code
                sel = np.flatnonzero(code == 0)
                if sel.size:
                    bad = self._curve_near(curves[i], sel, curves[j].take(sel), c)
                    code[sel[bad]] = TETHER_TETHER
                if early_exit and code.any():
                    return code
        return code

    def reasons(self, ugv: NDArray[np.float64], uav: NDArray[np.float64]) -> NDArray[np.int_]:
        """``(K,)`` first failing code of each joint state: a team's own code (``1..10``, the lowest team
        first) or an inter-team code (``20..25``); 0 when valid."""
        g = np.asarray(ugv, dtype=float).reshape(-1, self.n, 3)
        u = np.asarray(uav, dtype=float).reshape(-1, self.n, 3)
        own = self.team_reasons(g, u)
        first = np.where((own != 0).any(axis=1), own[np.arange(len(own)), np.argmax(own != 0, axis=1)], 0)
        todo = np.flatnonzero(first == 0)
        if todo.size:
            first[todo] = self.inter_reasons(g[todo], u[todo])
        return first

    def explain(self, ugv: NDArray[np.float64], uav: NDArray[np.float64]) -> str:
        """Human-readable reason for one joint state ``(N, 3)``, ``(N, 3)``."""
        from tether_planner.checker import REASON_TEXT, Reason

        g = np.asarray(ugv, dtype=float).reshape(1, self.n, 3)
        u = np.asarray(uav, dtype=float).reshape(1, self.n, 3)
        own = self.team_reasons(g, u)[0]
        for t in range(self.n):
            if own[t]:
                return f"team {t}: " + self.team.explain(g[0, t], u[0, t])
        code = int(self.inter_reasons(g, u)[0])
        return TEAM_REASON_TEXT.get(code, REASON_TEXT.get(Reason.OK))

    def state_valid(self, ugv: NDArray[np.float64], uav: NDArray[np.float64]) -> bool:
        """Validity of one joint state ``(N, 3)`` UGV poses, ``(N, 3)`` UAV positions (the answer of
        ``reasons(...) == 0``), cheap rules first: the robots between teams, every team's own rules
        (robots, then tether), the tethers between teams. Verdicts are remembered per joint state and
        per team state (a sampling planner asks about the same states again, and a team that stands
        still has the same state in every joint state)."""
        g = np.asarray(ugv, dtype=float).reshape(self.n, 3)
        u = np.asarray(uav, dtype=float).reshape(self.n, 3)
        key = g.tobytes() + u.tobytes()
        known = self._joint_cache.get(key)
        if known is not None:
            return known
        ok = self._state_valid(g, u)
        _remember(self._joint_cache, key, ok)
        return ok

    def _state_valid(self, g: NDArray[np.float64], u: NDArray[np.float64]) -> bool:
        if not (np.isfinite(g).all() and np.isfinite(u).all()):
            return False
        screen = self._quick_screen(g, u)
        if screen is None:
            return False
        if self.n > 1 and self._robots_conflict_one(g, u):
            return False
        keys = [g[t].tobytes() + u[t].tobytes() for t in range(self.n)]
        for t in range(self.n):
            if self._own_state(g[t], u[t], keys[t], tether=False, screen=screen, team=t) == _OWN_BAD:
                return False
        if not self.tether_aware:
            return True
        cur = self._all_curves(g[None], u[None])
        unknown = [t for t in range(self.n) if self._own_cache.get(keys[t]) == _OWN_ROBOTS]
        if unknown:
            for t in np.asarray(unknown)[self._tethers_surely_valid([cur[t] for t in unknown])].tolist():
                _remember(self._own_cache, keys[t], _OWN_OK)
        for t in range(self.n):
            if self._own_state(g[t], u[t], keys[t], tether=True) != _OWN_OK:
                return False
        return self._inter_tethers_valid(g[None], u[None], cur)

    def _tethers_surely_valid(self, curves: list["_TetherCurves"]) -> NDArray[np.bool_]:
        """``(len(curves),)`` True for the one-state tethers (of teams whose robots pass) that certainly pass
        their team's own tether rules (:meth:`TeamChecker._tether_codes` returns 0 at its first level): the
        length within ``max_length``, the bottom of the focal spheroid :data:`QUICK_MARGIN` above the
        level-0 floor test, and the level-0 strip (the same bound, ``BoxSet.strip_distance_bound`` with the
        chord, over every box) clear of every box by :data:`QUICK_MARGIN` more than that level asks.
        False says nothing."""
        t = self.model.tether
        reel = np.concatenate([c.reel for c in curves])
        uav = np.concatenate([c.uav for c in curves])
        z_lo = np.concatenate([c.z_lo for c in curves])
        z_hi = np.concatenate([c.z_hi for c in curves])
        L = (self.team.tether_lengths(reel, uav) if curves[0].length is None
             else np.concatenate([c.length for c in curves]))          # the rule's lengths, as the curves have them
        ok = ~(L > t.max_length) & np.isfinite(z_lo)
        if self.world.ground:
            ok &= z_lo >= t.ground_margin + BOUND_MARGIN + QUICK_MARGIN
        boxes = self.team.boxes
        if len(boxes) and ok.any():
            lb = boxes.strip_distance_bound(reel[:, :2], uav[:, :2], z_lo, z_hi, reel, uav)
            ok &= (lb > t.clearance + BOUND_MARGIN + QUICK_MARGIN).all(axis=1)
        return ok

    def _own_state(self, g: NDArray[np.float64], u: NDArray[np.float64], key: bytes, tether: bool,
                   screen: "_Screen | None" = None, team: int = 0) -> int:
        """One team's own rules at one state ``(3,)``, ``(3,)`` (the answer of :meth:`TeamChecker.state_valid`
        in two parts: robots, then with ``tether`` its tether), remembered per state: :data:`_OWN_BAD`
        (robots fail), :data:`_OWN_ROBOTS` (robots pass, tether not checked), :data:`_OWN_TETHER` (robots
        pass, tether fails), :data:`_OWN_OK`. ``screen``: the state's :meth:`_quick_screen` (``team``
        its row).

        When the screen clears the team's UAV and the comparisons :meth:`_robots_surely_valid` makes
        pass, the robots' verdict is the footprint test (``BoxSet.footprints_clear``, as
        :meth:`TeamChecker._cheap_motion_valid` calls it) against the boxes within the grown footprint's
        reach (none when the screen clears the UGV too); else it is that method's."""
        code = self._own_cache.get(key)
        tc = self.team
        if code is None:
            ok = None
            if screen is not None and screen.uav_clear[team] and self._robots_surely_valid(g, u):
                near = screen.close.get(team)
                if screen.clear[team] or (near is not None and not near.any()):
                    ok = True
                elif near is not None:
                    ug = self.model.ugv
                    ok = bool(tc.boxes.subset_cached(near).footprints_clear(g[None], ug.length, ug.width, ug.height,
                                                                              ug.clearance)[0])
            if ok is None:
                ok = tc._cheap_motion_valid(g, u, g, u, g[None], u[None])
            code = _OWN_ROBOTS if ok else _OWN_BAD
            _remember(self._own_cache, key, code)
        if tether and code == _OWN_ROBOTS:
            code = _OWN_TETHER if tc._tether_codes(g[None], u[None], early_exit=True).any() else _OWN_OK
            _remember(self._own_cache, key, code)
        return code

    def _robots_surely_valid(self, g: NDArray[np.float64], u: NDArray[np.float64]) -> bool:
        """True when the tests :meth:`TeamChecker._cheap_motion_valid` starts with pass at the state
        ``(3,)``, ``(3,)`` without any per-state test (the same comparisons, for a motion from the state
        to itself): the world bounds with the grown footprint's reach and the UAV's radius, and the UAV
        far above or beside its own UGV's body. Then only the boxes are left to decide. False says
        nothing."""
        team = self.team
        eps = BOUND_MARGIN
        lo, hi = team.bounds_min, team.bounds_max
        x, y = float(g[0]), float(g[1])
        R = team._ugv_reach
        if x - R < lo[0] + eps or x + R > hi[0] - eps or y - R < lo[1] + eps or y + R > hi[1] - eps:
            return False
        r = team._r_uav
        if any(float(u[i]) < lo[i] + r + eps or float(u[i]) > hi[i] - r - eps for i in range(3)):
            return False
        if float(u[2]) - self.model.ugv.height <= r + eps:
            if math.hypot(float(u[0] - g[0]), float(u[1] - g[1])) <= team._body_reach + r + eps:
                return False
        return True

    def motion_steps(self, ga: NDArray, ua: NDArray, gb: NDArray, ub: NDArray, resolution: float | None = None) -> int:
        """Segments of the joint motion: the most any team's motion needs (-1 when not finite)."""
        steps = [self.team.motion_steps(ga[t], ua[t], gb[t], ub[t], resolution) for t in range(self.n)]
        return -1 if min(steps) < 0 else max(steps)

    def interpolate(self, ga: NDArray, ua: NDArray, gb: NDArray, ub: NDArray, t: NDArray
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(K, N, 3)`` UGV poses and UAV positions at fractions ``t`` of the joint straight motion."""
        gs, us = [], []
        for i in range(self.n):
            g, u = interpolate_states(ga[i], ua[i], gb[i], ub[i], t)
            gs.append(g)
            us.append(u)
        return np.stack(gs, 1), np.stack(us, 1)

    def motion_valid(self, ugv_a: NDArray, uav_a: NDArray, ugv_b: NDArray, uav_b: NDArray) -> bool:
        """True if every team's motion is valid (its own rules: the answer of
        :meth:`TeamChecker.motion_valid`) and the inter-team rules hold at every common fraction ``k / n``
        (the end state included). Cheap rules first: the end state, the robots between teams, every
        team's robots, every team's tether, then the tethers between teams. A team that does not move
        is checked by its (remembered) state verdict."""
        ga, ua = np.asarray(ugv_a, float).reshape(self.n, 3), np.asarray(uav_a, float).reshape(self.n, 3)
        gb, ub = np.asarray(ugv_b, float).reshape(self.n, 3), np.asarray(uav_b, float).reshape(self.n, 3)
        # the end state first: most motions a sampling planner proposes end in an invalid state, and one
        # state costs far less than the motion's K (same answer: the end state is one of the K)
        if not self.state_valid(gb, ub):
            return False
        team = self.team
        res = self.model.motion_resolution
        steps = [team._steps(ga[i], ua[i], gb[i], ub[i], res) for i in range(self.n)]
        if min(steps) < 0:
            return False
        n = max(steps)
        done: dict[tuple[int, int], tuple[NDArray[np.float64], NDArray[np.float64]]] = {}

        def states(i: int, k: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
            # team i's motion at fractions 1/k .. k/k (its own checks: k = its steps; the joint grid: k = n)
            if (i, k) not in done:
                done[i, k] = interpolate_states(ga[i], ua[i], gb[i], ub[i], np.arange(1, k + 1, dtype=float) / k)
            return done[i, k]

        g = u = None
        if self.n > 1 and not self._robots_sweep_clear(ga, ua, gb, ub):
            g, u = self._joint_grid(states, n)
            if self._robots_conflict(g, u).any():
                return False
        own = []
        gal, gbl, ual, ubl = ga.tolist(), gb.tolist(), ua.tolist(), ub.tolist()
        for i in range(self.n):
            gi, ui = states(i, steps[i])
            if steps[i] == 1 and gal[i] == gbl[i] and ual[i] == ubl[i] and gi[0].tolist() == gal[i]:
                # standing still: its one checked state is its state (the end state, already valid)
                continue
            if not team._cheap_motion_valid(ga[i], ua[i], gb[i], ub[i], gi, ui):
                return False
            own.append((gi, ui))
        if not self.tether_aware:
            return True
        for og_, ou_ in own:
            if team._tether_codes(og_, ou_, early_exit=True).any():
                return False
        if self.n < 2:
            return True
        if g is None:
            g, u = self._joint_grid(states, n)
        return self._inter_tethers_valid(g, u)

    def _quick_screen(self, g: NDArray[np.float64], u: NDArray[np.float64]) -> "_Screen | None":
        """Conservative screen of the robots of every team against the boxes at the state ``(N, 3)``,
        ``(N, 3)``, each test with :data:`QUICK_MARGIN` to spare.

        None when some team's own robots certainly collide with a box (then :meth:`TeamChecker.state_valid`
        is False too): a disk of radius ``min(length, width) / 2 + clearance`` inside the grown UGV
        footprint (at its centre and at both ends of its long axis) overlaps a box the UGV body can touch
        (plan view; the footprint test finds that overlap), or a UAV centre lies within ``radius +
        clearance`` of a box. Otherwise a :class:`_Screen`: per team whether its grown footprint (within
        the disk of its reach about the UGV centre) and its UAV sphere certainly keep clear of every box,
        whether its UAV does, and for the UGVs measured box by box the boxes within that reach.

        The UGV tests look the plan distance up on the grid of :func:`_plan_field` first (a lookup is
        within the grid's half diagonal of the distance), and compute it box by box only for the UGVs
        that grid leaves in doubt."""
        n = self.n
        cx, cy, cz, bc, bs, hx, hy, hz = self._qr_boxes
        if cx.size == 0:
            return _Screen(np.ones(n, dtype=bool), np.ones(n, dtype=bool), {})
        field, x0, y0, inv, nx, ny, slack = self._field
        r_in, reach = self._disk_r - QUICK_MARGIN, self.team._ugv_reach + QUICK_MARGIN
        clear_ugv = [False] * n
        doubt = []
        for t, (x, y, yaw) in enumerate(g.tolist()):
            c, sn = math.cos(yaw), math.sin(yaw)
            ax, ay = (c, sn) if self._disk_axis == 2 else (-sn, c)
            known = False
            for o in self._disk_offsets:
                fx, fy = (x + o * ax - x0) * inv, (y + o * ay - y0) * inv
                if not (0.0 <= fx <= nx - 1 and 0.0 <= fy <= ny - 1):
                    break
                d = field[int(fx + 0.5) * ny + int(fy + 0.5)]
                if d + slack < r_in:
                    return None
                if o == 0.0 and d - slack > reach:
                    clear_ugv[t] = known = True
                    break
            else:
                known = False
            if not known:
                doubt.append(t)
        # the UGVs in doubt (their disks) and every UAV, box by box
        dl = [g[t] for t in doubt]
        if dl:
            gd = np.array(dl)
            c, sn = np.cos(gd[:, 2]), np.sin(gd[:, 2])
            ax, ay = (c, sn) if self._disk_axis == 2 else (-sn, c)
            xs = [gd[:, 0] + o * ax for o in self._disk_offsets]
            ys = [gd[:, 1] + o * ay for o in self._disk_offsets]
        else:
            xs, ys = [], []
        px = np.concatenate(xs + [u[:, 0]])[:, None] - cx
        py = np.concatenate(ys + [u[:, 1]])[:, None] - cy
        qx = np.maximum(np.abs(bc * px + bs * py) - hx, 0.0)
        qy = np.maximum(np.abs(bc * py - bs * px) - hy, 0.0)
        d2 = qx * qx + qy * qy                                   # (disks in doubt + UAVs, boxes): disks first
        nd = len(dl) * len(self._disk_offsets)
        if nd and bool((d2[:nd] < self._qr_disk2).any()):
            return None
        qz = np.maximum(np.abs(u[:, 2][:, None] - cz) - hz, 0.0)
        d2u = d2[nd:] + qz * qz
        if bool((d2u < self._qr_uav2).any()):
            return None
        clear = (d2u > self._qr_uav_clear2).all(axis=1)
        close: dict[int, NDArray[np.bool_]] = {}
        if dl:
            near = ~(d2[:len(dl)] > self._qr_reach2)                 # the first offset is the centre
            for k, t in enumerate(doubt):
                clear_ugv[t] = not near[k].any()
                close[t] = near[k]
        return _Screen(clear & np.array(clear_ugv), clear, close)

    def _robots_conflict_one(self, g: NDArray[np.float64], u: NDArray[np.float64]) -> bool:
        """Rules 1-3 at one joint state ``(N, 3)``, ``(N, 3)``: the answer of ``_robots_conflict(g[None],
        u[None])[0]``, decided in scalar arithmetic where a bound clears or fails a pair by more than
        1e-9 m, else by :meth:`_robots_conflict`."""
        eps = 1e-9
        c = self.rules.clearance
        r = self._r_uav
        uu, ub = 2 * r + c, r + c
        far, deep = 2 * (self._ugv_reach + c), 2 * (min(self.model.ugv.length, self.model.ugv.width) / 2 + c / 2)
        reach, top = self._ugv_reach, 2 * self._ugv_half[2]
        gl, ul = g.tolist(), u.tolist()
        doubt = False
        for i, j in zip(self._pair_i.tolist(), self._pair_j.tolist()):
            (gix, giy, _), (gjx, gjy, _) = gl[i], gl[j]
            (uix, uiy, uiz), (ujx, ujy, ujz) = ul[i], ul[j]
            d = math.sqrt((uix - ujx) ** 2 + (uiy - ujy) ** 2 + (uiz - ujz) ** 2)
            if d < uu - eps:
                return True
            doubt |= d <= uu + eps
            d = math.sqrt((gix - gjx) ** 2 + (giy - gjy) ** 2)
            if d < deep - eps:          # the grown footprints' inscribed disks overlap
                return True
            doubt |= d <= far + eps
            for (x, y, z), (gx, gy) in (((uix, uiy, uiz), (gjx, gjy)), ((ujx, ujy, ujz), (gix, giy))):
                # the body lies within ``reach`` of its centre in plan, between the floor and ``top``
                rho = max(math.sqrt((x - gx) ** 2 + (y - gy) ** 2) - reach, 0.0)
                dz = max(z - top, -z, 0.0)
                doubt |= math.sqrt(rho * rho + dz * dz) <= ub + eps
        return doubt and bool(self._robots_conflict(g[None], u[None])[0])

    def _joint_grid(self, states: Callable[[int, int], tuple[NDArray[np.float64], NDArray[np.float64]]], n: int
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(n, N, 3)`` UGV poses and UAV positions at the joint motion's common fractions ``k / n`` (as
        :meth:`interpolate`), from ``states(team, n)``."""
        parts = [states(i, n) for i in range(self.n)]
        return np.stack([p[0] for p in parts], 1), np.stack([p[1] for p in parts], 1)

    def _robots_sweep_clear(self, ga: NDArray[np.float64], ua: NDArray[np.float64], gb: NDArray[np.float64],
                            ub: NDArray[np.float64]) -> bool:
        """True when rules 1-3 certainly hold between every pair of teams all along the joint straight
        motion ``a -> b`` (``(N, 3)`` each; UGV centres and UAVs move linearly with the common fraction):
        the least distance over the whole motion of two UAVs, of a UAV and a UGV centre (less the body's
        plan reach, combined with the UAV's least height gap to the body), and of two UGV centres (against
        the distance beyond which the rectangles are not even tested) each exceeds its bound by 1e-9 m.
        False says nothing (the states are then checked one by one)."""
        eps = 1e-9
        c = self.rules.clearance
        r = self._r_uav
        uu, ub_need, far = 2 * r + c, r + c, 2 * (self._ugv_reach + c)
        reach, top = self._ugv_reach, 2 * self._ugv_half[2]
        gal, gbl, ual, ubl = ga.tolist(), gb.tolist(), ua.tolist(), ub.tolist()

        def least(p0: list[float], p1: list[float], q0: list[float], q1: list[float], dims: int) -> float:
            # least |(p - q)(t)| over t in [0, 1], both moving linearly
            d0 = [p0[i] - q0[i] for i in range(dims)]
            dd = [(p1[i] - q1[i]) - d0[i] for i in range(dims)]
            den = sum(x * x for x in dd)
            tt = min(max(-sum(d0[i] * dd[i] for i in range(dims)) / den, 0.0), 1.0) if den > 0 else 0.0
            return math.sqrt(sum((d0[i] + tt * dd[i]) ** 2 for i in range(dims)))

        for i, j in zip(self._pair_i.tolist(), self._pair_j.tolist()):
            if least(ual[i], ubl[i], ual[j], ubl[j], 3) <= uu + eps:
                return False
            if least(gal[i], gbl[i], gal[j], gbl[j], 2) <= far + eps:
                return False
            for a, b in ((i, j), (j, i)):
                rho = max(least(ual[a], ubl[a], gal[b], gbl[b], 2) - reach, 0.0)
                zlo, zhi = min(ual[a][2], ubl[a][2]), max(ual[a][2], ubl[a][2])
                dz = max(zlo - top, -zhi, 0.0)
                if math.sqrt(rho * rho + dz * dz) <= ub_need + eps:
                    return False
        return True

    def _robots_conflict(self, ugv: NDArray[np.float64], uav: NDArray[np.float64]) -> NDArray[np.bool_]:
        """``(K,)`` True where rules 1-3 (UGVs, UAV vs UGV, UAVs) fail between some pair of teams; every
        pair at once (the same element-wise arithmetic as one pair at a time)."""
        c = self.rules.clearance
        m = self.model
        k = ugv.shape[0]
        npair = self._pair_i.size
        if npair == 0:
            return np.zeros(k, dtype=bool)
        gi, gj = ugv[:, self._pair_i].reshape(-1, 3), ugv[:, self._pair_j].reshape(-1, 3)   # (K * P, 3)
        ui, uj = uav[:, self._pair_i].reshape(-1, 3), uav[:, self._pair_j].reshape(-1, 3)
        bad = np.linalg.norm(ui - uj, axis=1) < 2 * self._r_uav + c
        d = self._uav_body_distance(np.concatenate([ui, uj]), np.concatenate([gj, gi]))
        bad |= (d < self._r_uav + c).reshape(2, -1).any(axis=0)
        near = np.flatnonzero(~(np.hypot(gi[:, 0] - gj[:, 0], gi[:, 1] - gj[:, 1]) > 2 * (self._ugv_reach + c)))
        if near.size:
            bad[near] |= rects_overlap(gi[near], gj[near], m.ugv.length, m.ugv.width, c / 2)
        return bad.reshape(k, npair).any(axis=1)

    def _inter_tethers_valid(self, ugv: NDArray[np.float64], uav: NDArray[np.float64],
                             cur: list["_TetherCurves"] | None = None) -> bool:
        """True when rules 4-6 (tether vs UGV body, UAV vs tether, tether vs tether) hold between every
        pair of teams at every state of ``(K, N, 3)``, ``(K, N, 3)`` (rules 1-3 known to hold): the answer
        of ``not inter_reasons(ugv, uav, early_exit=True, robots=False).any()``.

        The level-0 bounds of every rule and pair are computed in one pass (the same element-wise
        arithmetic as :meth:`inter_reasons`); the finer levels run, with the same batches of states, only
        for the rules and pairs whose level-0 bound leaves a doubt, and stop at the first failure.
        ``cur``: the teams' tethers at these states (:meth:`_all_curves`), when already known."""
        k = ugv.shape[0]
        if self.n < 2:
            return True
        c = self.rules.clearance
        need_ut = self._r_uav + c
        cur = self._all_curves(ugv, uav) if cur is None else cur
        every = np.arange(k)
        n = self.n
        # the curves of every test as rows of one table: the tethers, the UGVs (plan points, between the
        # floor and the body's top; -inf below, so the gap is the tether's height over the top) and the
        # UAV centres (points)
        g_t, u_t = ugv.transpose(1, 0, 2), uav.transpose(1, 0, 2)                      # (N, K, 3)
        reel = np.stack([cv.reel for cv in cur])
        p0 = np.concatenate([reel[..., :2], g_t[..., :2], u_t[..., :2]])                 # (3N, K, 2)
        p1 = np.concatenate([u_t[..., :2], g_t[..., :2], u_t[..., :2]])
        lo = np.concatenate([np.stack([cv.z_lo for cv in cur]), np.full((n, k), -np.inf), u_t[..., 2]])
        hi = np.concatenate([np.stack([cv.z_hi for cv in cur]), np.full((n, k), 2 * self._ugv_half[2]), u_t[..., 2]])
        ta, ob, reach, need = self._tests_tables
        dxy = segment_distance_2d(p0[ta], p1[ta], p0[ob], p1[ob])                        # (T, K)
        dxy = np.maximum(dxy - reach[:, None], 0.0)
        dz = np.maximum(np.maximum(lo[ta] - hi[ob], lo[ob] - hi[ta]), 0.0)
        doubt = np.hypot(dxy, dz) < need[:, None]
        tests = self._tests
        for ti in np.flatnonzero(doubt.any(axis=1)).tolist():
            kind, a, b = tests[ti]
            rows = np.flatnonzero(doubt[ti])
            if kind == "tg":
                bad = self._tether_near_body_doubtful(cur[a], every, ugv[:, b], c, rows)
            elif kind == "ut":
                bad = self._curve_near_doubtful(cur[b], every, _point_curves(uav[:, a]), need_ut, rows)
            else:
                bad = self._curve_near_doubtful(cur[a], every, cur[b], c, rows)
            if bad.any():
                return False
        return True

    # --- pieces --------------------------------------------------------------------------------
    def _curves(self, g: NDArray[np.float64], u: NDArray[np.float64]) -> "_TetherCurves":
        reel = self.team.reel_positions(g)
        straight = self.model.tether.model == "straight"
        L = None if straight else self.team.tether_lengths(reel, u)
        hi = np.maximum(reel[:, 2], u[:, 2])
        lo = np.minimum(reel[:, 2], u[:, 2]) if straight else lowest_bound(reel, u, L)
        return _TetherCurves(reel, u, L, lo, hi)

    def _all_curves(self, ugv: NDArray[np.float64], uav: NDArray[np.float64]) -> list["_TetherCurves"]:
        """Every team's tethers at ``(K, N, 3)`` states, computed in one batch (element-wise the same as
        :meth:`_curves` team by team)."""
        k = ugv.shape[0]
        g = ugv.transpose(1, 0, 2).reshape(-1, 3)
        u = uav.transpose(1, 0, 2).reshape(-1, 3)
        allc = self._curves(g, u)
        out = []
        for t in range(self.n):
            s = slice(t * k, (t + 1) * k)
            out.append(_TetherCurves(allc.reel[s], allc.uav[s], None if allc.length is None else allc.length[s],
                                     allc.z_lo[s], allc.z_hi[s]))
        return out

    def _uav_body_distance(self, u: NDArray[np.float64], g: NDArray[np.float64]) -> NDArray[np.float64]:
        """Distance [m] from UAV centres ``(K, 3)`` to UGV bodies at poses ``(K, 3)``."""
        c, s = np.cos(g[:, 2]), np.sin(g[:, 2])
        dx, dy = u[:, 0] - g[:, 0], u[:, 1] - g[:, 1]
        loc = np.stack([c * dx + s * dy, -s * dx + c * dy, u[:, 2] - self._ugv_half[2]], 1)
        return _boxes_distance_local(loc, self._ugv_half)

    def _tether_near_body(self, cur: "_TetherCurves", sel: NDArray[np.int64], g: NDArray[np.float64],
                          clearance: float) -> NDArray[np.bool_]:
        """``(len(sel),)`` True where tether ``sel`` comes within ``clearance`` of the UGV body at ``g``."""
        need = clearance + BOUND_MARGIN
        # level 0: the strip over the chord vs the body's circumscribed cylinder
        dxy = segment_distance_2d(cur.reel[sel, :2], cur.uav[sel, :2], g[:, :2], g[:, :2])
        dz = np.maximum(cur.z_lo[sel] - 2 * self._ugv_half[2], 0.0)
        doubt = np.flatnonzero(np.hypot(np.maximum(dxy - self._ugv_reach, 0.0), dz) < need)
        return self._tether_near_body_doubtful(cur, sel, g, clearance, doubt)

    def _tether_near_body_doubtful(self, cur: "_TetherCurves", sel: NDArray[np.int64], g: NDArray[np.float64],
                                   clearance: float, doubt: NDArray[np.int64]) -> NDArray[np.bool_]:
        """:meth:`_tether_near_body` past level 0: ``doubt`` the positions in ``sel`` its bound left."""
        out = np.zeros(sel.size, dtype=bool)
        if doubt.size == 0:
            return out
        pts = cur.sample(sel[doubt], self.model.tether.resolution)            # (D, n, 3)
        c, s = np.cos(g[doubt, 2])[:, None], np.sin(g[doubt, 2])[:, None]
        dx, dy = pts[..., 0] - g[doubt, 0][:, None], pts[..., 1] - g[doubt, 1][:, None]
        loc = np.stack([c * dx + s * dy, -s * dx + c * dy, pts[..., 2] - self._ugv_half[2]], -1)
        out[doubt] = (_boxes_distance_local(loc, self._ugv_half) < clearance).any(axis=1)
        return out

    def _curve_near(self, a: "_TetherCurves", sel: NDArray[np.int64], b: "_TetherCurves", need: float
                    ) -> NDArray[np.bool_]:
        """``(len(sel),)`` True where curve ``a[sel[k]]`` and curve ``b[k]`` come closer than ``need`` [m]."""
        margin = need + BOUND_MARGIN
        # level 0: strips over the plan chords, height ranges
        dxy = segment_distance_2d(a.reel[sel, :2], a.uav[sel, :2], b.reel[:, :2], b.uav[:, :2])
        dz = np.maximum(np.maximum(a.z_lo[sel] - b.z_hi, b.z_lo - a.z_hi[sel]), 0.0)
        doubt = np.flatnonzero(np.hypot(dxy, dz) < margin)
        return self._curve_near_doubtful(a, sel, b, need, doubt)

    def _curve_near_doubtful(self, a: "_TetherCurves", sel: NDArray[np.int64], b: "_TetherCurves", need: float,
                             doubt: NDArray[np.int64]) -> NDArray[np.bool_]:
        """:meth:`_curve_near` past level 0: ``doubt`` the positions in ``sel`` its bound left."""
        out = np.zeros(sel.size, dtype=bool)
        if doubt.size == 0:
            return out
        margin = need + BOUND_MARGIN
        # level 1: sub-arc strips
        m1 = ARC_POINTS - 1
        aa, ab = a.arc_subset(sel[doubt]), b.arc_subset(doubt)
        A = _arc_view(aa, doubt.size, m1)
        B = _arc_view(ab, doubt.size, m1)
        dxy1 = segment_distance_2d(A[0][:, :, None], A[1][:, :, None], B[0][:, None, :], B[1][:, None, :])
        dz1 = np.maximum(np.maximum(A[2][:, :, None] - B[3][:, None, :], B[2][:, None, :] - A[3][:, :, None]), 0.0)
        close = np.hypot(dxy1, dz1) < margin                                  # (D, m1, m1)
        bad_shape = ~(aa.ok & ab.ok)
        out[doubt[bad_shape]] = True
        rows = np.flatnonzero(close.any(axis=(1, 2)) & ~bad_shape)
        if rows.size == 0:
            return out
        # level 2: the close sub-arcs sampled, segment against segment
        res = self.model.tether.resolution
        pa = a.sample(sel[doubt[rows]], res, per_arc=True)                   # (R, m1, s+1, 3)
        pb = b.sample(doubt[rows], res, per_arc=True)
        # every close pair of sub-arcs of every row at once: (P, s+1, 3) each
        r, ia, ib = np.nonzero(close[rows])
        sa, sb = pa[r, ia], pb[r, ib]
        d = segment_distance_3d(sa[:, :-1, None, :], sa[:, 1:, None, :], sb[:, None, :-1, :], sb[:, None, 1:, :])
        out[doubt[rows[r[(d < need).any(axis=(1, 2))]]]] = True
        return out


@dataclass(frozen=True)
class _Screen:
    """Outcome of :meth:`MultiTeamChecker._quick_screen` for a state that it does not reject: per team,
    ``clear`` (UGV and UAV clear of every box), ``uav_clear``; ``close``: for the UGVs measured box by
    box, which boxes come within the grown footprint's reach of the UGV centre."""

    clear: NDArray[np.bool_]
    uav_clear: NDArray[np.bool_]
    close: dict[int, NDArray[np.bool_]]


class _TetherCurves:
    """Tethers (or UAV centres as degenerate curves) at K states with their enclosures."""

    def __init__(self, reel: NDArray, uav: NDArray, length: NDArray | None, z_lo: NDArray, z_hi: NDArray,
                 point: bool = False) -> None:
        self.reel, self.uav, self.length, self.z_lo, self.z_hi, self.point = reel, uav, length, z_lo, z_hi, point
        self._arcs = None

    def take(self, idx: NDArray[np.int64]) -> "_TetherCurves":
        out = _TetherCurves(self.reel[idx], self.uav[idx], None if self.length is None else self.length[idx],
                            self.z_lo[idx], self.z_hi[idx], self.point)
        return out

    def arc_subset(self, idx: NDArray[np.int64]):
        """Level-1 enclosure (:func:`arc_bounds`) of curves ``idx``."""
        if self.point:
            p = self.uav[idx]
            k = p.shape[0]
            m1 = ARC_POINTS - 1
            xy = np.repeat(p[:, :2], m1, axis=0)
            z = np.repeat(p[:, 2], m1)
            p3 = np.repeat(p, m1, axis=0)
            from tether_planner.tether_shape import ArcBounds

            return ArcBounds(a_xy=xy, b_xy=xy, a3=p3, b3=p3, z_lo=z, z_hi=z, lowest_z=p[:, 2], ok=np.ones(k, bool))
        return arc_bounds(self.reel[idx], self.uav[idx], None if self.length is None else self.length[idx], ARC_POINTS)

    def sample(self, idx: NDArray[np.int64], res: float, per_arc: bool = False) -> NDArray[np.float64]:
        """Points of curves ``idx`` uniform in arc length, about ``res`` [m] apart: ``(K, n, 3)``, or
        with ``per_arc`` ``(K, ARC_POINTS - 1, s + 1, 3)`` (each sub-arc with its end points)."""
        m1 = ARC_POINTS - 1
        if self.point:
            p = self.uav[idx]
            return np.repeat(p[:, None, None, :], m1, 1).repeat(2, 2) if per_arc else p[:, None, :].repeat(2, 1)
        L = (np.linalg.norm(self.uav[idx] - self.reel[idx], axis=1) if self.length is None else self.length[idx])
        longest = float(np.nanmax(L)) if L.size else 0.0
        per = max(1, math.ceil(longest / max(res, 1e-6) / m1)) if math.isfinite(longest) else 1
        n = m1 * per + 1
        if self.length is None:
            shapes = straight_shapes(self.reel[idx], self.uav[idx], n)
        else:
            shapes = catenary_shapes(self.reel[idx], self.uav[idx], self.length[idx], n)
        pts = shapes.points
        if not per_arc:
            return pts
        cols = np.arange(m1)[:, None] * per + np.arange(per + 1)[None, :]
        return pts[:, cols, :]


def _point_curves(p: NDArray[np.float64]) -> _TetherCurves:
    return _TetherCurves(p, p, None, p[:, 2].copy(), p[:, 2].copy(), point=True)


def _arc_view(ab, k: int, m1: int):
    return (ab.a_xy.reshape(k, m1, 2), ab.b_xy.reshape(k, m1, 2), ab.z_lo.reshape(k, m1), ab.z_hi.reshape(k, m1))


#: Depth [m] by which :meth:`MultiTeamChecker._quick_screen` wants a robot inside a box before it rejects
#: a state without the team's own test, or clear of it before it skips that test (far above rounding, so
#: both always agree).
QUICK_MARGIN = 1e-6
#: Spacing [m] of the grid of :func:`_plan_field`, and the most points it has (coarser in larger worlds).
PLAN_FIELD_STEP = 0.02
PLAN_FIELD_MAX_POINTS = 400_000
_PLAN_FIELDS: dict[bytes, tuple] = {}


def _plan_field(boxes, mask: NDArray[np.bool_], lo: NDArray[np.float64], hi: NDArray[np.float64], cap: float) -> tuple:
    """The plan distance [m] from the points of a grid over the world's plan bounds and 1 m around to the
    nearest box of ``boxes`` where ``mask`` (0 inside), capped at ``cap`` [m] (only whether a distance
    is small matters: each box fills only the grid points within ``cap`` of it), as a flat array in
    x-major order, with the grid's origin, inverse spacing, size and the slack of a lookup (the largest
    distance of a point from its nearest grid point, the distance being 1-Lipschitz, plus
    :data:`QUICK_MARGIN`). The spacing is :data:`PLAN_FIELD_STEP`, coarser in worlds so large that the
    grid would exceed :data:`PLAN_FIELD_MAX_POINTS`. Kept per world (boxes, mask, bounds and cap)."""
    key = b"".join(np.ascontiguousarray(a).tobytes() for a in (boxes.centers, boxes.half, boxes.cos_yaw, boxes.sin_yaw,
                                                                mask, lo[:2], hi[:2], np.array([cap])))
    got = _PLAN_FIELDS.get(key)
    if got is not None:
        return got
    x0, y0 = float(lo[0]) - 1.0, float(lo[1]) - 1.0
    wx, wy = float(hi[0]) + 1.0 - x0, float(hi[1]) + 1.0 - y0
    step = max(PLAN_FIELD_STEP, math.sqrt(wx * wy / PLAN_FIELD_MAX_POINTS))
    nx, ny = int(math.ceil(wx / step)) + 1, int(math.ceil(wy / step)) + 1
    d2 = np.full((nx, ny), cap * cap)
    ext_x = np.abs(boxes.cos_yaw) * boxes.half[:, 0] + np.abs(boxes.sin_yaw) * boxes.half[:, 1]
    ext_y = np.abs(boxes.sin_yaw) * boxes.half[:, 0] + np.abs(boxes.cos_yaw) * boxes.half[:, 1]
    for j in np.flatnonzero(mask):
        cx, cy = boxes.centers[j, 0], boxes.centers[j, 1]
        i0, i1 = (max(0, int(math.floor((cx - ext_x[j] - cap - x0) / step))),
                  min(nx, int(math.ceil((cx + ext_x[j] + cap - x0) / step)) + 1))
        k0, k1 = (max(0, int(math.floor((cy - ext_y[j] - cap - y0) / step))),
                  min(ny, int(math.ceil((cy + ext_y[j] + cap - y0) / step)) + 1))
        if i0 >= i1 or k0 >= k1:
            continue
        dx = (x0 + step * np.arange(i0, i1))[:, None] - cx
        dy = (y0 + step * np.arange(k0, k1))[None, :] - cy
        c, s = boxes.cos_yaw[j], boxes.sin_yaw[j]
        qx = np.maximum(np.abs(c * dx + s * dy) - boxes.half[j, 0], 0.0)
        qy = np.maximum(np.abs(c * dy - s * dx) - boxes.half[j, 1], 0.0)
        np.minimum(d2[i0:i1, k0:k1], qx * qx + qy * qy, out=d2[i0:i1, k0:k1])
    field = array("d", np.sqrt(d2).ravel().tobytes())
    got = (field, x0, y0, 1.0 / step, nx, ny, step * math.sqrt(0.5) * (1 + 1e-9) + QUICK_MARGIN)
    if len(_PLAN_FIELDS) >= 16:
        _PLAN_FIELDS.clear()
    _PLAN_FIELDS[key] = got
    return got


#: Most verdicts a cache of :class:`MultiTeamChecker` keeps (then it starts afresh).
CACHE_SIZE = 50_000
#: A team's own verdict at one state (:meth:`MultiTeamChecker._own_state`).
_OWN_BAD, _OWN_ROBOTS, _OWN_TETHER, _OWN_OK = 0, 1, 2, 3


def _remember(cache: dict, key: bytes, value) -> None:
    if len(cache) >= CACHE_SIZE:
        cache.clear()
    cache[key] = value
