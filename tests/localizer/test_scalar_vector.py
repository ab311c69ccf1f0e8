"""The pure-math one-reading path agrees with the vectorized path, bad readings included."""

from __future__ import annotations

import numpy as np
import pytest

from tether_localizer import METHODS, estimate


@pytest.mark.parametrize("with_tension", [False, True])
@pytest.mark.parametrize("method", METHODS)
def test_scalar_matches_vector(method, with_tension, mixed):
    L, th, ph, q, T = mixed
    tension = T if with_tension else None
    vec = estimate(method, L, th, ph, q, tension=tension)
    assert vec.position.shape == (len(L), 3)
    assert vec.covariance.shape == (len(L), 3, 3)
    assert vec.status.shape == (len(L),)
    for i in range(len(L)):
        one = estimate(method, float(L[i]), float(th[i]), float(ph[i]), tuple(q[i]),
                       None if tension is None else float(tension[i]))
        assert isinstance(one.status, int)
        assert one.position.shape == (3,) and one.covariance.shape == (3, 3)
        assert one.status == vec.status[i], (i, one.status_words(), vec.status_words()[i])
        np.testing.assert_allclose(one.position, vec.position[i], rtol=1e-12, atol=1e-13,
                                   err_msg=f"reading {i}")
        np.testing.assert_allclose(one.covariance, vec.covariance[i], rtol=1e-10, atol=1e-15,
                                   err_msg=f"reading {i}")


def test_zero_dim_arrays_and_broadcasting():
    a = estimate("catenary", np.float64(2.0), 0.6, 0.1, np.array([0.0, 0.2, 0.0, 0.98]))
    b = estimate("catenary", np.array(2.0), np.array(0.6), 0.1, np.array([0.0, 0.2, 0.0, 0.98]))
    assert b.position.shape == (3,) and isinstance(b.status, int)
    np.testing.assert_allclose(a.position, b.position, rtol=1e-13)
    c = estimate("catenary", np.array([2.0, 3.0]), 0.6, 0.1, np.array([0.0, 0.2, 0.0, 0.98]))
    assert c.position.shape == (2, 3)


def test_programming_errors_raise():
    with pytest.raises(ValueError):
        estimate("nope", 1.0, 0.5, 0.0, (0, 0, 0, 1))
    with pytest.raises(ValueError):
        estimate("straight", np.ones(3), np.ones(4), 0.0)
    with pytest.raises(ValueError):
        estimate("paper", np.ones(3), np.ones(3), 0.0, np.ones((3, 3)))
