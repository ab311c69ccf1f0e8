"""``marsupial sim run`` and ``marsupial bench sim``.

Heavy imports (pybullet) happen inside the handlers so ``marsupial --help`` stays fast.
"""

from __future__ import annotations

import argparse
import json
import math


def add_commands(subparsers) -> None:
    """Add ``marsupial sim`` (with ``sim run``)."""
    sim = subparsers.add_parser("sim", help="run the PyBullet world (UGV, tether reel, tethered UAV)",
                                description="Run the PyBullet marsupial world.")
    sim_sub = sim.add_subparsers(dest="sim_command", metavar="SIM_COMMAND", required=True)
    run = sim_sub.add_parser("run", help="run a world headless (default) or in a window",
                             description="Run a world: the UAV hovers at its start offset from the reel; "
                                         "with --drive the UGV drives a slow circle and the UAV follows. "
                                         "Prints a status line every second of sim time.")
    run.add_argument("--world", default="studio", help="built-in world name or YAML path (default studio)")
    run.add_argument("--gui", action="store_true", help="open a PyBullet window (paced to real time)")
    run.add_argument("--duration", type=float, default=10.0, help="sim seconds to run (default 10)")
    run.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    run.add_argument("--drive", action="store_true", help="drive the UGV in a circle (0.3 m/s, 0.2 rad/s)")
    run.add_argument("--gusts", action="store_true", help="enable wind gusts")
    run.add_argument("--ground-station", action="store_true",
                     help="no UGV: the reel fixed on the floor at the world's ugv_start (the paper's setup); "
                          "the tether lies on the floor where it is not held up")
    run.set_defaults(func=_run)


def add_bench_commands(subparsers) -> None:
    """Add ``marsupial bench sim``."""
    bench = subparsers.add_parser("sim", help="sim real-time factor and catenary accuracy",
                                  description="Real-time factor of the full world (UGV + 5 m tether + UAV "
                                              "hovering; with the UGV driving; with the reel paying out and "
                                              "reeling in at full speed; with 1, 2 and 3 teams), headless on one "
                                              "core, and the catenary validation errors.")
    bench.add_argument("--json", action="store_true",
                       help='print one JSON object {"rtf_hover", "rtf_driving", "rtf_reel_moving", '
                            '"reel_moving_length_error_m", "reel_moving_uav_error_m", "rtf_teams": {"1", "2", "3"}, '
                            '"shape_error_pct", "tangent_error_deg"}')
    bench.add_argument("--seconds", type=float, default=20.0,
                       help="simulated seconds per real-time-factor run (default 20)")
    bench.add_argument("--teams", type=int, default=3,
                       help="measure RTF for 1 .. this many teams (default 3)")
    bench.set_defaults(func=_bench)


def _run(args: argparse.Namespace) -> int:
    import time

    import numpy as np

    from marsupial_sim.config import SimConfig
    from marsupial_sim.quiet import native_stdout_silenced
    from marsupial_sim.world_file import WorldFileError

    from marsupial_sim.client import connect

    with native_stdout_silenced():
        from marsupial_sim.simulation import MarsupialSim

    if not (math.isfinite(args.duration) and args.duration > 0):
        print("marsupial sim run: --duration must be a positive number")
        return 2
    cfg = SimConfig(world=args.world, seed=args.seed)
    cfg.gusts.enabled = args.gusts
    if args.ground_station:
        from marsupial_sim.config import GroundStationConfig

        if args.drive:
            print("marsupial sim run: --drive needs a UGV; --ground-station has none")
            return 2
        cfg.ground_station = GroundStationConfig(enabled=True)
    try:
        with native_stdout_silenced():
            client = connect(args.gui)
    except ValueError as exc:
        print(f"marsupial sim run: {exc}")
        return 2
    try:
        try:
            with native_stdout_silenced():
                sim = MarsupialSim(client, cfg)
        except (WorldFileError, ValueError) as exc:
            print(f"marsupial sim run: {exc}")
            return 2
        offset = sim.uav_setpoint - np.array(sim.ground_truth().reel_position)
        if args.drive:
            sim.set_ugv_cmd(0.3, 0.2)
        period = sim.control_period
        steps_per_report = max(1, int(round(1.0 / period)))
        wall0 = time.perf_counter()
        for k in range(int(round(args.duration / period))):
            if args.drive:
                gt = sim.ground_truth()
                sim.set_uav_setpoint(np.array(gt.reel_position) + offset, gt.ugv_linear_velocity)
            sim.step()
            if args.gui:
                lag = sim.time - (time.perf_counter() - wall0)
                if lag > 0:
                    time.sleep(lag)
            if (k + 1) % steps_per_report == 0:
                gt = sim.ground_truth()
                s = sim.read_sensors()
                err = float(np.linalg.norm(np.array(gt.uav_position) - sim.uav_setpoint))
                print(f"t={sim.time:6.2f} s  ugv=({gt.ugv_position[0]:+.2f},{gt.ugv_position[1]:+.2f}) "
                      f"uav=({gt.uav_position[0]:+.2f},{gt.uav_position[1]:+.2f},{gt.uav_position[2]:+.2f}) "
                      f"err={err:.3f} m  L={s.tether_length:.3f} m  "
                      f"elev={math.degrees(s.tether_elevation):+.1f} az={math.degrees(s.tether_azimuth):+.1f} deg  "
                      f"T={s.tension:.2f} N", flush=True)
    finally:
        try:
            client.disconnect()
        except Exception:  # noqa: BLE001
            pass
    return 0


def _bench(args: argparse.Namespace) -> int:
    from marsupial_sim.bench import run_bench
    from marsupial_sim.quiet import native_stdout_silenced

    if not (math.isfinite(args.seconds) and args.seconds > 0):
        print("marsupial bench sim: --seconds must be a positive number")
        return 2
    if not 1 <= args.teams <= 8:
        print("marsupial bench sim: --teams must be 1 .. 8")
        return 2
    with native_stdout_silenced():
        result = run_bench(seconds=args.seconds, teams=tuple(range(1, args.teams + 1)))
    if args.json:
        print(json.dumps(result.as_json_dict()))
        return 0
    print(f"{'figure':<28}{'value':>10}  note")
    print(f"{'rtf_hover':<28}{result.rtf_hover:>10.2f}  CPU time; wall {result.rtf_hover_wall:.2f}")
    print(f"{'rtf_driving':<28}{result.rtf_driving:>10.2f}  CPU time; wall {result.rtf_driving_wall:.2f}")
    print(f"{'rtf_reel_moving':<28}{result.rtf_reel_moving:>10.2f}  CPU time; wall {result.rtf_reel_moving_wall:.2f}; "
          f"reel 4.8 <-> 6.0 m at 0.5 m/s, {result.reel_moving_rebuilds_per_s:.0f} rebuilds/s")
    print(f"{'reel_moving_length_error_m':<28}{result.reel_moving_length_error_m:>10.4f}  built chain vs reel length")
    print(f"{'reel_moving_uav_error_m':<28}{result.reel_moving_uav_error_m:>10.4f}  UAV from its set point")
    for n, v in sorted(result.rtf_teams.items()):
        name = f"rtf_teams[{n}]"
        print(f"{name:<28}{v:>10.2f}  CPU time; wall {result.rtf_teams_wall[n]:.2f}")
    print(f"{'shape_error_pct':<28}{result.shape_error_pct:>10.4f}  bound 0.25")
    print(f"{'tangent_error_deg':<28}{result.tangent_error_deg:>10.4f}  bound 0.5")
    print(f"({result.sim_seconds:g} s simulated per real-time-factor run; target RTF >= 5)")
    return 0
