"""Speed and accuracy benchmark of the sim (``marsupial bench sim``).

* ``rtf_hover``: real-time factor of the full world (hall, Husky, 5 m tether, UAV hovering 4 m
  ahead of and 2 m above the reel) with the default physics settings, headless;
* ``rtf_driving``: the same while the UGV drives a circle (0.4 m/s, 0.2 rad/s) and the UAV keeps
  its offset from the moving reel;
* ``shape_error_pct`` / ``tangent_error_deg``: the catenary validation
  (:mod:`marsupial_sim.validation`) with the same physics settings.

Real-time factor is simulated time over the process's CPU time (``time.process_time``): PyBullet
DIRECT and this loop run on one core, and CPU time is less disturbed by other processes on a
shared machine than wall time (both are reported in the table).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from marsupial_sim.config import SimConfig
from marsupial_sim.validation import DEFAULT_LENGTH_M, DEFAULT_OFFSET_REEL_M, catenary_check


@dataclass(frozen=True)
class BenchResult:
    """Benchmark figures: real-time factors [-] (CPU and wall), catenary errors [%, deg]."""

    rtf_hover: float
    rtf_driving: float
    shape_error_pct: float
    tangent_error_deg: float
    rtf_hover_wall: float
    rtf_driving_wall: float
    sim_seconds: float

    def as_json_dict(self) -> dict[str, float]:
        """The four figures of the ``--json`` output."""
        return {"rtf_hover": self.rtf_hover, "rtf_driving": self.rtf_driving,
                "shape_error_pct": self.shape_error_pct, "tangent_error_deg": self.tangent_error_deg}


def bench_config(base: SimConfig | None = None) -> SimConfig:
    """The benchmark world: hall, 5 m tether, UAV at the validation offset."""
    cfg = base if base is not None else SimConfig()
    return replace(cfg, world="hall",
                   tether=replace(cfg.tether, initial_length_m=DEFAULT_LENGTH_M),
                   uav=replace(cfg.uav, start_offset_reel_m=DEFAULT_OFFSET_REEL_M))


def _timed_run(sim, seconds: float, drive: bool) -> tuple[float, float]:
    gt = sim.ground_truth()
    offset = sim.uav_setpoint - np.array(gt.reel_position)
    if drive:
        sim.set_ugv_cmd(0.4, 0.2)
    steps = int(round(seconds / sim.control_period))
    cpu0, wall0 = time.process_time(), time.perf_counter()
    for _ in range(steps):
        if drive:
            gt = sim.ground_truth()
            sim.set_uav_setpoint(np.array(gt.reel_position) + offset, gt.ugv_linear_velocity)
        sim.step()
        sim.read_sensors()
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    simulated = steps * sim.control_period
    return simulated / max(cpu, 1e-9), simulated / max(wall, 1e-9)


def run_bench(seconds: float = 20.0, config: SimConfig | None = None) -> BenchResult:
    """Run the benchmark: ``seconds`` [s] of simulated time per real-time-factor figure."""
    from marsupial_sim.client import connect
    from marsupial_sim.simulation import MarsupialSim

    cfg = bench_config(config)
    figures = {}
    for name, drive in (("hover", False), ("driving", True)):
        client = connect()
        try:
            sim = MarsupialSim(client, cfg)
            sim.run_for(2.0)  # let the start transient pass
            figures[name] = _timed_run(sim, seconds, drive)
        finally:
            client.disconnect()
    client = connect()
    try:
        check = catenary_check(client, config)
    finally:
        client.disconnect()
    return BenchResult(rtf_hover=figures["hover"][0], rtf_driving=figures["driving"][0],
                       shape_error_pct=check.shape_error_pct, tangent_error_deg=check.tangent_error_deg,
                       rtf_hover_wall=figures["hover"][1], rtf_driving_wall=figures["driving"][1],
                       sim_seconds=seconds)
