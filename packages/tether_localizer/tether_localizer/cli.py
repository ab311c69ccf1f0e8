"""``marsupial localize``, ``marsupial bench localizer`` and ``marsupial bench localizer-nees``."""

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
    p.add_argument("--floor-z", type=float, default=None, metavar="M",
                   help="floor height in the reel frame [m], <= 0 (0: reel on the floor; -0.45: "
                        "reel 0.45 m above it); catenary then handles a tether lying on the floor "
                        "(default: no floor)")
    p.add_argument("--ignore-tension", action="store_true",
                   help="ignore a tension column in the input")
    p.set_defaults(func=_localize)


def _nees(args: argparse.Namespace) -> int:
    import json

    from tether_localizer.consistency import SIM_NOISE, nees_by_band
    from tether_localizer.params import SensorNoise

    if args.n < 1:
        print("marsupial bench localizer-nees: error: -n must be >= 1", file=sys.stderr)
        return 2
    noise = SIM_NOISE if args.noise == "sim" else SensorNoise()
    if args.floor_z is not None and not args.floor_z <= 0.0:
        print("marsupial bench localizer-nees: error: --floor-z must be <= 0 (the floor's height "
              "in the reel frame, m)", file=sys.stderr)
        return 2
    rows = nees_by_band(noise, not args.no_tension, n_per_band=args.n, seed=args.seed,
                        floor_z=args.floor_z)
    if args.json:
        print(json.dumps(rows))
        return 0
    print(f"catenary NEES, noise={args.noise}, reel tension {'off' if args.no_tension else 'on'}, "
          f"{args.n} readings per band (tether <= 10 m, fallbacks left out)"
          + ("" if args.floor_z is None else f", floor at z = {args.floor_z} m"))
    print(f"{'H [N]':<11} {'n':>5} {'NEES 1st':>10} {'NEES':>8} {'err [m]':>8} "
          f"{'sd 1st':>8} {'sd [m]':>8} {'weak':>5} {'ground':>6} {'max ok':>7}")
    for r in rows:
        band = f"{r['h_lo']:.2f}-{r['h_hi']:.2f}"
        if not r["n"]:
            print(f"{band:<11} {0:>5}")
            continue
        print(f"{band:<11} {r['n']:>5} {r['nees_first_order']:>10.2f} {r['nees']:>8.2f} "
              f"{r['err_mean_m']:>8.3f} {r['sigma_first_order_m']:>8.3f} {r['sigma_mean_m']:>8.3f} "
              f"{r['weak_fraction']:>5.2f} {r['grounded_fraction']:>6.2f} "
              f"{r['nees_ok_max']:>7.1f}")
    return 0


#: LocalizerParams / SensorNoise field -> the ``marsupial localize`` flag that sets it
_FLAG_OF = {"uav_weight_n": "--uav-weight", "tether_density_kg_m": "--tether-density",
            "gravity_m_s2": "--gravity", "length_m": "--sigma-length",
            "elevation_rad": "--sigma-elevation", "azimuth_rad": "--sigma-azimuth",
            "lean_rad": "--sigma-lean", "tension_n": "--sigma-tension"}


def _localize(args: argparse.Namespace) -> int:
    """Read IN.csv in chunks, localize each chunk, write OUT.csv as it goes (a temporary file
    renamed at the end: a bad line later in the file never leaves half an output)."""
    import csv
    import os
    from pathlib import Path

    from tether_localizer.csv_io import (OUTPUT_COLUMNS, CsvFormatError, iter_readings,
                                         write_estimate_rows)
    from tether_localizer.estimate import estimate
    from tether_localizer.params import LocalizerParams, SensorNoise

    try:
        params = LocalizerParams(uav_weight_n=args.uav_weight, tether_density_kg_m=args.tether_density,
                                 gravity_m_s2=args.gravity)
        noise = SensorNoise(length_m=args.sigma_length, elevation_rad=args.sigma_elevation,
                            azimuth_rad=args.sigma_azimuth, lean_rad=args.sigma_lean,
                            tension_n=args.sigma_tension)
    except ValueError as exc:
        field, _, why = str(exc).partition(": ")
        flag = _FLAG_OF.get(field.rsplit(".", 1)[-1], field)
        print(f"marsupial localize: error: {flag}: {why}", file=sys.stderr)
        return 2
    if args.floor_z is not None and not args.floor_z <= 0.0:
        print("marsupial localize: error: --floor-z must be <= 0 (the floor's height in the reel "
              "frame, m; negative when the reel is above the floor)", file=sys.stderr)
        return 2
    out = Path(args.output)
    tmp = out.with_name(f".{out.name}.partial")
    n = n_ok = 0
    try:
        fh = open(tmp, "w", newline="", encoding="utf-8")  # noqa: SIM115 - closed below
    except OSError as exc:
        print(f"marsupial localize: error: cannot write {args.output}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    try:
        with fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(OUTPUT_COLUMNS)
            for table in iter_readings(args.input):
                tension = None if args.ignore_tension else table.tension
                est = estimate(args.method, table.length, table.elevation, table.azimuth, table.quat,
                               tension=tension, params=params, noise=noise, floor_z=args.floor_z)
                write_estimate_rows(w, table.stamp, est)
                n += len(table.stamp)
                n_ok += int((est.status == 0).sum()) if len(table.stamp) else 0
        os.replace(tmp, out)
    except CsvFormatError as exc:
        print(f"marsupial localize: error: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:
        verb = "write" if exc.filename and str(exc.filename) in (str(tmp), str(out)) else "read"
        target = args.output if verb == "write" else args.input
        print(f"marsupial localize: error: cannot {verb} {target}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    finally:
        if tmp.exists():
            tmp.unlink()
    print(f"{args.method}: {n} readings, {n_ok} ok, {n - n_ok} flagged -> {args.output}",
          file=sys.stderr)
    return 0


def add_bench_commands(sub: argparse._SubParsersAction) -> None:
    """Register ``marsupial bench localizer`` and ``marsupial bench localizer-nees``."""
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

    q = sub.add_parser(
        "localizer-nees", help="covariance consistency (NEES) of catenary per tension band",
        description="Localize noisy synthetic studio readings with catenary and print, per band "
                    "of true horizontal tension, the mean NEES e^T C^-1 e (3 = consistent) of "
                    "the first-order covariance and of the weak-tension-corrected one, the mean "
                    "error and reported sigma sqrt(tr C) [m], and the weak_tension fraction.")
    q.add_argument("--noise", choices=("sim", "default"), default="sim",
                   help="sensor noise: the simulation's (default) or SensorNoise()")
    q.add_argument("--no-tension", action="store_true", help="do not use the reel tension")
    q.add_argument("-n", type=int, default=4000, metavar="N", help="readings per band (default 4000)")
    q.add_argument("--seed", type=int, default=1, help="random seed (default 1)")
    q.add_argument("--floor-z", type=float, default=None, metavar="M",
                   help="a floor at this height in the reel frame [m], <= 0: tethers that would "
                        "dip below it lie on it (default: no floor)")
    q.add_argument("--json", action="store_true", help="print the rows as a JSON list")
    q.set_defaults(func=_nees)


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
