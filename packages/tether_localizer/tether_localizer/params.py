"""Physical parameters and sensor noise of the tether localizer (dataclasses with units)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class LocalizerParams:
    """Physical constants of the tethered UAV. Defaults are the paper's (Sec. V).

    Attributes:
        uav_weight_n: UAV weight ``G`` [N] (paper: 6 N, Fotokite Pro).
        tether_density_kg_m: tether linear density ``rho`` [kg/m] (paper: 0.0061 kg/m).
        gravity_m_s2: gravitational acceleration ``g`` [m/s^2].
        floor_friction: friction coefficient ``mu`` [-] between the tether and the floor (used
            only when ``floor_z`` is given: the reel tension of a tether lying on the floor may
            differ from the airborne horizontal tension by up to ``mu rho g`` per metre lying).
    """

    uav_weight_n: float = 6.0
    tether_density_kg_m: float = 0.0061
    gravity_m_s2: float = 9.81
    floor_friction: float = 0.5

    @property
    def weight_per_length(self) -> float:
        """Tether weight per metre ``rho * g`` [N/m]."""
        return self.tether_density_kg_m * self.gravity_m_s2


@dataclass(frozen=True, slots=True)
class SensorNoise:
    """One-sigma sensor noise used to propagate covariance and weight the tension figures.

    The defaults are assumptions for a Fotokite-class system (the paper gives no noise figures):
    a reel encoder good to a couple of centimetres including tether stretch, a tether angle
    sensor good to about one degree, an attitude estimate good to about half a degree, and a reel
    tension measurement good to 0.1 N.

    Attributes:
        length_m: paid-out length [m] (default 0.02).
        elevation_rad: tether elevation at the UAV [rad] (default 0.02, about 1.1 deg).
        azimuth_rad: tether azimuth [rad] (default 0.02).
        lean_rad: lean angle derived from the attitude quaternion [rad] (default 0.01).
        tension_n: reel tension [N] (default 0.1).
        fallback_rel: when ``catenary`` falls back to ``straight``, an isotropic model-error
            standard deviation of ``fallback_rel * length`` [m per m] is added (default 0.1).
        weak_tension_rel: fused relative uncertainty ``sigma_H / H`` of the horizontal tension
            [-] above which ``catenary`` adds the sigma-point spread of the position in ``H``
            beyond the first-order term and flags ``weak_tension`` (default 0.1; ``math.inf``
            gives the pure first-order covariance).
    """

    length_m: float = 0.02
    elevation_rad: float = 0.02
    azimuth_rad: float = 0.02
    lean_rad: float = 0.01
    tension_n: float = 0.1
    fallback_rel: float = 0.1
    weak_tension_rel: float = 0.1
