"""The tether length as a planning variable (``TetherOptions.length_rule = "planned"``).

With the ``"planned"`` rule every state carries its own paid-out tether length ``L`` [m], one more
state dimension (bounds ``TetherOptions.min_length .. max_length``) chosen by the planner instead of
a rule of the chord. The rules (pure numpy, no OMPL, no rclpy):

- a state is valid only when ``max(chord, min_length) <= L <= max_length`` (``L`` shorter than the
  straight reel-UAV distance is ``Reason.TETHER_TOO_SHORT``; a chord beyond ``max_length`` stays
  ``Reason.TETHER_TOO_LONG``) and the catenary of *that* length passes the usual tether checks
  (clearance from boxes, floor margin);
- along a straight motion ``a -> b`` the length changes linearly with the other coordinates and
  ``|L_b - L_a| <= payout_rate * duration`` (:func:`payout_ok`), where the duration [s] is the longer of
  the UGV's and the UAV's travel times at their nominal speeds (:func:`motion_duration`). Every
  interpolated state of the motion is checked with its interpolated length.

Where a state has no length of its own (start and goal unless given, API calls without lengths) the
``"slack"`` rule's length is its default; :func:`choose_lengths` finds a valid length when that one
is not (for instance a tauter tether near full reach, where the rule would let the tether sag onto
the floor).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tether_planner.options import TeamModel

#: Tolerance of the rule ``L >= chord`` [m] (rounding of the chord; a taut tether has ``L == chord``).
LENGTH_TOLERANCE: float = 1e-9
#: Tolerance of the pay-out rule ``|dL| <= payout_rate * duration`` [m].
PAYOUT_TOLERANCE: float = 1e-9
#: Relative slacks ``L / max(chord, min_length) - 1`` tried by :func:`length_candidates` after the
#: rule's length (dimensionless): from nearly taut to very slack.
CANDIDATE_SLACKS: tuple[float, ...] = (0.0005, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5)


def motion_duration(model: TeamModel, ugv_a: ArrayLike, uav_a: ArrayLike, ugv_b: ArrayLike,
                    uav_b: ArrayLike) -> float:
    """Duration [s] of the straight motion ``a -> b`` at the robots' nominal speeds.

    The UGV drives and turns at once (as OMPL interpolates SE(2)): its time is the longer of plan
    distance / ``UgvModel.speed`` and turn / ``UgvModel.yaw_rate``; the UAV's is its distance /
    ``UavModel.speed``; the motion lasts the longer of the two.

    Args:
        model: robots (speeds in m/s, turning rate in rad/s).
        ugv_a, ugv_b: ``(3,)`` UGV poses ``x, y, yaw`` [m, rad].
        uav_a, uav_b: ``(3,)`` UAV positions [m].

    Returns:
        The duration [s] (inf for non-finite input).
    """
    ga, gb = np.asarray(ugv_a, dtype=float), np.asarray(ugv_b, dtype=float)
    ua, ub = np.asarray(uav_a, dtype=float), np.asarray(uav_b, dtype=float)
    d_xy = math.hypot(float(gb[0] - ga[0]), float(gb[1] - ga[1]))
    dyaw = abs((float(gb[2] - ga[2]) + math.pi) % (2.0 * math.pi) - math.pi)
    d_uav = math.sqrt(float(((ub - ua) ** 2).sum()))
    t = max(d_xy / model.ugv.speed, dyaw / model.ugv.yaw_rate, d_uav / model.uav.speed)
    return t if math.isfinite(t) else math.inf


def max_payout(model: TeamModel, ugv_a: ArrayLike, uav_a: ArrayLike, ugv_b: ArrayLike, uav_b: ArrayLike) -> float:
    """Largest length change [m] the reel can make during the motion ``a -> b``:
    ``TetherOptions.payout_rate`` [m/s] times :func:`motion_duration` [s]."""
    return model.tether.payout_rate * motion_duration(model, ugv_a, uav_a, ugv_b, uav_b)


def payout_ok(model: TeamModel, ugv_a: ArrayLike, uav_a: ArrayLike, ugv_b: ArrayLike, uav_b: ArrayLike,
              length_a: float, length_b: float) -> bool:
    """True when the reel can change the length from ``length_a`` to ``length_b`` [m] during the
    motion ``a -> b``: ``|length_b - length_a| <= payout_rate * duration`` (:func:`max_payout`)."""
    dl = abs(float(length_b) - float(length_a))
    if not math.isfinite(dl):
        return False
    return dl <= max_payout(model, ugv_a, uav_a, ugv_b, uav_b) + PAYOUT_TOLERANCE


def payout_rates(model: TeamModel, ugv: ArrayLike, uav: ArrayLike, lengths: ArrayLike) -> NDArray[np.float64]:
    """``(W - 1,)`` pay-out rate [m/s] each motion of a path needs: ``|dL| / duration`` (0 where
    nothing moves and the length stays; inf where the length changes without motion).

    Args:
        ugv: ``(W, 3)`` UGV poses [m, rad]; uav: ``(W, 3)`` UAV positions [m]; lengths: ``(W,)`` [m].
    """
    g = np.atleast_2d(np.asarray(ugv, dtype=float))
    u = np.atleast_2d(np.asarray(uav, dtype=float))
    L = np.asarray(lengths, dtype=float).reshape(-1)
    out = np.zeros(max(len(L) - 1, 0))
    for i in range(len(out)):
        dl = abs(float(L[i + 1] - L[i]))
        t = motion_duration(model, g[i], u[i], g[i + 1], u[i + 1])
        out[i] = dl / t if t > 0 else (0.0 if dl == 0 else math.inf)
    return out


def length_candidates(chord: ArrayLike, rule: ArrayLike, model: TeamModel) -> NDArray[np.float64]:
    """``(K, C)`` lengths [m] to try for states of chord ``chord`` [m] (``(K,)``): the rule's length
    ``rule`` first (clipped to ``[max(chord, min_length), max_length]``), then the taut end
    ``max(chord, min_length)`` times ``1 + s`` for each ``s`` of :data:`CANDIDATE_SLACKS` (capped at
    ``max_length``), then ``max_length``."""
    t = model.tether
    c = np.asarray(chord, dtype=float).reshape(-1)
    lo = np.maximum(c, t.min_length)
    first = np.clip(np.asarray(rule, dtype=float).reshape(-1), lo, t.max_length)
    cols = [first] + [np.minimum(lo * (1.0 + s), t.max_length) for s in CANDIDATE_SLACKS]
    cols.append(np.full_like(c, t.max_length))
    return np.stack(cols, axis=1)


def candidate_codes(checker, ugv: ArrayLike, uav: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.int_]]:
    """Every candidate length of each state (:func:`length_candidates`) and its reason code.

    Args:
        checker: a :class:`~tether_planner.checker.TeamChecker` (its ``reasons`` with ``lengths``).
        ugv: ``(K, 3)`` UGV poses [m, rad]; uav: ``(K, 3)`` UAV positions [m].

    Returns:
        ``(K, C)`` lengths [m] and ``(K, C)`` :class:`~tether_planner.checker.Reason` codes (0 = valid).
    """
    g = np.atleast_2d(np.asarray(ugv, dtype=float))
    u = np.atleast_2d(np.asarray(uav, dtype=float))
    g, u = np.broadcast_arrays(g, u)
    reel = checker.reel_positions(g)
    chord = np.linalg.norm(u - reel, axis=1)
    cand = length_candidates(chord, checker.tether_lengths(reel, u), checker.model)
    k, c = cand.shape
    codes = checker.reasons(np.repeat(g, c, axis=0), np.repeat(u, c, axis=0), lengths=cand.reshape(-1))
    return cand, codes.reshape(k, c)


def choose_lengths(checker, ugv: ArrayLike, uav: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.int_]]:
    """A valid length [m] for each state: the rule's length (:meth:`TeamChecker.tether_lengths`,
    clipped to ``[max(chord, min_length), max_length]``) when the state is valid with it, otherwise the
    valid candidate of :func:`length_candidates` nearest to it.

    Returns:
        ``(K,)`` lengths [m] (the clipped rule's length where no candidate is valid) and ``(K,)``
        reason codes: 0 where a valid length was found, else the code of the rule's length.
    """
    cand, codes = candidate_codes(checker, ugv, uav)
    return _pick(cand, codes)


def _pick(cand: NDArray[np.float64], codes: NDArray[np.int_]) -> tuple[NDArray[np.float64], NDArray[np.int_]]:
    """:func:`choose_lengths` from the candidates and their codes."""
    ok = codes == 0
    dist = np.where(ok, np.abs(cand - cand[:, :1]), np.inf)
    j = np.argmin(dist, axis=1)
    rows = np.arange(cand.shape[0])
    found = ok[rows, j]
    lengths = np.where(found, cand[rows, j], cand[:, 0])
    return lengths, np.where(found, 0, codes[:, 0]).astype(int)


def valid_lengths(checker, ugv: ArrayLike, uav: ArrayLike, most: int = 6) -> list[float]:
    """Up to ``most`` distinct valid lengths [m] of one state (``(3,)`` UGV pose, ``(3,)`` UAV
    position), the one :func:`choose_lengths` picks first, then the others from taut to slack (a goal
    region over the length)."""
    cand, codes = candidate_codes(checker, np.asarray(ugv, dtype=float)[None, :], np.asarray(uav, dtype=float)[None, :])
    first, _ = _pick(cand, codes)
    vals = sorted({round(float(v), 9) for v in cand[0][codes[0] == 0]})
    if not vals:
        return []
    head = float(first[0])
    out = [head] + [v for v in vals if abs(v - head) > 1e-6]
    return out[:max(1, int(most))]
