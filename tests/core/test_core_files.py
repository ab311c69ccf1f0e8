"""marsupial_core: world format, tether codec, frame conventions, validators; no rclpy, no pybullet."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from marsupial_core import frames, tether, validate
from marsupial_core.world import WorldFileError, builtin_world_names, load_world, parse_world


def test_core_imports_neither_rclpy_nor_pybullet() -> None:
    code = ("import sys, marsupial_core, marsupial_core.transforms, marsupial_core.world, marsupial_core.frames, "
            "marsupial_core.tether, marsupial_core.validate; from marsupial_core.world import load_world; "
            "load_world('studio'); print(sorted(m for m in ('rclpy', 'pybullet') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_builtin_worlds_and_sim_reexport() -> None:
    assert {"studio", "cluttered", "hall"} <= set(builtin_world_names())
    from marsupial_sim import world_file

    assert world_file.load_world is load_world and world_file.WorldFileError is WorldFileError
    w = load_world("cluttered")
    assert w.name == "cluttered" and w.obstacles


@pytest.mark.parametrize("patch,match", [
    ({"obstacles": [{"name": "a", "center": [0, 0, 0], "size": [1, 0, 1]}]}, r"obstacles\[0\]\.size\[1\]"),
    ({"colour": 1}, r"unknown field\(s\) \['colour'\]"),
    ({"bounds": {"min": [0, 0, 0], "max": [1, "x", 1]}}, r"bounds\.max\[1\]: expected a finite number"),
    ({"ground": 1}, "ground: expected true or false"),
])
def test_world_errors_name_the_field(patch, match) -> None:
    data = {"name": "w", "bounds": {"min": [0, 0, 0], "max": [1, 1, 1]}}
    data.update(patch)
    with pytest.raises(WorldFileError, match=match):
        parse_world(data, "w.yaml")


def test_unknown_world_lists_builtin() -> None:
    with pytest.raises(WorldFileError, match="studio"):
        load_world("no_such_world")


def test_tether_codec_round_trip_and_errors() -> None:
    r = tether.TetherReading(1.5, 0.6, -0.2, 0.8)
    names, pos, eff = tether.encode_tether_state(r)
    assert names == ["tether_length", "tether_elevation", "tether_azimuth"] and eff == [0.8]
    assert tether.decode_tether_state(names, pos, eff) == r
    # any order, tension unknown
    back = tether.decode_tether_state(names[::-1], pos[::-1], [])
    assert back.as_tuple()[:3] == (1.5, 0.6, -0.2) and math.isnan(back.tension)
    assert tether.encode_tether_state(back)[2] == []
    with pytest.raises(tether.TetherStateError, match="tether_azimuth"):
        tether.decode_tether_state(names[:2], pos[:2])
    with pytest.raises(tether.TetherStateError, match="no position"):
        tether.decode_tether_state(names, pos[:1])


def test_frame_conventions_match_the_sim_defaults() -> None:
    from marsupial_sim.config import ReelConfig, UavConfig

    assert tuple(UavConfig().tether_attach_body_m) == frames.UAV_TETHER_ATTACHMENT
    assert tuple(ReelConfig().mount_xyz_m) == frames.DEFAULT_REEL_MOUNT_XYZ
    assert tuple(ReelConfig().mount_rpy_rad) == frames.DEFAULT_REEL_MOUNT_RPY
    assert frames.floor_z_in_reel() == -0.45
    c = np.array([1.0, 2.0, 3.0])
    np.testing.assert_allclose(frames.attachment_from_centre(c), [1.0, 2.0, 2.95])
    np.testing.assert_allclose(frames.centre_from_attachment(frames.attachment_from_centre(c)), c)
    t, q = frames.odom_in_map(load_world("cluttered").ugv_start)
    s = load_world("cluttered").ugv_start
    np.testing.assert_allclose(t, [s.x, s.y, 0.0])
    t2, q2 = frames.odom_in_map((s.x, s.y, s.yaw))
    np.testing.assert_allclose(q, q2)


def test_validators_name_the_field() -> None:
    class MyError(ValueError):
        pass

    assert validate.number(2, "a.b", positive=True, error=MyError) == 2.0
    with pytest.raises(MyError, match=r"a\.b: expected a number > 0"):
        validate.number(0, "a.b", positive=True, error=MyError)
    with pytest.raises(MyError, match="expected a finite number"):
        validate.number(True, "a.b", error=MyError)
    with pytest.raises(MyError, match=r"v\[1\]: expected a finite number"):
        validate.vector([1, "x", 2], "v", 3, error=MyError)
    with pytest.raises(MyError, match=r"m: unknown field\(s\) \['z'\]"):
        validate.mapping({"z": 1}, "m", {"x"}, error=MyError)
    with pytest.raises(MyError, match=r"m\.x: required"):
        validate.mapping({}, "m", {"x"}, {"x"}, error=MyError)
    with pytest.raises(MyError, match="expected one of"):
        validate.choice("c", "k", ("a", "b"), error=MyError)
    with pytest.raises(MyError, match="non-negative integer"):
        validate.integer(-1, "n", nonneg=True, error=MyError)
