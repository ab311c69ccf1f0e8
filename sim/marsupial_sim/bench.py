"""Speed and accuracy benchmark of the sim (``marsupial bench sim``), and the curves a scaling
benchmark draws (:func:`rtf_curve`, :func:`rtf_teams`).

* ``rtf_hover``: real-time factor of the full world (hall, Husky, 5 m tether, UAV hovering 4 m
  ahead of and 2 m above the reel) with the default physics settings, headless;
* ``rtf_driving``: the same while the UGV drives a circle (0.4 m/s, 0.2 rad/s) and the UAV keeps
  its offset from the moving reel;
* ``rtf_reel_moving``: the hover while the reel pays out and reels in without a pause at full
  speed (0.5 m/s) between 4.8 and 6.0 m, so the chain is rebuilt at the winch's rate all along;
  with it ``reel_moving_length_error_m`` (largest gap between the chain's built length and the
  reel's length, checked every control period) and ``reel_moving_uav_error_m`` (largest
  distance of the UAV from its set point while the reel moves);
* ``rtf_teams``: the hover world with 1, 2 and 3 teams side by side (3 m apart), each UAV
  hovering at the same offset from its reel (1 team is the ``rtf_hover`` run itself);
* ``shape_error_pct`` / ``tangent_error_deg``: the catenary validation
  (:mod:`marsupial_sim.validation`) with the same physics settings.

Real-time factor is simulated time over the process's CPU time (``time.process_time``): PyBullet
DIRECT and this loop run on one core, and CPU time is less disturbed by other processes on a
shared machine than wall time (both are reported).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from marsupial_sim.config import MAX_TETHER_SEGMENTS, SimConfig, TeamConfig
from marsupial_sim.validation import DEFAULT_LENGTH_M, DEFAULT_OFFSET_REEL_M, catenary_check

#: the reel's travel in the reel-moving case [m] (the UAV hovers at a 4.45 m chord)
REEL_MOVING_RANGE_M = (4.8, 6.0)
#: spacing of the teams' start poses along y in the team-count case [m]
TEAM_SPACING_M = 3.0


@dataclass(frozen=True)
class BenchResult:
    """Benchmark figures: real-time factors [-] (CPU and wall), catenary errors [%, deg], the
    reel-moving honesty figures [m] and RTF per team count."""

    rtf_hover: float
    rtf_driving: float
    shape_error_pct: float
    tangent_error_deg: float
    rtf_hover_wall: float
    rtf_driving_wall: float
    sim_seconds: float
    rtf_reel_moving: float = float("nan")
    rtf_reel_moving_wall: float = float("nan")
    reel_moving_length_error_m: float = float("nan")
    reel_moving_uav_error_m: float = float("nan")
    reel_moving_rebuilds_per_s: float = float("nan")
    rtf_teams: dict[int, float] = field(default_factory=dict)
    rtf_teams_wall: dict[int, float] = field(default_factory=dict)

    def as_json_dict(self) -> dict:
        """The figures of the ``--json`` output (``rtf_teams`` keyed by team count as a string)."""
        return {"rtf_hover": self.rtf_hover, "rtf_driving": self.rtf_driving,
                "rtf_reel_moving": self.rtf_reel_moving,
                "reel_moving_length_error_m": self.reel_moving_length_error_m,
                "reel_moving_uav_error_m": self.reel_moving_uav_error_m,
                "rtf_teams": {str(k): v for k, v in sorted(self.rtf_teams.items())},
                "shape_error_pct": self.shape_error_pct, "tangent_error_deg": self.tangent_error_deg}


def bench_config(base: SimConfig | None = None) -> SimConfig:
    """The benchmark world: hall, 5 m tether, UAV at the validation offset."""
    cfg = base if base is not None else SimConfig()
    return replace(cfg, world="hall",
                   tether=replace(cfg.tether, initial_length_m=DEFAULT_LENGTH_M),
                   uav=replace(cfg.uav, start_offset_reel_m=DEFAULT_OFFSET_REEL_M))


def teams_config(count: int, base: SimConfig | None = None) -> SimConfig:
    """The benchmark world with ``count`` teams, ``TEAM_SPACING_M`` apart along y, each as the
    single-team benchmark's (``count`` = 1: that world, the team named ``team1``)."""
    cfg = bench_config(base)
    if count < 1:
        raise ValueError(f"teams: expected a count >= 1, got {count!r}")
    from marsupial_sim.world_file import load_world

    s = load_world(cfg.world).ugv_start
    teams = [TeamConfig(name=f"team{i + 1}", start=(s.x, s.y + i * TEAM_SPACING_M, s.yaw)) for i in range(count)]
    return replace(cfg, teams=teams)


