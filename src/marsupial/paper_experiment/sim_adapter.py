"""The PyBullet simulator (``marsupial_sim``) behind the experiment's ``SimHandle`` interface.

The studio world is loaded with the UGV parked so that the grid fits (see ``grid.py``); the reel
runs in constant-tension mode; the UAV starts near the first target. "UAV position" means the
tether attachment point (what the tether measures; 5 cm under the centre of mass by default),
for the estimate, the ground truth and the target alike.
"""

from __future__ import annotations

import logging
import math
import tempfile
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml

from marsupial.paper_experiment.experiment import ExperimentConfig, run_experiment
from marsupial.paper_experiment.grid import grid_targets, obstacles_in_the_way, park_pose_for_grid
from marsupial.paper_experiment.runner import Reading

log = logging.getLogger(__name__)


def _quat_matrix(q) -> np.ndarray:
    x, y, z, w = (float(v) for v in q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


class PyBulletHandle:
    """``SimHandle`` over a :class:`marsupial_sim.simulation.MarsupialSim` (owns its client)."""

    def __init__(self, sim_config) -> None:
        from marsupial_sim.client import connect
        from marsupial_sim.simulation import MarsupialSim

        self._client = connect(gui=False)
        try:
            self.sim = MarsupialSim(self._client, sim_config)
        except Exception:
            self._client.disconnect()
            raise
        w = self.sim.world
        self.bounds_min = np.asarray(w.bounds_min, float)
        self.bounds_max = np.asarray(w.bounds_max, float)

    @property
    def time(self) -> float:
        return self.sim.time

    def step(self) -> None:
        self.sim.step()

    def reading(self) -> Reading:
        f = self.sim.read_sensors()
        return Reading(f.stamp, f.tether_length, f.tether_elevation, f.tether_azimuth,
                       tuple(f.imu_orientation), f.tension)

    def uav_truth(self) -> np.ndarray:
        gt = self.sim.ground_truth()
        return np.asarray(gt.reel_position, float) + _quat_matrix(gt.reel_orientation) @ \
            np.asarray(gt.uav_position_reel, float)

    def reel_pose(self) -> tuple[np.ndarray, np.ndarray]:
        gt = self.sim.ground_truth()
        return np.asarray(gt.reel_position, float), _quat_matrix(gt.reel_orientation)

    def command_uav(self, position_map: np.ndarray, velocity_map: np.ndarray) -> None:
        self.sim.set_uav_setpoint(position_map, velocity_map)

    def command_reel_tension(self, tension: float) -> None:
        self.sim.set_reel_tension_cmd(tension)

    def close(self) -> None:
        self.sim.close()


def _base_sim_config(world: str):
    from marsupial_sim.config import SimConfig

    return SimConfig(world=world)


def prepare_setup(config: ExperimentConfig, world: str, folder: Path) -> tuple[Callable, np.ndarray, dict, object]:
    """Park the UGV for the grid and build the sim factory.

    Returns ``(make_sim, targets_reel, setup description, sim config)``. Writes the parked world
    file into ``folder``.

    Raises:
        ValueError: the grid does not fit the world (message says by how much).
    """
    from marsupial_sim.world_file import load_world

    base_cfg = _base_sim_config(world)
    w = load_world(world)
    mount = np.asarray(base_cfg.reel.mount_xyz_m, float)
    reel_height = float(mount[2])          # the UGV's base frame is on the ground
    targets = grid_targets(config.grid, reel_height=reel_height)
    top = reel_height + targets[:, 2].max()
    if top > w.bounds_max[2] - config.park_margin_m or targets[:, 2].min() + reel_height < w.bounds_min[2] + 0.2:
        raise ValueError(f"grid heights {config.grid.heights} m do not fit the world's height "
                         f"{w.bounds_min[2]}..{w.bounds_max[2]} m with a {config.park_margin_m} m margin")
    x, y, yaw = park_pose_for_grid(np.asarray(w.bounds_min), np.asarray(w.bounds_max), mount[:2], targets,
                                   config.park_margin_m)
    reel = np.array([x + mount[0], y + mount[1], reel_height])
    blocked = obstacles_in_the_way(w.obstacles, reel, targets + reel)
    if blocked:
        raise ValueError(f"world {w.name!r}: obstacles {blocked} are in the way of the grid (targets or the "
                         f"tether to them, reel parked at {reel.round(2).tolist()}); the experiment needs open "
                         "space like the studio")
    source = Path(w.source)
    if w.source and source.exists():
        data = yaml.safe_load(source.read_text())
    else:
        from importlib import resources

        data = yaml.safe_load((resources.files("marsupial_sim") / "worlds" / f"{world}.yaml").read_text())
    data["ugv_start"] = {"x": x, "y": y, "yaw": yaw}
    data["description"] = (data.get("description", "") + " UGV parked for the paper-grid experiment.").strip()
    folder.mkdir(parents=True, exist_ok=True)
    parked = folder / f"{w.name}_parked.yaml"
    parked.write_text(yaml.safe_dump(data, sort_keys=False))
    first = targets[0]

    def sim_config(tension: float, seed: int):
        cfg = _base_sim_config(str(parked))
        cfg.seed = seed
        cfg.reel = replace(cfg.reel, mode="tension")
        cfg.uav = replace(cfg.uav, start_offset_reel_m=tuple(float(v) for v in first))
        return cfg

    def make_sim(tension: float, seed: int) -> PyBulletHandle:
        handle = PyBulletHandle(sim_config(tension, seed))
        handle.command_reel_tension(tension)
        return handle

    reel_map = [x + mount[0], y + mount[1], reel_height]
    setup = {
        "world": w.name,
        "ugv_park_pose": [round(x, 4), round(y, 4), yaw],
        "reel_map": [round(v, 4) for v in reel_map],
        "reel_height_m": reel_height,
        "control_hz": base_cfg.control_hz,
        "physics_hz": base_cfg.physics_hz,
        "tether_segment_length_m": getattr(base_cfg.tether, "segment_length_m", None),
        "tether_density_kg_m": base_cfg.tether.linear_density_kg_m,
        "uav_mass_kg": base_cfg.uav.mass_kg,
        "uav_position_means": "tether attachment point",
    }
    return make_sim, targets, setup, base_cfg


def localizer_models(sim_cfg):
    """``(LocalizerParams, SensorNoise)`` matching the simulated UAV, tether and sensors."""
    from tether_localizer import LocalizerParams, SensorNoise

    n = sim_cfg.noise
    params = LocalizerParams(uav_weight_n=sim_cfg.uav.mass_kg * sim_cfg.gravity_m_s2,
                             tether_density_kg_m=sim_cfg.tether.linear_density_kg_m,
                             gravity_m_s2=sim_cfg.gravity_m_s2)
    noise = SensorNoise(length_m=math.hypot(n.reel_encoder_noise_m, n.reel_encoder_resolution_m),
                        elevation_rad=n.angle_noise_rad, azimuth_rad=n.angle_noise_rad,
                        lean_rad=n.imu_attitude_noise_rad, tension_n=max(n.tension_noise_n, 1e-3))
    return params, noise


def run_paper_grid(config: ExperimentConfig, progress: Callable[[str], None] | None = None,
                   world: str = "studio") -> dict:
    """Run the experiment on the PyBullet sim (see :func:`experiment.run_experiment`)."""
    from tether_localizer import estimate

    with tempfile.TemporaryDirectory(prefix="paper-grid-") as tmp:
        make_sim, targets, setup, sim_cfg = prepare_setup(config, world, Path(tmp))
        params, noise = localizer_models(sim_cfg)
        return run_experiment(config, make_sim, estimate, targets, localizer_params=params,
                              localizer_noise=noise, setup=setup, progress=progress)
