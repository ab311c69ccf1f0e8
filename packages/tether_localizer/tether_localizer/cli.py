"""``marsupial localize`` and ``marsupial bench localizer``."""

from __future__ import annotations

import argparse
import sys

_METHODS = ("straight", "paper", "catenary")


def add_commands(sub: argparse._SubParsersAction) -> None:
    """Register ``marsupial localize``."""
    p = sub.add_parser(
        "localize", help="localize the UAV from a CSV of tether readings",
        description="Localize the UAV in the reel frame from tether readings in IN.csv "
                    "(columns stamp,length,elevation,azimuth,qx,qy,qz,qw[,tension]; SI units, "
                    "radians; empty tension = not measured) and write OUT.csv (columns "
                    "stamp,x,y,z,cov_xx,cov_xy,cov_xz,cov_yy,cov_yz,cov_zz,status).")
    p.add_argument("input", metavar="IN.csv", help="readings file")
    p.add_argument("-o", "--output", required=True, metavar="OUT.csv", help="estimates file")
    p.add_argument("--method", choices=_METHODS, default="catenary",
                   help="estimator (default catenary)")
    p.add_argument("--uav-weight", type=float, default=6.0, metavar="N",
                   help="UAV weight [N] (default 6.0)")
    p.add_argument("--tether-density", type=float, default=0.0061, metavar="KG_M",
                   help="tether linear density [kg/m] (default 0.0061)")
    p.add_argument("--gravity", type=float, default=9.81, metavar="M_S2",
                   help="gravity [m/s^2] (default 9.81)")
    p.add_argument("--sigma-length", type=float, default=0.02, metavar="M",
                   help="length noise 1-sigma [m] (default 0.02)")
    p.add_argument("--sigma-elevation", type=float, default=0.02, metavar="RAD",
                   help="elevation noise 1-sigma [rad] (default 0.02)")
    p.add_argument("--sigma-azimuth", type=float, default=0.02, metavar="RAD",
                   help="azimuth noise 1-sigma [rad] (default 0.02)")
    p.add_argument("--sigma-lean", type=float, default=0.01, metavar="RAD",
                   help="lean angle noise 1-sigma [rad] (default 0.01)")
    p.add_argument("--sigma-tension", type=float, default=0.1, metavar="N",
                   help="reel tension noise 1-sigma [N] (default 0.1)")
    p.add_argument("--ignore-tension", action="store_true",
                   help="ignore a tension column in the input")
    p.set_defaults(func=_localize)


def _localize(args: argparse.Namespace) -> int:
    from tether_localizer.csv_io import CsvFormatError, read_readings, write_estimates
    from tether_localizer.estimate import estimate
    from tether_localizer.params import LocalizerParams, SensorNoise

    for name in ("uav_weight", "tether_density", "gravity"):
        if not getattr(args, name) > 0:
            print(f"marsupial localize: error: --{name.replace('_', '-')} must be > 0",
                  file=sys.stderr)
            return 2
    for name in ("sigma_length", "sigma_elevation", "sigma_azimuth", "sigma_lean", "sigma_tension"):
        if not getattr(args, name) >= 0:
            print(f"marsupial localize: error: --{name.replace('_', '-')} must be >= 0",
                  file=sys.stderr)
            return 2
    try:
        table = read_readings(args.input)
    except CsvFormatError as exc:
        print(f"marsupial localize: error: {exc}", file=sys.stderr)
        return 1
    except (OSError, UnicodeDecodeError) as exc:
        print(f"marsupial localize: error: cannot read {args.input}: {exc}", file=sys.stderr)
        return 1
    params = LocalizerParams(uav_weight_n=args.uav_weight, tether_density_kg_m=args.tether_density,
                             gravity_m_s2=args.gravity)
    noise = SensorNoise(length_m=args.sigma_length, elevation_rad=args.sigma_elevation,
                        azimuth_rad=args.sigma_azimuth, lean_rad=args.sigma_lean,
                        tension_n=args.sigma_tension)
    tension = None if args.ignore_tension else table.tension
    est = estimate(args.method, table.length, table.elevation, table.azimuth, table.quat,
                   tension=tension, params=params, noise=noise)
    try:
        write_estimates(args.output, table.stamp, est)
    except OSError as exc:
        print(f"marsupial localize: error: cannot write {args.output}: {exc}", file=sys.stderr)
        return 1
    n = len(table.stamp)
    n_ok = int((est.status == 0).sum()) if n else 0
    print(f"{args.method}: {n} readings, {n_ok} ok, {n - n_ok} flagged -> {args.output}",
          file=sys.stderr)
    return 0


def add_bench_commands(sub: argparse._SubParsersAction) -> None:
    """Register ``marsupial bench localizer``."""
    p = sub.add_parser(
        "localizer", help="readings per second of the three localizers",
        description="Readings per second of each localizer for a batch of readings (one call) "
                    "and microseconds per one-reading call, on one CPU core (the process is "
                    "pinned to one core when the OS allows). Readings: noisy studio catenaries; "
                    "catenary uses the reel tension too.")
    p.add_argument("--json", action="store_true",
                   help='print one JSON object {"straight": {"batch_per_s": ..., "single_us": ...}, ...}')
    p.add_argument("--batch", type=int, default=1_000_000, metavar="N",
                   help="readings per batch call (default 1000000)")
    p.add_argument("--repeat", type=int, default=3, help="best of this many runs (default 3)")
    p.add_argument("--single-calls", type=int, default=20_000, metavar="N",
                   help="one-reading calls per run (default 20000)")
    p.set_defaults(func=_bench)


def _bench(args: argparse.Namespace) -> int:
    import json
    import os

    from tether_localizer.bench import bench_localizer

    if args.batch < 1 or args.repeat < 1 or args.single_calls < 1:
        print("marsupial bench localizer: error: --batch, --repeat and --single-calls must be >= 1",
              file=sys.stderr)
        return 2
    pinned = ""
    old_affinity = None
    if hasattr(os, "sched_setaffinity"):
        try:
            old_affinity = os.sched_getaffinity(0)
            cpu = min(old_affinity)
            os.sched_setaffinity(0, {cpu})
            pinned = f" (pinned to CPU {cpu})"
        except OSError:
            old_affinity = None
    try:
        res = bench_localizer(batch=args.batch, repeat=args.repeat, single_calls=args.single_calls)
    finally:
        if old_affinity is not None:
            os.sched_setaffinity(0, old_affinity)
    if args.json:
        print(json.dumps(res))
        return 0
    print(f"tether localizer speed, one core{pinned}, batch of {args.batch} readings")
    print(f"{'method':<10} {'batch readings/s':>18} {'single reading [us]':>20}")
    for method, r in res.items():
        print(f"{method:<10} {r['batch_per_s']:>18,.0f} {r['single_us']:>20.2f}")
    return 0
