"""Fuzz: the localizer node's core fed hostile message streams (hypothesis). Every stream ends in
counted outcomes, never a traceback, never a pose that is wrong without saying so (issue #13)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from marsupial_core.tether import TETHER_JOINTS, TetherStateError
from tether_localizer import LocalizerParams, SensorNoise
from tether_localizer.pairing import (UNKNOWN_ROTATION_VARIANCE, LocalizerCore, TetherReading,
                                      parse_tether_state)
from ugv_carrier.mount import ReelMount
from ugv_carrier.pose import Pose3D

SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

hostile = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.floats(-10, 10),
                    st.sampled_from([0.0, -0.0, 1e-300, 1e300, -1e300, math.nan, math.inf, -math.inf]))
sane = st.floats(0.05, 6.0)
quats = st.one_of(
    st.tuples(hostile, hostile, hostile, hostile),
    st.sampled_from([(0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 2.0), (math.nan, 0, 0, 1), (0, math.inf, 0, 1)]),
    st.tuples(st.floats(-0.2, 0.2), st.floats(-0.2, 0.2), st.floats(-0.2, 0.2), st.just(1.0)).map(
        lambda q: tuple(v / math.sqrt(sum(x * x for x in q)) for v in q)))
# stamps relative to the node clock: near, far past, far future, non-finite
offsets = st.one_of(st.floats(-0.1, 0.1), st.floats(-1e3, 1e3), st.sampled_from([100.0, -100.0, math.nan, math.inf]))

event = st.one_of(
    st.tuples(st.just("tether"), offsets, st.one_of(sane, hostile), st.one_of(st.floats(-1.6, 1.6), hostile),
              st.one_of(st.floats(-3.2, 3.2), hostile), st.one_of(st.floats(0, 5), hostile)),
    st.tuples(st.just("imu"), offsets, quats),
    st.tuples(st.just("odom"), offsets, st.tuples(hostile, hostile, hostile), quats),
    st.tuples(st.just("tick"), st.floats(0.0, 2.0)),
)


def _accounted(core: LocalizerCore) -> int:
    c = core.counters
    return (c.published_reel + c.unpaired_imu + c.attitude_no_odom + c.stale + c.future + c.bad_stamp
            + c.overflow + c.invalid + len(core.pending))


@SETTINGS
@given(st.lists(event, max_size=60), st.sampled_from(["straight", "paper", "catenary"]),
       st.sampled_from(["reel", "odom"]))
# found by this test in CI: an odometry quaternion of 1.3e154 overflowed its squared norm, so the
# "normalized" quaternion was zero and the published pose NaN
@example(events=[("tether", 0.0, 1.0, 0.0, 0.0, 0.0), ("tether", 0.0, 1.0, 0.0, 0.0, 0.0),
                 ("odom", 0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.3407807929942597e+154)),
                 ("tether", 0.0, 1.0, 0.0, 0.0, 0.0)], method="straight", imu_reference="reel")
def test_any_message_stream_gives_counted_outcomes_and_honest_poses(events, method, imu_reference) -> None:
    core = LocalizerCore(method, 0.02, 0.5, LocalizerParams(), SensorNoise(), ReelMount(),
                         imu_reference=imu_reference, max_pending=20)
    now = 100.0
    for ev in events:
        kind = ev[0]
        if kind == "tick":
            now += ev[1]
        elif kind == "tether":
            _, off, length, el, az, tension = ev
            core.add_tether(TetherReading(now + off, length, el, az, tension), now)
        elif kind == "imu":
            core.imu.push(now + ev[1], ev[2], now)
        else:
            try:
                pose = Pose3D.from_arrays(ev[2], ev[3], [0.0] * 36)
            except ValueError:
                continue   # the node refuses the message (counted bad_message there)
            core.odom.push(now + ev[1], pose, now)
        for pose in core.process(now):
            assert np.isfinite(pose["position"]).all()
            assert np.isfinite(pose["cov_position"]).all()
            assert pose["stamp"] <= now + core.max_future and now - pose["stamp"] <= core.stale_timeout
            q = np.asarray(pose["quaternion"], dtype=float)
            assert np.isfinite(q).all() and abs(float(q @ q) - 1.0) < 1e-6
            if not pose["orientation_known"]:
                assert pose["rot_var"] == UNKNOWN_ROTATION_VARIANCE
            else:
                assert pose["rot_var"] == core.noise.lean_rad ** 2
    assert _accounted(core) == core.counters.readings
    assert len(core.pending) <= 20
    level, message = core.output_health(now)
    assert level in ("ok", "warn", "error") and "\n" not in message


@SETTINGS
@given(st.lists(st.one_of(st.sampled_from(TETHER_JOINTS), st.text(max_size=12)), max_size=6),
       st.lists(hostile, max_size=6), st.lists(hostile, max_size=3))
def test_any_joint_state_parses_or_names_what_is_missing(names, position, effort) -> None:
    try:
        r = parse_tether_state(names, position, effort, 1.0)
    except TetherStateError as exc:
        assert "joint" in str(exc)
        return
    assert isinstance(r, TetherReading) and r.stamp_ns == 1_000_000_000


@SETTINGS
@given(st.lists(st.floats(0.0, 10.0), max_size=300), st.floats(-1.0, 11.0), st.floats(0.0, 0.5))
def test_stamp_buffer_finds_the_nearest_sample(stamps, query, skew) -> None:
    """The sorted buffer's binary search matches a scan of the kept samples."""
    from tether_localizer.pairing import StampBuffer

    b = StampBuffer(maxlen=50)
    for s in stamps:
        b.push(s, s, now=20.0)
    kept = [s for s, _ in b.items]
    assert kept == sorted(kept) and len(kept) == min(len(stamps), 50)
    assert b.newest == (max(kept) if kept else -math.inf)
    got = b.nearest(query, skew)
    best = min((abs(s - query) for s in kept if abs(s - query) <= skew), default=None)
    if best is None:
        assert got is None
    else:
        assert got is not None and abs(got - query) == best
