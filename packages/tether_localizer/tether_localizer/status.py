"""Per-reading status flags of the tether localizer.

``Status`` is an :class:`enum.IntFlag`: a reading's status is the OR of every condition that
applies, ``0`` (``ok``) when nothing is wrong. Each flag has a short lowercase word (its name in
lower case) used in CSV files and diagnostics; several flags are joined with ``+``.

Flags that make the position NaN: ``nan_input``, ``negative_length``, ``length_out_of_range``,
``elevation_out_of_range``, ``bad_reel_attitude``,
and, for ``paper``, any flag but the warning ``model_mismatch`` (it has no fallback). ``catenary`` falls back to ``straight`` (flag
``fallback_straight``, inflated covariance) when no usable tension figure remains.
"""

from __future__ import annotations

import enum

import numpy as np


class Status(enum.IntFlag):
    """Conditions found while localizing one reading (OR-ed together; ``OK == 0``)."""

    OK = 0
    #: length, elevation or azimuth is NaN or infinite.
    NAN_INPUT = 1 << 0
    #: paid-out length below zero.
    NEGATIVE_LENGTH = 1 << 1
    #: |elevation| > 90 deg.
    ELEVATION_OUT_OF_RANGE = 1 << 2
    #: quaternion not finite or not of unit norm (|q| off by more than 1e-3).
    BAD_QUATERNION = 1 << 3
    #: lean angle at or below the tether angle (or leaning toward the reel): tension from the
    #: force balance is singular or negative.
    SINGULAR_TENSION = 1 << 4
    #: tether within 1e-6 rad of vertical at the UAV: azimuth and the lean-angle tension are
    #: meaningless.
    VERTICAL_TETHER = 1 << 5
    #: ``catenary`` used the straight model (with inflated covariance) instead.
    FALLBACK_STRAIGHT = 1 << 6
    #: tension figure is zero or so small that the catenary parameter degenerates (level UAV).
    SLACK_TETHER = 1 << 7
    #: reel tension measured but unusable (negative, infinite, or no catenary fits it).
    BAD_TENSION = 1 << 8
    #: reel tension fits two catenaries and nothing tells them apart; the taut one was used.
    TENSION_AMBIGUOUS = 1 << 9
    #: ``paper`` only: elevation <= 0, below the vertex the published model assumes at the reel.
    NONPOSITIVE_ELEVATION = 1 << 10
    #: paid-out length above ``MAX_LENGTH_M`` (10 km): no real tether, and its squares overflow.
    LENGTH_OUT_OF_RANGE = 1 << 11
    #: the ``reel_attitude`` given to :func:`estimate` is not a finite unit quaternion.
    BAD_REEL_ATTITUDE = 1 << 12
    #: warning, ``catenary`` only: the horizontal tension is so uncertain (sigma_H / H above
    #: ``SensorNoise.weak_tension_rel``, 0.1) that first order is invalid; the estimate and its
    #: covariance come from the posterior over H (:mod:`tether_localizer.posterior`).
    WEAK_TENSION = 1 << 13
    #: information, ``catenary`` only: part of the tether lies on the floor (``floor_z`` given);
    #: the estimate is the touchdown shape. Not an error.
    GROUNDED = 1 << 14
    #: warning, ``paper`` only: the published model's own arc length ``S = a tan(theta)``
    #: (Eq. 18) and the measured length differ by more than ``paper.MISMATCH_REL`` (25 %) plus 3
    #: sigma of the length: the tether does not leave the reel horizontally, as the model assumes,
    #: and the estimate (still exactly the published one) is off by the missing or extra part of
    #: the catenary.
    MODEL_MISMATCH = 1 << 15

    @property
    def word(self) -> str:
        """Short lowercase word(s) for this status, ``ok`` when no flag is set."""
        return status_word(int(self))


#: Flags, in bit order, with their words.
_FLAGS: tuple[tuple[int, str], ...] = tuple(
    (int(f), f.name.lower()) for f in Status if f.value and (f.value & (f.value - 1)) == 0
)
_WORD_CACHE: dict[int, str] = {}


def status_word(code: int) -> str:
    """Words for a status code: ``ok`` for 0, else the set flags' words joined with ``+``."""
    code = int(code)
    word = _WORD_CACHE.get(code)
    if word is None:
        word = "+".join(name for bit, name in _FLAGS if code & bit) if code else "ok"
        if code & ~sum(bit for bit, _ in _FLAGS):
            word = (word + "+" if code & sum(b for b, _ in _FLAGS) else "") + f"unknown_{code}"
        _WORD_CACHE[code] = word
    return word


def status_words(codes) -> list[str] | str:
    """Words for a scalar code (-> str) or an array of codes (-> list of str, flattened order)."""
    arr = np.asarray(codes)
    if arr.ndim == 0:
        return status_word(int(arr))
    return [status_word(int(c)) for c in arr.ravel()]


def parse_status_word(word: str) -> int:
    """Inverse of :func:`status_word` (``"ok"`` -> 0; unknown words raise ``ValueError``)."""
    if word == "ok":
        return 0
    names = {name: bit for bit, name in _FLAGS}
    code = 0
    for part in word.split("+"):
        if part not in names:
            raise ValueError(f"unknown status word {part!r}")
        code |= names[part]
    return code
