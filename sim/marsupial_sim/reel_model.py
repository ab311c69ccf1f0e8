"""The reel's winch (pure): how fast it pays out or reels in, in length or tension mode."""

from __future__ import annotations

import numpy as np

from marsupial_sim.config import ReelConfig, TetherConfig


def filter_tension(filtered_n: float, true_n: float, dt_s: float, reel: ReelConfig) -> float:
    """One step of the load cell's first-order filter (time constant ``tension_filter_tau_s``):
    the filtered reel tension [N] after ``dt_s`` [s] toward ``true_n`` [N]."""
    alpha = dt_s / (reel.tension_filter_tau_s + dt_s)
    return filtered_n + alpha * (true_n - filtered_n)


def reel_length_step(length_m: float, dt_s: float, mode: str, length_cmd_m: float,
                     tension_filtered_n: float, tension_cmd_n: float, reel: ReelConfig,
                     tether: TetherConfig) -> float:
    """The paid-out length [m] after ``dt_s`` [s]: in ``length`` mode toward ``length_cmd_m``, in
    ``tension`` mode at ``tension_gain_m_s_per_n`` per newton of (filtered - commanded) tension;
    the rate clipped at ``max_speed_m_s``, the length to the tether's limits."""
    if mode == "length":
        rate = (length_cmd_m - length_m) / dt_s
    else:
        rate = reel.tension_gain_m_s_per_n * (tension_filtered_n - tension_cmd_n)
    rate = float(np.clip(rate, -reel.max_speed_m_s, reel.max_speed_m_s))
    return float(np.clip(length_m + rate * dt_s, tether.min_length_m, tether.max_length_m))
