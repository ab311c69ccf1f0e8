"""Covariance consistency of ``catenary`` per horizontal-tension band (``marsupial bench localizer-nees``).

Noisy synthetic studio readings (:mod:`tether_localizer.synthetic`) are localized twice: with the
pure first-order covariance (``weak_tension_rel = inf``) and with the default posterior over the
horizontal tension where first order fails. For each band of true horizontal tension the normalized estimation error squared
``NEES = e^T C^-1 e`` is averaged (3 for a consistent 3-D covariance; larger = overconfident),
next to the mean error and the mean reported standard deviation ``sqrt(tr C)``.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from tether_localizer.estimate import estimate
from tether_localizer.params import LocalizerParams, SensorNoise
from tether_localizer.status import Status
from tether_localizer.synthetic import add_noise, studio_readings

#: the project's simulation noise (reel encoder 1 mm, tether angles 5 mrad, lean 3.5 mrad,
#: reel tension 0.02 N)
SIM_NOISE = SensorNoise(length_m=0.001, elevation_rad=0.005, azimuth_rad=0.005, lean_rad=0.0035,
                        tension_n=0.02)
#: default bands of true horizontal tension [N]
BANDS: tuple[tuple[float, float], ...] = ((0.03, 0.06), (0.06, 0.1), (0.1, 0.2), (0.2, 0.5),
                                          (0.5, 3.0))


def nees(position: np.ndarray, covariance: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """``e^T C^-1 e`` [-] per reading for positions/truth (N, 3) [m] and covariances (N, 3, 3)
    [m^2]."""
    err = position - truth
    return np.einsum("ni,ni->n", err, np.linalg.solve(covariance, err[..., None])[..., 0])


def nees_by_band(noise: SensorNoise, use_tension: bool, n_per_band: int = 4000, seed: int = 1,
                 bands=BANDS, max_length_m: float = 10.0,
                 params: LocalizerParams | None = None,
                 floor_z: float | None = None) -> list[dict[str, float]]:
    """Consistency of ``catenary`` per band of true horizontal tension.

    Readings with a tether longer than ``max_length_m`` [m] (very slack ones in the studio
    cube) and readings that fell back to ``straight`` are left out. Returns one dict per band:
    ``h_lo``, ``h_hi`` [N], ``n``, ``nees_first_order``, ``nees`` (mean, corrected),
    ``err_mean_m``, ``sigma_mean_m`` (first-order and corrected: ``sigma_first_order_m``),
    ``weak_fraction``, ``grounded_fraction`` (readings whose true tether lies on the floor) and
    ``nees_ok_max`` (the largest NEES of a reading reported ``ok`` or ``grounded``; 25 = 5 sigma).

    ``floor_z`` [m] (<= 0) puts a floor under the reel: tethers that would dip below it lie on it
    (touchdown shape, frictionless), and both estimates are given the floor.
    """
    out = []
    first_order = replace(noise, weak_tension_rel=math.inf)
    for lo, hi in bands:
        rng = np.random.default_rng(seed)
        truth = studio_readings(n_per_band, rng, params, h_tension=(lo, hi), floor_z=floor_z)
        m = add_noise(truth, noise, rng)
        tension = m.tension if use_tension else None
        args = (m.length, m.elevation, m.azimuth, m.quat)
        e0 = estimate("catenary", *args, tension=tension, params=params, noise=first_order,
                      floor_z=floor_z)
        e1 = estimate("catenary", *args, tension=tension, params=params, noise=noise,
                      floor_z=floor_z)
        keep = ((truth.length <= max_length_m) & e1.valid
                & ((np.asarray(e1.status) & Status.FALLBACK_STRAIGHT) == 0))
        n = int(keep.sum())
        row = {"h_lo": lo, "h_hi": hi, "n": n}
        if n:
            err = np.linalg.norm(e1.position[keep] - truth.position[keep], axis=1)
            n1 = nees(e1.position[keep], e1.covariance[keep], truth.position[keep])
            st1 = np.asarray(e1.status)[keep]
            ok = (st1 & ~int(Status.GROUNDED)) == 0
            row.update(
                grounded_fraction=float(truth.grounded[keep].mean()),
                nees_ok_max=float(n1[ok].max()) if ok.any() else 0.0,
                nees_first_order=float(nees(e0.position[keep], e0.covariance[keep],
                                            truth.position[keep]).mean()),
                nees=float(n1.mean()),
                err_mean_m=float(err.mean()),
                sigma_first_order_m=float(np.sqrt(np.trace(e0.covariance[keep], axis1=1,
                                                           axis2=2)).mean()),
                sigma_mean_m=float(np.sqrt(np.trace(e1.covariance[keep], axis1=1,
                                                    axis2=2)).mean()),
                weak_fraction=float(((np.asarray(e1.status)[keep] & Status.WEAK_TENSION) != 0).mean()))
        out.append(row)
    return out
