"""Bad input gets an error naming the field."""

from __future__ import annotations

import subprocess
import sys

import pytest

from marsupial_sim import MarsupialSim, SimConfig
from marsupial_sim.world_file import WorldFileError, builtin_world_names, load_world


def test_malformed_world_file_names_the_field(tmp_path, client):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "name: bad\n"
        "bounds: {min: [0, 0, 0], max: [1, 1, 1]}\n"
        "obstacles:\n"
        "  - {name: crate, center: [0.5, 0.5, 0.2], size: [0.3, -0.1, 0.4]}\n")
    with pytest.raises(WorldFileError, match=r"obstacles\[0\]\.size\[1\]"):
        MarsupialSim(client, SimConfig(world=str(bad)))


def test_unknown_world_lists_the_builtin_ones(client):
    with pytest.raises(WorldFileError, match="studio"):
        MarsupialSim(client, SimConfig(world="no_such_world"))


@pytest.mark.parametrize("name", builtin_world_names())
def test_builtin_worlds_load(name):
    assert load_world(name).name == name


@pytest.mark.parametrize("field,value", [
    ("physics_hz", float("nan")),
    ("control_hz", 70.0),
])
def test_bad_config_names_the_field(field, value, client):
    cfg = SimConfig(**{field: value})
    with pytest.raises(ValueError, match=field):
        MarsupialSim(client, cfg)


def test_bad_tether_config_names_the_field(client):
    cfg = SimConfig()
    cfg.tether.segment_length_m = -0.1
    with pytest.raises(ValueError, match="tether.segment_length_m"):
        MarsupialSim(client, cfg)
    cfg = SimConfig()
    cfg.tether.initial_length_m = 0.5    # shorter than the reel-to-UAV distance
    with pytest.raises(ValueError, match="initial_length_m"):
        MarsupialSim(client, cfg)


@pytest.mark.parametrize("group,key,value", [
    ("reel", "mount_xyz_m", (0.0, float("nan"), 0.4)),
    ("uav", "start_offset_reel_m", (1.0, 0.0)),
    ("noise", "angle_noise_rad", -0.1),
    ("gusts", "turbulence_time_constant_s", 0.0),
    ("controller", "pos_kp", (1.0, float("inf"), 1.0)),
])
def test_bad_sub_config_names_the_field(group, key, value):
    cfg = SimConfig()
    setattr(getattr(cfg, group), key, value)
    with pytest.raises(ValueError, match=f"{group}.{key}"):
        cfg.validate()


def test_defaults_validate():
    SimConfig().validate()


def test_package_import_does_not_load_pybullet():
    code = ("import sys, marsupial_sim, marsupial_sim.world_file, marsupial_sim.config, "
            "marsupial_sim.catenary_reference; print('pybullet' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
