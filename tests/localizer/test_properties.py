"""Property tests over wide random inputs, bad ones included."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from tether_localizer import METHODS, Status, estimate

pytestmark = pytest.mark.filterwarnings("error")

NAN_MAKING = (Status.NAN_INPUT | Status.NEGATIVE_LENGTH | Status.LENGTH_OUT_OF_RANGE
              | Status.ELEVATION_OUT_OF_RANGE)

special = st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0, math.pi / 2, -math.pi / 2,
                           1e-300, 1e6, -1e6])
lengths = st.one_of(st.floats(-10.0, 1e4), special)
angles = st.one_of(st.floats(-4.0, 4.0), special)
quat_component = st.one_of(st.floats(-1.5, 1.5), special)
tensions = st.one_of(st.floats(-10.0, 1e4), special)


@st.composite
def unit_or_not_quats(draw):
    q = draw(st.tuples(quat_component, quat_component, quat_component, quat_component))
    if draw(st.booleans()):
        n = math.sqrt(sum(v * v for v in q)) if all(math.isfinite(v) for v in q) else 0.0
        if 0.0 < n < math.inf:
            q = tuple(v / n for v in q)
    return q


def _check(est, n):
    pos, cov, status = est.position, est.covariance, np.asarray(est.status)
    pos = pos.reshape(n, 3)
    cov = cov.reshape(n, 3, 3)
    status = status.reshape(n)
    finite = np.isfinite(pos).all(axis=1)
    # finite output or a non-ok status
    assert np.all(finite | (status != 0))
    ok = status == 0
    assert np.isfinite(cov[ok]).all()
    for i in np.flatnonzero(finite):
        c = cov[i]
        if not np.isfinite(c).all():
            assert status[i] != 0
            continue
        np.testing.assert_allclose(c, c.T, rtol=0, atol=0)
        eig = np.linalg.eigvalsh(c)
        assert eig.min() >= -1e-9 * max(1.0, abs(eig).max())
    # NaN position only with a status that says so
    assert np.all(finite | (status != 0))
    return status, finite


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(method=st.sampled_from(METHODS), L=lengths, th=angles, ph=angles, q=unit_or_not_quats(),
       T=st.one_of(st.none(), tensions))
def test_single_reading_never_raises(method, L, th, ph, q, T):
    est = estimate(method, L, th, ph, q, tension=T)
    status, finite = _check(est, 1)
    if method == "catenary" and not status[0] & NAN_MAKING:
        assert finite[0]  # catenary always has an estimate (maybe a fallback) for usable angles


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data(), n=st.integers(1, 40))
def test_vector_never_raises_and_matches_scalar_status(data, n):
    L = data.draw(hnp.arrays(float, n, elements=lengths))
    th = data.draw(hnp.arrays(float, n, elements=angles))
    ph = data.draw(hnp.arrays(float, n, elements=angles))
    q = np.array([data.draw(unit_or_not_quats()) for _ in range(n)], dtype=float)
    T = data.draw(hnp.arrays(float, n, elements=tensions))
    for method in METHODS:
        est = estimate(method, L, th, ph, q, tension=T if method == "catenary" else None)
        status, _ = _check(est, n)
        for i in range(0, n, 7):
            one = estimate(method, float(L[i]), float(th[i]), float(ph[i]), tuple(q[i]),
                           float(T[i]) if method == "catenary" else None)
            assert one.status == status[i]
