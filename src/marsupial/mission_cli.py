"""``marsupial demo`` and ``marsupial mission ...``: what a user runs first.

``marsupial mission run MISSION [--gui] [--out DIR] [--speed X]`` runs a mission file (or a
built-in mission name) with every node as its own process on a private ROS domain; see
:mod:`marsupial.launcher`. ``marsupial mission validate MISSION`` checks a file without starting
anything; ``marsupial mission list`` lists the built-in missions; ``marsupial mission evaluate BAG``
re-runs the offline evaluation of a recording.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path


def _demo(args: argparse.Namespace) -> int:
    """The built-in ``demo`` mission, headless and as fast as the machine allows; ``--synthetic``:
    the localizer alone on generated readings (no sim, no ROS)."""
    if args.synthetic:
        from tether_localizer.demo import run_demo

        return run_demo(n=args.readings, seed=args.seed)
    from marsupial.mission import builtin_mission_names

    if "demo" not in builtin_mission_names():  # pragma: no cover - packaging error
        print("no built-in 'demo' mission; running the synthetic demo", file=sys.stderr)
        from tether_localizer.demo import run_demo

        return run_demo(n=args.readings, seed=args.seed)
    run_args = argparse.Namespace(mission="demo", out=args.out, speed=args.speed, gui=args.gui, json=False,
                                  no_progress=False, domain_id=None)
    return _run(run_args)


def _load(name: str):
    from marsupial.mission import MissionError, load_mission

    try:
        return load_mission(name), None
    except MissionError as exc:
        return None, str(exc)


def _mission_text(name: str) -> str:
    from marsupial.mission import read_mission_text

    return read_mission_text(name)


def _port(text: str) -> int:
    """``--viz PORT``: a TCP port, 1..65535."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a port number, got {text!r}") from None
    if not 1 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"expected a port in 1..65535, got {value}")
    return value


def _domain_id(text: str) -> int:
    """``--domain-id``: an integer in the range :func:`marsupial.ros_env.isolated_ros_env` takes."""
    from marsupial.ros_env import DOMAIN_RANGE

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value not in DOMAIN_RANGE:
        raise argparse.ArgumentTypeError(f"must be in {DOMAIN_RANGE.start}..{DOMAIN_RANGE.stop - 1} "
                                         f"(ROS 2 domains safe on Linux), got {value}")
    return value


def prepare_out_dir(out: Path) -> str | None:
    """Create the output folder ``out`` (and its parents); a message when it cannot be used:
    not creatable, not a folder, not writable, or already holding a recording."""
    import os

    try:
        if out.exists() and not out.is_dir():
            return f"{out} exists and is not a folder"
        if (out / "bag").exists():
            return f"{out / 'bag'} exists; choose another --out"
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        return f"cannot create the output folder {out}: {exc.strerror or exc}"
    if not os.access(out, os.W_OK | os.X_OK):
        return f"the output folder {out} is not writable"
    return None


