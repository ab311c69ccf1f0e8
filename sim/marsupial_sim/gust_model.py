"""Wind on the UAV (pure): a steady wind plus first-order (Gauss-Markov) turbulence, and the drag
it puts on the airframe."""

from __future__ import annotations

import math

import numpy as np

from marsupial_sim.config import GustConfig, UavConfig


def turbulence_step(turb_m_s: np.ndarray, dt_s: float, gusts: GustConfig,
                    rng: np.random.Generator) -> np.ndarray:
    """The turbulence velocity [m/s] (3,) after ``dt_s`` [s]: ``a x + sqrt(1 - a^2) sigma n`` with
    ``a = exp(-dt / tau)``, stationary with standard deviation ``turbulence_std_m_s``."""
    a = math.exp(-dt_s / gusts.turbulence_time_constant_s)
    return a * turb_m_s + math.sqrt(1 - a * a) * gusts.turbulence_std_m_s * rng.normal(size=3)


def drag_force(wind_m_s: np.ndarray, uav_vel_m_s: np.ndarray, gusts: GustConfig,
               uav: UavConfig) -> np.ndarray:
    """Quadratic drag [N] (3,) on the UAV in ``wind_m_s`` moving at ``uav_vel_m_s`` (map frame):
    ``0.5 rho C_d A |v_rel| v_rel``."""
    rel = wind_m_s - uav_vel_m_s
    return 0.5 * gusts.air_density_kg_m3 * uav.drag_area_m2 * float(np.linalg.norm(rel)) * rel
