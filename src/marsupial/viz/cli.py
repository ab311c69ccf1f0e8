"""``marsupial viz``: the Foxglove live view node, alone (next to a running system on the same domain)."""

from __future__ import annotations

import argparse


def add_commands(sub: argparse._SubParsersAction) -> None:
    """Adds ``marsupial viz``."""
    p = sub.add_parser("viz", help="Foxglove live view (WebSocket server) of the ROS domain",
                       description="Serve every topic of the domain, the transform tree and the 3-D scene "
                                   "to Foxglove (open ws://HOST:PORT). Runs until Ctrl-C.")
    p.add_argument("--port", type=int, default=8765, help="WebSocket port (default 8765; 0 = any free port)")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1)")
    p.add_argument("--world", default="", help="built-in world or world file whose walls and debris to draw")
    p.add_argument("--use-sim-time", action="store_true", help="stamp with /clock (as in a mission)")
    p.set_defaults(func=run)

    from marsupial.tf2_msgs_build import add_commands as add_setup_commands

    add_setup_commands(sub)  # `marsupial setup tf2-msgs`: /tf on DDS for the viz node


def viz_ros_args(port: int, host: str = "127.0.0.1", world: str = "", use_sim_time: bool = False) -> list[str]:
    """The node's ``--ros-args`` for these options (what the launcher passes too)."""
    args = ["--ros-args", "-p", f"port:={int(port)}", "-p", f"host:={host}",
            "-p", f"use_sim_time:={'true' if use_sim_time else 'false'}"]
    if world:
        args += ["-p", f"world:={world}"]
    return args


def run(args: argparse.Namespace) -> int:
    from marsupial.viz.node import main

    if not 0 <= args.port <= 65535:
        print(f"marsupial viz: --port: expected 0-65535, got {args.port}")
        return 2
    return main(viz_ros_args(args.port, args.host, args.world, args.use_sim_time))
