"""LocalizerParams and SensorNoise refuse values the estimators cannot use (issue #13): a zero
weight divided by, a noise of 1e200 squared, NaN or inf. One message naming the field."""

from __future__ import annotations

import math

import pytest
from tether_localizer import LocalizerParams, SensorNoise, estimate


@pytest.mark.parametrize("field", ["uav_weight_n", "tether_density_kg_m", "gravity_m_s2"])
@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, 1e200, "6", True, None])
def test_physical_parameters_out_of_range(field, bad) -> None:
    with pytest.raises(ValueError, match=rf"^LocalizerParams\.{field}: expected a finite number in \(0, "):
        LocalizerParams(**{field: bad})


@pytest.mark.parametrize("field", ["length_m", "elevation_rad", "azimuth_rad", "lean_rad", "tension_n"])
@pytest.mark.parametrize("bad", [0.0, 1e-12, -0.01, math.nan, math.inf, 1e200])
def test_noise_out_of_range(field, bad) -> None:
    """A noise-free sensor (0) is refused too: the tension fusion would be 0/0 (NaN covariance)."""
    with pytest.raises(ValueError, match=rf"^SensorNoise\.{field}: expected a finite number in \[1e-09, "):
        SensorNoise(**{field: bad})


def test_fallback_rel_range() -> None:
    SensorNoise(fallback_rel=0.0)
    for bad in (-0.01, math.nan, math.inf, 11.0):
        with pytest.raises(ValueError, match=r"^SensorNoise\.fallback_rel: expected a finite number in \[0, 10\]"):
            SensorNoise(fallback_rel=bad)


def test_weak_tension_rel_may_be_inf_but_not_nan_or_zero() -> None:
    SensorNoise(weak_tension_rel=math.inf)
    for bad in (math.nan, 0.0, -1.0):
        with pytest.raises(ValueError, match="SensorNoise.weak_tension_rel"):
            SensorNoise(weak_tension_rel=bad)


def test_floor_friction_range() -> None:
    LocalizerParams(floor_friction=0.0)
    with pytest.raises(ValueError, match="floor_friction"):
        LocalizerParams(floor_friction=-0.1)


@pytest.mark.parametrize("method", ["straight", "paper", "catenary"])
def test_extreme_but_valid_parameters_give_finite_or_flagged_estimates(method) -> None:
    """The range edges never give a traceback nor an inf 'ok'."""
    for p, n in ((LocalizerParams(uav_weight_n=1e5, tether_density_kg_m=100.0, gravity_m_s2=100.0),
                  SensorNoise(length_m=1e3, elevation_rad=2 * math.pi, azimuth_rad=2 * math.pi,
                              lean_rad=2 * math.pi, tension_n=1e5, fallback_rel=10.0)),
                 (LocalizerParams(uav_weight_n=1e-9, tether_density_kg_m=1e-9, gravity_m_s2=1e-9),
                  SensorNoise(1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 0.0))):
        est = estimate(method, 2.0, 0.6, 0.1, (0.0, 0.1, 0.0, math.sqrt(1 - 0.01)), 1.0, p, n)
        if est.status_words() == "ok":
            assert all(math.isfinite(v) for v in est.position)
            assert all(math.isfinite(v) for row in est.covariance for v in row)
