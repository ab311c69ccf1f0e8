"""The shared ROS layer's pure parts: parameter checks and descriptors, output health, frame
prefixes and team topic names. No ``rclpy.init()`` here."""

from __future__ import annotations

import math

import pytest

from marsupial_core import frames
from marsupial_ros import params as rp
from marsupial_ros.health import ERROR, OK, WARN, HealthThresholds, OutputHealth, worst

WEIGHT = rp.Spec("uav_weight", 6.0, "UAV weight G [N]", low=0.0, high=1000.0, low_open=True, dynamic=True)
NOISE = rp.Spec("noise_elevation", 0.02, "1-sigma [rad]", low=0.0, high=math.pi)
MOUNT = rp.Spec("reel_mount", [0.0, 0.0, 0.45], "xyz [m]", low=-100.0, high=100.0, lengths=(3, 6, 7))
METHOD = rp.Spec("method", "catenary", "estimator", choices=("straight", "paper", "catenary"))
FLOOR = rp.Spec("floor_z", math.nan, "floor [m]", low=-100.0, high=0.0, nan_ok=True)


def test_integers_are_accepted_for_doubles() -> None:
    v = rp.check(WEIGHT, 6)
    assert v == 6.0 and isinstance(v, float)
    assert rp.check(MOUNT, [0, 0, 1]) == [0.0, 0.0, 1.0]


@pytest.mark.parametrize("spec, value, words", [
    (WEIGHT, 0.0, ["uav_weight", "(0, 1000]", "[N]", "0.0"]),
    (WEIGHT, -1, ["uav_weight", "(0, 1000]"]),
    (WEIGHT, math.inf, ["uav_weight", "finite"]),
    (WEIGHT, math.nan, ["uav_weight"]),
    (WEIGHT, True, ["uav_weight", "True"]),
    (WEIGHT, "6", ["uav_weight", "'6'"]),
    (NOISE, 1e200, ["noise_elevation", "[0, 3.14159]", "1e+200"]),
    (MOUNT, [0.0, 0.0], ["reel_mount", "3 or 6 or 7", "got 2"]),
    (MOUNT, [0.0, "x", 1.0], ["reel_mount[1]", "'x'"]),
    (METHOD, "bogus", ["method", "'bogus'", "catenary"]),
    (METHOD, 3, ["method", "a string"]),
    (FLOOR, 1.0, ["floor_z", "[-100, 0]"]),
])
def test_a_bad_value_is_one_line_naming_the_parameter(spec, value, words) -> None:
    with pytest.raises(rp.ParamError) as exc:
        rp.check(spec, value)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(f"parameter {spec.name}")
    for w in words:
        assert w in msg, msg


def test_nan_only_where_it_means_unset() -> None:
    assert math.isnan(rp.check(FLOOR, math.nan))
    assert rp.check(FLOOR, -0.4) == -0.4


def test_descriptor_states_units_range_and_read_only() -> None:
    d = rp.descriptor(WEIGHT)
    assert d.description == "UAV weight G [N]" and not d.read_only
    assert d.floating_point_range[0].from_value == 0.0 and d.floating_point_range[0].to_value == 1000.0
    assert "> 0" in d.additional_constraints
    n = rp.descriptor(NOISE)
    assert n.read_only
    m = rp.descriptor(METHOD)
    assert "catenary" in m.additional_constraints
    i = rp.descriptor(rp.Spec("seed", 1, "seed", low=0, high=10))
    assert i.integer_range[0].to_value == 10
    # NaN defaults have no FloatingPointRange (rclpy would refuse the NaN)
    assert not rp.descriptor(FLOOR).floating_point_range


def test_diagnostics_period_is_bounded_never_zero() -> None:
    spec = rp.diagnostics_period()
    with pytest.raises(rp.ParamError):
        rp.check(spec, 0.0)
    assert rp.check(spec, 1) == 1.0


def test_health_thresholds_from_parameters_are_checked() -> None:
    values = {s.name: s.default for s in rp.health_specs()}
    assert rp.thresholds_of(values).error_age == 3.0
    with pytest.raises(ValueError, match="error_age"):
        rp.thresholds_of({**values, "health_error_age": 0.5, "health_warn_age": 1.0})