def _run(args: argparse.Namespace) -> int:
    mission, error = _load(args.mission)
    if error:
        print(f"marsupial mission run: invalid mission: {error}", file=sys.stderr)
        return 2
    import os

    if args.gui and sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                             or os.environ.get("WAYLAND_DISPLAY")):
        print("marsupial mission run: --gui needs a display (DISPLAY is not set)", file=sys.stderr)
        return 2
    from marsupial.launcher import RunOptions, default_out_dir, run_mission
    from marsupial.evaluation import format_table

    out = Path(args.out) if args.out else default_out_dir(mission)
    problem = prepare_out_dir(out)
    if problem:
        print(f"marsupial mission run: {problem}", file=sys.stderr)
        return 2
    speed = 1.0 if args.speed is None else args.speed
    if not math.isfinite(speed) or speed > 1e6:
        print(f"marsupial mission run: --speed: expected a finite number <= 1e6 (0 or less: as fast as "
              f"possible), got {speed}", file=sys.stderr)
        return 2
    try:
        text = _mission_text(args.mission)
    except ValueError as exc:
        print(f"marsupial mission run: {exc}", file=sys.stderr)
        return 2
    opts = RunOptions(out_dir=out, speed=speed, gui=args.gui, progress=not args.no_progress,
                      domain_id=args.domain_id, viz_port=getattr(args, "viz", None))
    print(f"mission {mission.name}: {mission.duration:g} s sim, speed "
          f"{'max' if speed <= 0 else speed}, output {out}", file=sys.stderr)
    if opts.viz_port is not None:
        print(f"live view: ws://127.0.0.1:{opts.viz_port} (Foxglove: Open connection, Foxglove WebSocket)",
              file=sys.stderr)
    try:
        result = run_mission(mission, text, opts)
    except (RuntimeError, ValueError, OSError) as exc:   # e.g. no free ROS_DOMAIN_ID, out not writable
        print(f"marsupial mission run: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(result.summary, indent=2))
    else:
        teams = result.summary.get("teams")
        sections = [(f"team {name} ({sec.get('namespace', '')}): {sec.get('status', '?')}", sec)
                    for name, sec in teams.items()] if isinstance(teams, dict) else [("", result.summary)]
        for title, sec in sections:
            if title:
                print(title)
            _print_team(sec)
        print(f"status: {result.summary['status']} ({result.reason}); summary: {out / 'summary.json'}")
    if result.report is not None:
        print(f"report: {result.report} (and {result.report.with_suffix('.html')})")
    else:
        print("report: not written (see the warning above)", file=sys.stderr)
    failed = result.summary.get("failed_process")
    if failed:
        print(f"--- last lines of {failed['log']} ---\n{failed['log_tail']}", file=sys.stderr)
    return result.code


def _print_team(summary: dict) -> None:
    """The error table and the planned goals of one team's section of summary.json."""
    from marsupial.evaluation import format_table

    print(format_table(summary))
    planning = summary.get("planning")
    if planning:
        for i, g in enumerate(planning["goals"]):
            fin = g.get("final_m")
            print(f"goal {i} at t = {g['t_s']:g} s {g['position']} ({g['frame']}): "
                  + ("reached" if g["reached"] else "NOT reached")
                  + (f", final distance {fin:.2f} m" if fin is not None else ""))
        print(f"planner: {len(planning['planner_answers'])} answer(s), {planning['planner_failures']} failure(s), "
              f"{len(planning['uav_paths'])} UAV path(s)")


def _validate(args: argparse.Namespace) -> int:
    mission, error = _load(args.mission)
    if error:
        print(f"invalid: {error}", file=sys.stderr)
        return 2
    teams = [v for v in mission.team_views()]
    for v in teams:
        who = f"team {v.team}: " if v.team else ""
        print(f"ok: {who}{mission.name} ({mission.duration:g} s, world {mission.world}, "
              f"{len(v.ugv.route)} waypoints, {len(v.targets)} UAV targets, {len(v.goals)} planned goals, "
              f"method {v.localizer.method})")
    return 0


def _list(args: argparse.Namespace) -> int:
    from marsupial.mission import builtin_mission_names, load_mission

    for name in builtin_mission_names():
        m = load_mission(name)
        print(f"{name:<16} {m.duration:6.1f} s  {m.description}")
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    from marsupial.evaluation import (evaluate, format_table, mission_of_bag, physical_params,
                                      recorded_mission_noise)

    bag = Path(args.bag)
    if not bag.is_dir() or not (any(bag.glob("*.mcap")) or (bag / "metadata.yaml").exists()):
        print(f"marsupial mission evaluate: {bag} is not a recording (a rosbag2 folder with an .mcap "
              f"file, e.g. OUT/bag)", file=sys.stderr)
        return 2
    # the noise model of the mission that ran (OUT/mission.yaml), as in its summary.json; a team's
    # own localizer section in a several-team file
    ns = "/" + (args.namespace or "").strip("/")
    recorded = mission_of_bag(bag)
    if ns != "/" and isinstance(recorded, dict) and isinstance(recorded.get("teams"), list):
        recorded = next((t for t in recorded["teams"] if isinstance(t, dict) and t.get("name") == ns.strip("/")), {})
    try:
        result = evaluate(bag, physical_params(), recorded_mission_noise(recorded),
                          in_loop_method=args.method, namespace=ns)
    except Exception as exc:  # noqa: BLE001 - a broken recording is a message, not a traceback
        print(f"marsupial mission evaluate: cannot evaluate {bag}: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    print(json.dumps(result, indent=2, default=str) if args.json else format_table(result))
    return 0


def add_commands(sub: argparse._SubParsersAction) -> None:
    """Register ``marsupial demo`` and ``marsupial mission``."""
    demo = sub.add_parser("demo", help="run the default mission headless",
                          description="Run the built-in 'demo' mission (sim, carrier, localizer, planner, "
                                      "navigation, recorder over ROS 2) headless, print its localization "
                                      "errors and goals, and write the report; with "
                                      "--synthetic, run the localizer alone on generated readings.")
    demo.add_argument("--synthetic", action="store_true",
                      help="no sim, no ROS: the localizer methods on generated readings")
    demo.add_argument("--readings", type=int, default=2000, help="--synthetic: generated readings (default 2000)")
    demo.add_argument("--seed", type=int, default=0, help="--synthetic: random seed (default 0)")
    demo.add_argument("--out", help="output folder (default missions_out/demo-<UTC time>)")
    demo.add_argument("--speed", type=float, default=2.0,
                      help="sim time per wall time (default 2; 0 = as fast as possible, which on a loaded "
                           "machine starves the closed loop of fresh estimates)")
    demo.add_argument("--gui", action="store_true", help="show the PyBullet window")
    demo.set_defaults(func=_demo)

    mission = sub.add_parser("mission", help="run, validate and evaluate simulated missions over ROS 2",
                             description="Simulated missions: every node in its own process on a "
                                         "private ROS 2 domain, recorded to rosbag2/MCAP.")
    msub = mission.add_subparsers(dest="mission_command", metavar="COMMAND", required=True)
    run = msub.add_parser("run", help="run a mission file or built-in mission",
                          description="Validate MISSION, start sim bridge, carrier, localizer, recorder, "
                                      "executor (and planner and navigation when the mission needs them) "
                                      "as separate processes, run it, stop everything, and write bag/ "
                                      "(rosbag2, MCAP), summary.json and report.md/.html to the output folder. "
                                      "Exit status: 0 ok (every expectation of the mission's expect section "
                                      "held), 3 degraded, 1 failed (a process died or stalled, the robots left "
                                      "the world, a goal was missed...), 2 invalid input, 130 / 143 "
                                      "interrupted; summary.json says why.")
    run.add_argument("mission", help="mission YAML file or built-in name (see 'marsupial mission list')")
    run.add_argument("--out", help="output folder (default missions_out/<name>-<UTC time>)")
    run.add_argument("--speed", type=float, default=None,
                     help="sim time per wall time (default 1: real time; 0 = as fast as possible)")
    run.add_argument("--gui", action="store_true", help="show the PyBullet window")
    run.add_argument("--viz", nargs="?", type=_port, const=8765, default=None, metavar="PORT",
                     help="Foxglove live view on ws://127.0.0.1:PORT (default port 8765): every topic, /tf "
                          "and the 3-D scene; open it in Foxglove (Open connection, Foxglove WebSocket)")
    run.add_argument("--json", action="store_true", help="print summary.json instead of the table")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.add_argument("--domain-id", type=_domain_id, default=None, metavar="1..101",
                     help="ROS_DOMAIN_ID, 1..101 (the domains safe on Linux; default: a random free one)")
    run.set_defaults(func=_run)
    val = msub.add_parser("validate", help="check a mission file without starting anything",
                          description="Validate a mission file; print the first error, naming the field.")
    val.add_argument("mission")
    val.set_defaults(func=_validate)
    lst = msub.add_parser("list", help="list the built-in missions", description="List the built-in missions.")
    lst.set_defaults(func=_list)
    ev = msub.add_parser("evaluate", help="offline localization error of a recording",
                         description="Re-run all localizer methods on a recorded bag against ground truth.")
    ev.add_argument("bag", help="rosbag2 folder (OUT/bag)")
    ev.add_argument("--method", default=None, help="method the in-loop localizer used (label only)")
    ev.add_argument("--json", action="store_true")
    ev.add_argument("--namespace", default="/", help="the team of a several-team recording (e.g. /team1; "
                    "default: the root namespace)")
    ev.set_defaults(func=_evaluate)
