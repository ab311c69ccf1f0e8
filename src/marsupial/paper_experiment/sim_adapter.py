"""The PyBullet simulator (``marsupial_sim``) behind the experiment's ``SimHandle`` interface.

Two setups (``ExperimentConfig.setup``):

* ``ground_station`` (default, the paper's): ``SimConfig.ground_station`` on, the reel fixed on
  the studio floor (exit at the tether's radius, 2 mm) 5 cm inside the (-x, +y) corner, no UGV; the
  reel in LENGTH mode driven to each method's model arc length; the tether lies on the floor
  wherever it is not held up (PyBullet contact with friction); targets 0.5-2 m above the reel;
  ``floor_z = 0``.
* ``ugv``: the UGV parked so that the grid fits (see ``grid.py``), the reel 0.45 m above the floor
  in constant-tension mode; targets 0.5-2 m above the floor; ``floor_z = -0.45``.

The UAV starts near the first target. "UAV position" means the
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
from marsupial_core import transforms as tf
import yaml

from marsupial.paper_experiment.experiment import (ExperimentConfig, flight_cost_hints, level_at_reel_tension,
                                                   run_experiment)
from marsupial.paper_experiment.grid import grid_targets, obstacles_in_the_way, park_pose_for_grid, select_points
from marsupial.paper_experiment.runner import Reading

log = logging.getLogger(__name__)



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
        #: UAV centre of mass minus tether attachment point in ``map`` for a level UAV [m]
        self.attach_offset_map = -np.asarray(sim_config.uav.tether_attach_body_m, float)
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
        return np.asarray(gt.reel_position, float) + tf.quat_to_matrix(gt.reel_orientation) @ \
            np.asarray(gt.uav_position_reel, float)

    def reel_pose(self) -> tuple[np.ndarray, np.ndarray]:
        gt = self.sim.ground_truth()
        return np.asarray(gt.reel_position, float), tf.quat_to_matrix(gt.reel_orientation)

    def command_uav(self, position_map: np.ndarray, velocity_map: np.ndarray) -> None:
        self.sim.set_uav_setpoint(position_map, velocity_map)

    def command_reel_tension(self, tension: float) -> None:
        self.sim.set_reel_tension_cmd(tension)

    def command_reel_length(self, length: float) -> None:
        self.sim.set_reel_length_cmd(length)

    def tether_floor_state(self) -> tuple[float, float]:
        """(lowest tether node above the floor [m], length of tether lying on the floor now [m]).

        The lying length counts the segments in contact with the floor times the segment length,
        leaving out the first segment: on the ground station it starts on the floor (the reel exit
        is at floor height), so its contact there says nothing."""
        pts = self.sim.tether_points()
        segs = {c[0] for c in self.sim.tether_floor_contacts()} - {0}
        ds = float(np.linalg.norm(pts[1] - pts[0])) if len(pts) > 1 else 0.0
        return float(pts[:, 2].min()), len(segs) * ds

    def close(self) -> None:
        self.sim.close()


def _base_sim_config(world: str, ground_station: bool = False):
    from marsupial_sim.config import GroundStationConfig, SimConfig

    cfg = SimConfig(world=world)
    if ground_station:
        cfg.ground_station = GroundStationConfig(enabled=True)
    return cfg


def paper_exact_tensions(targets_reel: np.ndarray, rho: float, g: float) -> np.ndarray:
    """Horizontal tension [N] (= the reel tension, the reel being the vertex) that makes the
    published model exact for each target: the vertex-at-reel catenary through the target,
    ``Z = a (cosh(X / a) - 1)``, ``H = a rho g``. NaN for targets at or below the reel."""
    return level_at_reel_tension(targets_reel, rho * g)


def prepare_setup(config: ExperimentConfig, world: str, folder: Path) -> tuple[Callable, np.ndarray, dict, object]:
    """Park the UGV for the grid and build the sim factory.

    Returns ``(make_sim, targets_reel, setup description, sim config)``. Writes the parked world
    file into ``folder``.

    Raises:
        ValueError: the grid does not fit the world (message says by how much).
    """
    from marsupial_sim.world_file import load_world

    station = config.setup == "ground_station"
    base_cfg = _base_sim_config(world, ground_station=station)
    w = load_world(world)
    if station:
        # the reel exit on the floor (its height is the tether's radius); heights above the reel
        reel_height = float(base_cfg.reel_exit_height_m)
        mount = np.array([0.0, 0.0, reel_height])
        targets = grid_targets(config.grid, reel_height=0.0)
    else:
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

        data = yaml.safe_load((resources.files("marsupial_core") / "worlds" / f"{world}.yaml").read_text())
    data["ugv_start"] = {"x": x, "y": y, "yaw": yaw}
    data["description"] = (data.get("description", "") + (" Ground station placed" if station else " UGV parked")
                           + " for the paper-grid experiment.").strip()
    folder.mkdir(parents=True, exist_ok=True)
    parked = folder / f"{w.name}_parked.yaml"
    parked.write_text(yaml.safe_dump(data, sort_keys=False))
    # the UAV starts at the first target flown (short runs with --points do not begin with a transit)
    first = targets[int(select_points(targets, config.points)[0])]

    def sim_config(tension: float, seed: int):
        cfg = _base_sim_config(str(parked), ground_station=station)
        cfg.seed = seed
        cfg.reel = replace(cfg.reel, mode="tension")      # length-mode flights switch it on their first command
        cfg.uav = replace(cfg.uav, start_offset_reel_m=tuple(float(v) for v in first))
        return cfg

    def make_sim(tension: float, seed: int) -> PyBulletHandle:
        handle = PyBulletHandle(sim_config(tension, seed))
        handle.command_reel_tension(tension)
        return handle

    reel_map = [x + mount[0], y + mount[1], reel_height]
    exact = paper_exact_tensions(targets, base_cfg.tether.linear_density_kg_m, base_cfg.gravity_m_s2)
    fin = exact[np.isfinite(exact)]
    setup = {
        "world": w.name,
        "base": "ground station (reel fixed on the floor, no UGV)" if station else "UGV parked",
        "floor_z_m": -reel_height if not station else 0.0,
        "targets_heights_above": "reel" if station else "floor",
        "paper_exact_tension_n": {"min": float(fin.min()), "median": float(np.median(fin)),
                                  "max": float(fin.max()), "n": int(fin.size),
                                  "targets_at_or_below_reel": int(exact.size - fin.size)} if fin.size else None,
        ("station_pose" if station else "ugv_park_pose"): [round(x, 4), round(y, 4), yaw],
        "reel_map": [round(v, 4) for v in reel_map],
        "reel_height_m": reel_height,
        "control_hz": base_cfg.control_hz,
        "physics_hz": base_cfg.physics_hz,
        "tether_segment_length_m": getattr(base_cfg.tether, "segment_length_m", None),
        "tether_density_kg_m": base_cfg.tether.linear_density_kg_m,
        "uav_mass_kg": base_cfg.uav.mass_kg,
        "uav_weight_n": base_cfg.uav.mass_kg * base_cfg.gravity_m_s2,
        "tether_floor_friction": base_cfg.tether.lateral_friction,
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


def fly_flight_task(spec, config: ExperimentConfig, world: str) -> list[dict]:
    """One flight on this process's own PyBullet sim (module level: a Dask worker imports it): the
    setup is prepared in a private temporary folder, so nothing is shared with the caller but the
    records returned."""
    from tether_localizer import estimate

    from marsupial.paper_experiment.experiment import fly_flight

    with tempfile.TemporaryDirectory(prefix="paper-grid-task-") as tmp:
        make_sim, targets, setup, sim_cfg = prepare_setup(config, world, Path(tmp))
        params, noise = localizer_models(sim_cfg)
        return fly_flight(spec, config, make_sim, estimate, targets, localizer_params=params, localizer_noise=noise,
                          floor_z=setup["floor_z_m"])


def _failed_flight(spec, config: ExperimentConfig, targets: np.ndarray, reason: str) -> list[dict]:
    """Records of a flight whose task failed: every trial failed with the task's error (the tables
    keep their rows, the failure is visible)."""
    from marsupial.paper_experiment.runner import TrialRecord

    points = spec.points(config)
    return [TrialRecord(spec.method, spec.tension_n, int(i), [float(v) for v in targets[int(i)]], [math.nan] * 3,
                        failed=True, reason=reason).to_dict() for i in select_points(targets, points)]


def run_paper_grid(config: ExperimentConfig, progress: Callable[[str], None] | None = None,
                   world: str = "studio", workers: int | None = None, scheduler: str | None = None) -> dict:
    """Run the experiment on the PyBullet sim (see :func:`experiment.run_experiment`).

    ``workers`` (an embedded Dask ``LocalCluster`` of that many processes) or ``scheduler`` (an
    existing cluster's address) run each flight (a method's pass over the grid, a sweep tension) as
    one task; the result equals the serial run's apart from ``wall_time_s``. A flight whose task
    fails has its trials reported failed with the task's error; the others go on.
    """
    from tether_localizer import estimate

    with tempfile.TemporaryDirectory(prefix="paper-grid-") as tmp:
        make_sim, targets, setup, sim_cfg = prepare_setup(config, world, Path(tmp))
        params, noise = localizer_models(sim_cfg)
        fly_all = None
        if workers is not None or scheduler is not None:
            from marsupial_core.distributed import TaskRunner

            def fly_all(specs):
                def report(done: int, total: int, key: str) -> None:
                    if progress is not None:
                        progress(f"[{done}/{total}] {key} done")

                # the longest flights first (the catenary's at low tension takes about 2.5x a
                # straight one): submitted in serial order, one worker sat idle at the end
                costs = flight_cost_hints(specs, config, estimate, targets, localizer_params=params,
                                          localizer_noise=noise, floor_z=setup["floor_z_m"])
                with TaskRunner(workers=workers, scheduler=scheduler, name="paper-grid") as runner:
                    if progress is not None:
                        progress(f"{len(specs)} flights on {runner.where}")
                    batch = runner.map(fly_flight_task, specs, keys=[f"{i:02d}-{s.key}" for i, s in enumerate(specs)],
                                       describe=lambda s: {"method": s.method, "tension_n": s.tension_n,
                                                           "sweep": s.sweep, "seed": config.seed, "world": world},
                                       progress=report, extra_args=(config, world), costs=costs)
                return [o.value if o.ok else _failed_flight(spec, config, targets, f"task failed: {o.failure.error}")
                        for spec, o in zip(specs, batch.outcomes)]

        return run_experiment(config, make_sim, estimate, targets, localizer_params=params,
                              localizer_noise=noise, setup=setup, floor_z=setup["floor_z_m"], progress=progress,
                              fly_all=fly_all)