def _timed_run(sim, seconds: float, drive: bool = False, reel=None) -> dict[str, float]:
    """Step ``seconds`` [s]; ``reel`` = (low, high) [m] cycles the first team's reel between them."""
    offsets = [t.uav_setpoint - np.array(t.ground_truth().reel_position) for t in sim.teams]
    if drive:
        sim.set_ugv_cmd(0.4, 0.2)
    lead = sim.teams[0]
    if reel is not None:
        lead.set_reel_length_cmd(reel[1])
    steps = int(round(seconds / sim.control_period))
    length_err = uav_err = 0.0
    rebuilds0 = lead.tether_rebuilds
    cpu0, wall0 = time.process_time(), time.perf_counter()
    for _ in range(steps):
        if drive:
            gt = lead.ground_truth()
            lead.set_uav_setpoint(np.array(gt.reel_position) + offsets[0], gt.ugv_linear_velocity)
        if reel is not None:
            if lead.reel_length <= reel[0] + 1e-9:
                lead.set_reel_length_cmd(reel[1])
            elif lead.reel_length >= reel[1] - 1e-9:
                lead.set_reel_length_cmd(reel[0])
        sim.step()
        for t in sim.teams:
            t.read_sensors()
        if reel is not None:
            length_err = max(length_err, abs(lead._chain.length - lead.reel_length))  # noqa: SLF001
            pos = lead.uav_state()[0]
            uav_err = max(uav_err, float(np.linalg.norm(pos - lead.uav_setpoint)))
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    simulated = steps * sim.control_period
    return {"rtf": simulated / max(cpu, 1e-9), "rtf_wall": simulated / max(wall, 1e-9),
            "length_error_m": length_err, "uav_error_m": uav_err,
            "rebuilds_per_s": (lead.tether_rebuilds - rebuilds0) / simulated}


def _measure(cfg: SimConfig, seconds: float, **kw) -> dict[str, float]:
    from marsupial_sim.client import connect
    from marsupial_sim.simulation import MarsupialSim

    client = connect()
    try:
        sim = MarsupialSim(client, cfg)
        sim.run_for(2.0)  # let the start transient pass
        return _timed_run(sim, seconds, **kw)
    finally:
        client.disconnect()


def rtf_teams(counts=(1, 2, 3), seconds: float = 10.0, config: SimConfig | None = None) -> list[dict]:
    """Real-time factor against the number of teams (:func:`teams_config`), UAVs hovering.

    Returns ``[{"teams": n, "rtf": CPU RTF, "rtf_wall": wall RTF}, ...]`` in the order given.
    """
    out = []
    for n in counts:
        r = _measure(teams_config(int(n), config), seconds)
        out.append({"teams": int(n), "rtf": r["rtf"], "rtf_wall": r["rtf_wall"]})
    return out


