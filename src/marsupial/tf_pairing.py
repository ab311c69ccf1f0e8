"""Pairing odometry with carrier ground truth by stamp, for the recorder's ``map -> odom`` (pure).

``map -> odom`` at a stamp is the carrier's ground truth composed with the inverse odometry at
the same stamp: what a perfect global localizer would publish. Messages of the two streams arrive
in any order; :class:`MapOdomPairing` keeps a short history of each and emits one transform per
odometry message as soon as a ground-truth sample within ``tolerance_ns`` is known.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from marsupial_core import frames

__all__ = ["MapOdomPairing"]


class MapOdomPairing:
    """Odometry / ground-truth pairing (stamps [ns], poses ``(t [m], q xyzw)``).

    Args:
        tolerance_ns: largest stamp difference of a pair [ns].
        history: samples kept per stream.
    """

    def __init__(self, tolerance_ns: int, history: int = 200) -> None:
        self.tolerance_ns = int(tolerance_ns)
        self._gt: deque[list] = deque(maxlen=history)
        self._odom: deque[list] = deque(maxlen=history)

    def add_odom(self, stamp_ns: int, position, quaternion, frame: str):
        """An odometry sample (``frame``: its parent frame id); returns ``(stamp, frame, t, q)`` of
        ``map -> frame`` when it pairs now, else None."""
        entry = [int(stamp_ns), np.asarray(position, float), np.asarray(quaternion, float), frame, False]
        self._odom.append(entry)
        gt = self._nearest(self._gt, entry[0])
        return self._emit(entry, gt) if gt is not None else None

    def add_ground_truth(self, stamp_ns: int, position, quaternion):
        """A carrier ground-truth sample in ``map``; returns a transform as :meth:`add_odom` when it
        completes the pair of an odometry sample not emitted yet, else None."""
        gt = [int(stamp_ns), np.asarray(position, float), np.asarray(quaternion, float)]
        self._gt.append(gt)
        entry = self._nearest(self._odom, gt[0])
        if entry is not None and not entry[4]:
            return self._emit(entry, gt)
        return None

    @staticmethod
    def _emit(entry: list, gt: list):
        t, p, q, frame, _ = entry
        entry[4] = True
        mp, mq = frames.odom_in_map_from((p, q), (gt[1], gt[2]))
        return t, frame, mp, mq

    def _nearest(self, history: deque, t: int):
        """Entry of ``history`` (stamp first) nearest to ``t`` within the tolerance, or None."""
        best, best_dt = None, self.tolerance_ns
        for entry in reversed(history):
            dt = abs(entry[0] - t)
            if dt <= best_dt:
                best, best_dt = entry, dt
            if entry[0] < t - self.tolerance_ns:
                break
        return best
