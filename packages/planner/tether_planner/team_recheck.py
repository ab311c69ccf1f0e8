"""Dense independent re-check of a joint multi-team path: contacts with the world and between teams.

A joint path is ``(W, N, 3)`` UGV poses and UAV positions, vertex ``k`` of every team reached together
(:mod:`tether_planner.teams`). The re-check

- runs the single-team dense re-check (:func:`~tether_planner.revalidate.revalidate_path`) on each team's
  own path (world contacts, tether length, floor);
- re-interpolates the joint path so no robot point of any team moves more than ``step`` [m] between
  checked instants, recomputes every tether with the re-check's sampler
  (:func:`~tether_planner.tether_shape.catenary_polylines`: ``tether_step`` spacing, at least 65 points,
  the vertex included) and counts, per pair of teams, the **tether crossings**: episodes (runs of
  consecutive instants) where the two polylines come within :data:`CONTACT_DISTANCE` of each other. Two
  tethers that pass through each other between two instants come within half their relative
  displacement (at most ``2 * step``) at one of them, so a pass-through is always counted;
- counts the other contacts between teams: a UAV sphere (radius only) touching another team's tether,
  UAV or UGV body, UGV bodies overlapping (no clearance).

It shares only the tether's shape definition and the exact segment distance with the planner; the
culling (axis-aligned boxes of 16-segment chunks) and the sampling are its own, not the planner's
enclosures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tether_planner.checker import TeamChecker, interpolate_states, wrap_angle
from tether_planner.options import TeamModel
from tether_planner.revalidate import MIN_TETHER_POINTS, revalidate_path
from tether_planner.team_rules import rects_overlap, segment_distance_3d
from tether_planner.tether_shape import catenary_polylines, straight_shapes
from tether_planner.world import World

#: Distance between tether centrelines counted as contact [m] (about two tether diameters; also half the
#: largest relative displacement of two tethers between checked instants at the default ``step``).
CONTACT_DISTANCE = 0.02
#: Tether distances are measured exactly up to this [m] (beyond, only "farther" is known).
REPORT_LIMIT = 0.25
#: Segments per culling chunk of a polyline.
CHUNK = 16
#: Joint instants per vectorized batch.
BATCH = 256


@dataclass
class TeamRecheck:
    """Outcome of :func:`recheck_teams`.

    Attributes:
        ok: nothing touches (each team's own re-check passes, no crossing, no contact between teams).
        reason: first failure (``"ok"`` when none).
        crossings: tether crossings (contact episodes of two teams' tethers), over all pairs.
        contacts: other contact episodes between teams (UAV-tether, UAV-UAV, UAV-UGV, UGV-UGV).
        own_failures: teams whose own dense re-check failed.
        checked_instants: joint instants checked.
        min_tether_distance: least distance between two teams' tethers met [m], capped at
            :data:`REPORT_LIMIT` (inf with one team).
    """

    ok: bool
    reason: str
    crossings: int
    contacts: int
    own_failures: list[str] = field(default_factory=list)
    checked_instants: int = 0
    min_tether_distance: float = float("inf")

    def to_dict(self) -> dict:
        return {"ok": self.ok, "reason": self.reason, "crossings": self.crossings, "contacts": self.contacts,
                "own_failures": list(self.own_failures), "checked_instants": self.checked_instants,
                "min_tether_distance_m": None if not math.isfinite(self.min_tether_distance)
                else round(self.min_tether_distance, 4)}


def _episodes(flags: NDArray[np.bool_]) -> int:
    """Runs of True in a 1-D boolean array."""
    if flags.size == 0:
        return 0
    f = flags.astype(np.int8)
    return int(f[0] + (np.diff(f) == 1).sum())


def _polyline_distance(pa: NDArray[np.float64], pb: NDArray[np.float64], limit: float) -> NDArray[np.float64]:
    """``(K,)`` least distance between polylines ``pa[k]`` and ``pb[k]`` (``(K, n, 3)``) where it is below
    ``limit`` [m], else ``limit`` (chunks whose axis-aligned boxes are ``limit`` apart are skipped)."""
    k = pa.shape[0]

    def chunks(p):
        pad = (-(p.shape[1] - 1)) % CHUNK
        a, b = p[:, :-1], p[:, 1:]
        if pad:
            a = np.concatenate([a, np.repeat(a[:, -1:], pad, 1)], 1)
            b = np.concatenate([b, np.repeat(b[:, -1:], pad, 1)], 1)
        a = a.reshape(k, -1, CHUNK, 3)
        b = b.reshape(k, -1, CHUNK, 3)
        lo = np.minimum(a.min(2), b.min(2))
        hi = np.maximum(a.max(2), b.max(2))
        return a, b, lo, hi

    a0, a1, alo, ahi = chunks(pa)
    b0, b1, blo, bhi = chunks(pb)
    near = ((alo[:, :, None] <= bhi[:, None] + limit) & (blo[:, None] <= ahi[:, :, None] + limit)).all(-1)
    out = np.full(k, limit)
    ks, ia, ib = np.nonzero(near)
    for s in range(0, ks.size, 512):
        kk, aa, bb = ks[s:s + 512], ia[s:s + 512], ib[s:s + 512]
        d = segment_distance_3d(a0[kk, aa][:, :, None], a1[kk, aa][:, :, None],
                                b0[kk, bb][:, None, :], b1[kk, bb][:, None, :]).min(axis=(1, 2))
        np.minimum.at(out, kk, d)
    return out


def _points_to_polyline(p: NDArray[np.float64], poly: NDArray[np.float64]) -> NDArray[np.float64]:
    """``(K,)`` distance from points ``(K, 3)`` to polylines ``(K, n, 3)``."""
    a, b = poly[:, :-1], poly[:, 1:]
    d = b - a
    den = (d * d).sum(-1)
    t = np.clip(np.where(den > 0, ((p[:, None] - a) * d).sum(-1) / np.where(den > 0, den, 1.0), 0.0), 0.0, 1.0)
    q = a + d * t[..., None]
    return np.sqrt(((p[:, None] - q) ** 2).sum(-1)).min(axis=1)


def recheck_teams(world: World, ugv: ArrayLike, uav: ArrayLike, model: TeamModel | None = None,
                  names: list[str] | None = None, step: float = 0.02, tether_step: float = 0.02) -> TeamRecheck:
    """Re-check a joint path densely (see the module docstring).

    Args:
        world: the scene.
        ugv: ``(W, N, 3)`` UGV poses of the joint vertices [m, rad].
        uav: ``(W, N, 3)`` UAV positions [m].
        model: robots and tether (every team).
        names: team names for messages (default ``team1`` ...).
        step: largest displacement of any robot point between checked instants [m].
        tether_step: spacing of the tether points [m].
    """
    model = model or TeamModel()
    G = np.asarray(ugv, dtype=float)
    U = np.asarray(uav, dtype=float)
    if G.ndim != 3 or G.shape != U.shape or G.shape[2] != 3 or G.shape[0] == 0:
        return TeamRecheck(False, f"malformed joint path: UGV {G.shape}, UAV {U.shape}", 0, 0)
    if not (np.isfinite(G).all() and np.isfinite(U).all()):
        return TeamRecheck(False, "joint path has non-finite values", 0, 0)
    n = G.shape[1]
    names = names or [f"team{i + 1}" for i in range(n)]
    truth = TeamChecker(world, model, tether_aware=True, check_ugv=True)
    own = []
    first = "ok"
    for i in range(n):
        rv = revalidate_path(truth, G[:, i], U[:, i])
        if not rv.ok:
            own.append(names[i])
            if first == "ok":
                first = f"{names[i]}: {rv.reason}"
    # joint instants
    m = model
    reach = max(math.hypot(m.ugv.length / 2, m.ugv.width / 2), math.hypot(*m.ugv.reel_offset[:2]))
    gs, us = [G[:1]], [U[:1]]
    for w in range(len(G) - 1):
        d = 0.0
        for i in range(n):
            d = max(d, float(np.linalg.norm(U[w + 1, i] - U[w, i])),
                    float(np.hypot(*(G[w + 1, i, :2] - G[w, i, :2]))) + reach * abs(float(wrap_angle(G[w + 1, i, 2] - G[w, i, 2]))))
        k = max(1, math.ceil(d / step))
        t = np.arange(1, k + 1) / k
        gi = np.empty((k, n, 3))
        ui = np.empty((k, n, 3))
        for i in range(n):
            gi[:, i], ui[:, i] = interpolate_states(G[w, i], U[w, i], G[w + 1, i], U[w + 1, i], t)
        gs.append(gi)
        us.append(ui)
    GG, UU = np.vstack(gs), np.vstack(us)
    total = len(GG)
    if n < 2:
        return TeamRecheck(not own, first, 0, 0, own, total)
    r = m.uav.radius
    half = np.array([m.ugv.length / 2, m.ugv.width / 2, m.ugv.height / 2])
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    tt_contact = {p: np.zeros(total, bool) for p in pairs}
    other = {p: np.zeros(total, bool) for p in pairs}
    min_tt = float("inf")
    for s0 in range(0, total, BATCH):
        g, u = GG[s0:s0 + BATCH], UU[s0:s0 + BATCH]
        polys = []
        for i in range(n):
            reel = truth.reel_positions(g[:, i])
            L = truth.tether_lengths(reel, u[:, i])
            finite = L[np.isfinite(L)]
            longest = float(finite.max()) if finite.size else 1.0
            npts = int(min(max(MIN_TETHER_POINTS, math.ceil(longest / tether_step) + 1), 4 * m.tether.max_points))
            shp = (straight_shapes(reel, u[:, i], npts) if m.tether.model == "straight"
                   else catenary_polylines(reel, u[:, i], L, npts))
            polys.append(shp.points)
        for (i, j) in pairs:
            d = _polyline_distance(polys[i], polys[j], limit=REPORT_LIMIT)
            min_tt = min(min_tt, float(d.min()))
            tt_contact[(i, j)][s0:s0 + len(g)] = d <= CONTACT_DISTANCE
            bad = _points_to_polyline(u[:, i], polys[j]) < r
            bad |= _points_to_polyline(u[:, j], polys[i]) < r
            bad |= np.linalg.norm(u[:, i] - u[:, j], axis=1) < 2 * r
            for a, b in ((i, j), (j, i)):
                c, sn = np.cos(g[:, b, 2]), np.sin(g[:, b, 2])
                dx, dy = u[:, a, 0] - g[:, b, 0], u[:, a, 1] - g[:, b, 1]
                loc = np.stack([c * dx + sn * dy, -sn * dx + c * dy, u[:, a, 2] - half[2]], 1)
                q = np.maximum(np.abs(loc) - half, 0.0)
                bad |= (q * q).sum(1) < r * r
            bad |= rects_overlap(g[:, i], g[:, j], m.ugv.length, m.ugv.width, 0.0)
            other[(i, j)][s0:s0 + len(g)] = bad
    crossings = sum(_episodes(v) for v in tt_contact.values())
    contacts = sum(_episodes(v) for v in other.values())
    if first == "ok":
        for (i, j) in pairs:
            if tt_contact[(i, j)].any():
                k = int(np.argmax(tt_contact[(i, j)]))
                first = f"tethers of {names[i]} and {names[j]} cross (instant {k} of {total})"
                break
            if other[(i, j)].any():
                k = int(np.argmax(other[(i, j)]))
                first = f"{names[i]} and {names[j]} touch (UAV, UGV or UAV-tether; instant {k} of {total})"
                break
    ok = not own and crossings == 0 and contacts == 0
    return TeamRecheck(ok, first, crossings, contacts, own, total, min_tt)