# ------------------------------------------------------------------ output health
def test_output_health_ok_while_publishing_then_warn_then_error() -> None:
    h = OutputHealth("uav/pose_reel", HealthThresholds(warn_age=1.0, error_age=3.0, min_rate=10.0, window=2.0),
                     start=0.0)
    t = 0.0
    while t < 4.0:
        h.published(t)
        t += 0.02                          # 50 Hz
    level, message, values = h.evaluate(4.0)
    assert level == OK and message == ""
    assert 45.0 < float(values["uav/pose_reel.rate_hz"]) < 55.0
    assert values["uav/pose_reel.published"] == 200
    level, message, _ = h.evaluate(5.5)     # 1.5 s without output
    assert level == WARN and "no output for 1.5 s" in message
    level, message, values = h.evaluate(7.5)
    assert level == ERROR and "no output" in message
    assert values["uav/pose_reel.level"] == ERROR
    # not expected (e.g. paused): reported, not judged
    assert h.evaluate(7.5, expected=False)[0] == OK


def test_output_health_never_published_counts_from_the_start() -> None:
    h = OutputHealth("ugv/odom", HealthThresholds(), start=10.0)
    assert h.evaluate(10.5)[0] == OK
    level, message, values = h.evaluate(14.0)
    assert level == ERROR and "no output yet" in message and values["ugv/odom.last_output_age_s"] == "never"


def test_output_health_low_rate_and_drops_warn() -> None:
    h = OutputHealth("x", HealthThresholds(warn_age=10, error_age=20, min_rate=20.0, window=1.0), start=0.0)
    for k in range(10):
        h.published(k * 0.1)               # 10 Hz < 20 Hz
    level, message, _ = h.evaluate(1.0)
    assert level == WARN and "rate" in message
    d = OutputHealth("y", HealthThresholds(max_drop_fraction=0.5, window=5.0), start=0.0)
    d.published(0.1)
    d.dropped(0.2, "stale", n=3)
    d.flagged(0.3, "weak tension")
    level, message, values = d.evaluate(0.5)
    assert level == WARN and "3 of 4 inputs dropped" in message and "stale" in message
    assert values["y.dropped"] == 3 and values["y.flagged"] == 1 and values["y.last_flag"] == "weak tension"


def test_worst_merges() -> None:
    a = (OK, "", {"a": 1})
    b = (ERROR, "b: no output", {"b": 2})
    level, message, values = worst(a, b)
    assert level == ERROR and message == "b: no output" and values == {"a": 1, "b": 2}


def test_bad_thresholds_refused() -> None:
    with pytest.raises(ValueError, match="warn_age"):
        HealthThresholds(warn_age=0.0)
    with pytest.raises(ValueError, match="max_drop_fraction"):
        HealthThresholds(max_drop_fraction=2.0)


# ------------------------------------------------------------------ frames and team topics
def test_frame_prefix() -> None:
    assert frames.prefixed("odom", "") == "odom"
    assert frames.prefixed("odom", "team1") == "team1/odom"
    assert frames.prefixed("reel", "team1/") == "team1/reel"
    assert frames.prefixed("map", "team1/") == "map"
    assert frames.prefixed("team1/odom", "team1") == "team1/odom"
    assert frames.unprefixed("team1/odom", "team1") == "odom"
    assert frames.unprefixed("odom", "team1") == "odom"
    assert frames.unprefixed("map", "team1") == "map"
    assert frames.unprefixed("team2/odom", "team1") is None
    assert frames.unprefixed("team2/odom", "") is None
    assert frames.canonical("team1/odom") == "odom"
    with pytest.raises(ValueError, match="frame_prefix"):
        frames.normalize_prefix("team 1")


def test_team_topics() -> None:
    assert frames.team_topic("/uav/pose", "/") == "/uav/pose"
    assert frames.team_topic("/uav/pose", "/team1") == "/team1/uav/pose"
    assert frames.team_topic("/uav/pose", "team1/") == "/team1/uav/pose"
    assert frames.team_topic("/clock", "/team1") == "/clock"
    assert frames.team_topic("/diagnostics", "/team1") == "/diagnostics"
