"""LocalizerCore against hostile inputs: stamps judged on the node clock, bounded pairing, and
orientation from a bad IMU quaternion never published as measured (issue #13). Pure core, no ROS."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tether_localizer import LocalizerParams, SensorNoise
from tether_localizer.pairing import (UNKNOWN_ROTATION_VARIANCE, LocalizerCore, StampBuffer,
                                      TetherReading, unit_quaternion)
from tether_localizer.synthetic import readings_from_geometry
from ugv_carrier.mount import ReelMount

R = readings_from_geometry([1.0], [1.0], [0.3], [0.5])
Q = tuple(float(v) for v in R.quat[0])


def _reading(t: float, **kw) -> TetherReading:
    vals = dict(length=float(R.length[0]), elevation=float(R.elevation[0]),
                azimuth=float(R.azimuth[0]), tension=float(R.tension[0]))
    vals.update(kw)
    return TetherReading(t, **vals)


def _core(**kw) -> LocalizerCore:
    return LocalizerCore(kw.pop("method", "catenary"), 0.02, 0.5, LocalizerParams(), SensorNoise(),
                         ReelMount(), imu_reference="reel", **kw)


def _accounted(core: LocalizerCore) -> int:
    c = core.counters
    return (c.published_reel + c.unpaired_imu + c.attitude_no_odom + c.stale + c.future + c.bad_stamp
            + c.overflow + c.invalid + len(core.pending))


def test_a_reading_from_the_future_is_dropped_and_never_blocks_the_queue() -> None:
    """The issue's case: one /tether/state stamped 100 s ahead stopped the node for 16.7 s."""
    core = _core()
    assert not core.add_tether(_reading(110.0), now=10.0)
    assert core.counters.future == 1 and not core.pending
    # the readings right behind it are localized at once
    for k in range(5):
        t = 10.0 + 0.03 * k
        core.imu.push(t, Q, now=t)
        core.add_tether(_reading(t), now=t)
        out = core.process(now=t + 0.025)
        assert len(out) == 1, core.counters
    assert _accounted(core) == core.counters.readings


def test_a_reading_within_the_future_window_waits_without_holding_back_others() -> None:
    core = _core()
    core.add_tether(_reading(10.4), now=10.0)          # ahead, but within max_future (0.5 s)
    core.imu.push(10.0, Q, now=10.0)
    core.add_tether(_reading(10.0), now=10.0)
    out = core.process(now=10.03)
    assert len(out) == 1 and out[0]["stamp"] == 10.0     # not stuck behind the early one
    assert len(core.pending) == 1
    assert core.max_wait == pytest.approx(0.52)


def test_far_past_nan_stamps_and_future_imu_are_dropped_and_counted() -> None:
    core = _core()
    assert not core.add_tether(_reading(1.0), now=10.0)
    assert not core.add_tether(_reading(math.nan), now=10.0)
    assert not core.add_tether(_reading(math.inf), now=10.0)
    assert (core.counters.stale, core.counters.bad_stamp) == (1, 2)
    # an IMU sample from the future must not poison "newest" (which would end the wait early)
    assert not core.imu.push(500.0, Q, now=10.0)
    assert core.imu.future == 1 and core.imu.newest == -math.inf
    assert not core.odom.push(math.nan, None, now=10.0) and core.odom.bad_stamp == 1


def test_pending_is_bounded_and_overflow_counted() -> None:
    core = _core(max_pending=10)
    for k in range(25):
        core.add_tether(_reading(10.0 + 0.001 * k), now=10.0)   # no IMU: all wait
    assert len(core.pending) == 10 and core.counters.overflow == 15
    assert _accounted(core) == 25
    core.process(now=11.0)  # all stale now: nothing waits forever
    assert not core.pending and _accounted(core) == 25


@pytest.mark.parametrize("q", [(0.0, 0.0, 0.0, 0.0), (math.nan, 0.0, 0.0, 1.0), (0.0, math.inf, 0.0, 1.0),
                               (0.0, 0.0, 0.0, 2.0), (0.0, 0.0, 0.0, -1.1)])
def test_a_bad_quaternion_is_never_published_as_a_measured_orientation(q) -> None:
    core = _core()
    core.imu.push(10.0, q, now=10.0)
    core.add_tether(_reading(10.0), now=10.0)
    out = core.process(now=10.03)
    assert core.counters.bad_quaternion == 1
    for pose in out:   # catenary falls back to the straight line; its orientation is "unknown"
        assert pose["orientation_known"] is False
        assert pose["rot_var"] == UNKNOWN_ROTATION_VARIANCE
        assert np.isfinite(pose["quaternion"]).all()
        assert np.allclose(pose["quaternion"], [0.0, 0.0, 0.0, 1.0])
        assert "bad_quaternion" in pose["status"]
    assert _accounted(core) == 1


def test_a_good_quaternion_is_published_normalised_and_known() -> None:
    core = _core()
    core.imu.push(10.0, tuple(1.0005 * v for v in Q), now=10.0)   # within the tolerance
    core.add_tether(_reading(10.0), now=10.0)
    (pose,) = core.process(now=10.03)
    assert pose["orientation_known"] is True and pose["rot_var"] == pytest.approx(0.01 ** 2)
    assert np.linalg.norm(pose["quaternion"]) == pytest.approx(1.0)


def test_unit_quaternion_rejects_shapes_and_types() -> None:
    assert unit_quaternion(None) is None and unit_quaternion("abcd") is None
    assert unit_quaternion((0.0, 0.0, 1.0)) is None
    np.testing.assert_allclose(unit_quaternion((0, 0, 0, 1)), [0, 0, 0, 1])


def test_nan_readings_are_counted_and_the_output_health_says_so() -> None:
    """Three seconds of NaN readings: no pose, and the core's output health is an error that
    says where the readings went (the node's diagnostics can report it)."""
    core = _core()
    for k in range(100):
        t = 10.0 + 0.03 * k
        core.imu.push(t, Q, now=t)
        core.add_tether(_reading(t, length=math.nan), now=t)
        assert core.process(now=t + 0.025) == []
    assert core.counters.invalid == 100
    level, msg = core.output_health(now=13.0)
    assert level == "error" and "invalid 100" in msg and "never" in msg
    core.add_tether(_reading(13.0), now=13.0)
    core.imu.push(13.0, Q, now=13.0)
    assert len(core.process(now=13.03)) == 1
    assert core.output_health(now=13.5) == ("ok", "publishing")


@pytest.mark.parametrize("kw, field", [({"max_skew": 0.0}, "max_skew"), ({"stale_timeout": math.nan}, "stale_timeout"),
                                       ({"max_future": -1.0}, "max_future"), ({"max_pending": 0}, "max_pending")])
def test_core_parameters_out_of_range_name_the_parameter(kw, field) -> None:
    args = {"max_skew": 0.02, "stale_timeout": 0.5}
    extra = {k: v for k, v in kw.items() if k not in args}
    args.update({k: v for k, v in kw.items() if k in args})
    with pytest.raises(ValueError, match=field):
        LocalizerCore("catenary", args["max_skew"], args["stale_timeout"], LocalizerParams(), SensorNoise(),
                      ReelMount(), **extra)


def test_stamp_buffer_default_judges_against_now() -> None:
    b = StampBuffer()
    assert b.push(1.0, "a", now=1.0) and not b.push(100.0, "b", now=1.0)
    assert b.received == 1 and b.future == 1
