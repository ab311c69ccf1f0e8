"""Reel mount construction and validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ugv_carrier.mount import DEFAULT_REEL_TRANSLATION, ReelMount


def test_default_mount() -> None:
    m = ReelMount()
    np.testing.assert_allclose(m.translation, DEFAULT_REEL_TRANSLATION)
    np.testing.assert_allclose(m.quaternion, [0, 0, 0, 1])
    np.testing.assert_allclose(m.to_base([1.0, 0.0, 0.0]), [1.0, 0.0, 0.45])


def test_from_list_forms() -> None:
    a = ReelMount.from_list([0.1, 0.2, 0.3])
    b = ReelMount.from_list([0.1, 0.2, 0.3, 0.0, 0.0, math.pi / 2])
    c = ReelMount.from_list([0.1, 0.2, 0.3, 0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)])
    np.testing.assert_allclose(a.rotation_matrix, np.eye(3))
    np.testing.assert_allclose(b.rotation_matrix, c.rotation_matrix, atol=1e-12)
    np.testing.assert_allclose(b.rpy, [0, 0, math.pi / 2], atol=1e-12)
    np.testing.assert_allclose(b.to_base([[1, 0, 0], [0, 1, 0]]), [[0.1, 1.2, 0.3], [-0.9, 0.2, 0.3]],
                               atol=1e-12)


@pytest.mark.parametrize("values, match", [
    ([0.0, 0.0], "3, 6 or 7"),
    ([0.0, float("nan"), 0.0], "finite"),
    ([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], "zero norm"),
])
def test_bad_mounts_raise(values, match) -> None:
    with pytest.raises(ValueError, match=match):
        ReelMount.from_list(values)