def rtf_curve(segments=(4, 8, 12, 16, 20, 24, 29), reel_speeds=(0.0, 0.1, 0.25, 0.5), seconds: float = 5.0,
              config: SimConfig | None = None) -> dict[str, list[dict]]:
    """Real-time factor against the tether's segment count and against the reel's speed, for a
    scaling benchmark (plain dicts, JSON-ready).

    * segments: for each count ``n`` (4..29), a tether of ``n x segment_length_m`` (0.25 m), the
      UAV hovering at (0.7, 0, 0.45) x that length from the reel (a chord 83 % of the length),
      reel still.
    * reel_speeds: for each speed [m/s] (> 0: also the reel's speed limit), the benchmark world
      (5 m tether, UAV hovering) with the reel paying out and reeling in without a pause between
      4.8 and 6.0 m; 0: the reel still.

    Args:
        seconds: simulated seconds per point [s] (after a 2 s settling run).
        config: base config (physics settings); the world and tether are set here.

    Returns:
        ``{"segments": [{"segments", "tether_length_m", "rtf", "rtf_wall"}, ...],
        "reel_speed": [{"reel_speed_m_s", "rtf", "rtf_wall", "rebuilds_per_s",
        "length_error_m", "uav_error_m"}, ...]}``; RTF is sim time over CPU time (``rtf``) and
        over wall time (``rtf_wall``).

    Raises:
        ValueError: a segment count outside 4..29 or a negative speed.
    """
    base = bench_config(config)
    seg_out = []
    for n in segments:
        n = int(n)
        if not 4 <= n <= MAX_TETHER_SEGMENTS:
            raise ValueError(f"rtf_curve: segments: expected counts in 4..{MAX_TETHER_SEGMENTS}, got {n}")
        length = n * base.tether.segment_length_m
        cfg = replace(base, tether=replace(base.tether, initial_length_m=length,
                                           max_length_m=max(base.tether.max_length_m, length)),
                      uav=replace(base.uav, start_offset_reel_m=(0.7 * length, 0.0, 0.45 * length)))
        r = _measure(cfg, seconds)
        seg_out.append({"segments": n, "tether_length_m": length, "rtf": r["rtf"], "rtf_wall": r["rtf_wall"]})
    speed_out = []
    for v in reel_speeds:
        v = float(v)
        if not v >= 0.0:
            raise ValueError(f"rtf_curve: reel_speeds: expected speeds >= 0 m/s, got {v}")
        if v == 0.0:
            r = _measure(base, seconds)
        else:
            cfg = replace(base, reel=replace(base.reel, max_speed_m_s=v))
            r = _measure(cfg, seconds, reel=REEL_MOVING_RANGE_M)
        speed_out.append({"reel_speed_m_s": v, "rtf": r["rtf"], "rtf_wall": r["rtf_wall"],
                          "rebuilds_per_s": r["rebuilds_per_s"], "length_error_m": r["length_error_m"],
                          "uav_error_m": r["uav_error_m"]})
    return {"segments": seg_out, "reel_speed": speed_out}


def run_bench(seconds: float = 20.0, config: SimConfig | None = None, teams=(1, 2, 3)) -> BenchResult:
    """Run the benchmark: ``seconds`` [s] of simulated time per real-time-factor figure."""
    from marsupial_sim.client import connect

    cfg = bench_config(config)
    hover = _measure(cfg, seconds)
    driving = _measure(cfg, seconds, drive=True)
    moving = _measure(cfg, seconds, reel=REEL_MOVING_RANGE_M)
    rtf_t, rtf_tw = {}, {}
    for n in teams:
        r = hover if n == 1 else _measure(teams_config(n, config), seconds)
        rtf_t[n], rtf_tw[n] = r["rtf"], r["rtf_wall"]
    client = connect()
    try:
        check = catenary_check(client, config)
    finally:
        client.disconnect()
    return BenchResult(rtf_hover=hover["rtf"], rtf_driving=driving["rtf"],
                       shape_error_pct=check.shape_error_pct, tangent_error_deg=check.tangent_error_deg,
                       rtf_hover_wall=hover["rtf_wall"], rtf_driving_wall=driving["rtf_wall"],
                       sim_seconds=seconds, rtf_reel_moving=moving["rtf"], rtf_reel_moving_wall=moving["rtf_wall"],
                       reel_moving_length_error_m=moving["length_error_m"],
                       reel_moving_uav_error_m=moving["uav_error_m"],
                       reel_moving_rebuilds_per_s=moving["rebuilds_per_s"], rtf_teams=rtf_t, rtf_teams_wall=rtf_tw)
