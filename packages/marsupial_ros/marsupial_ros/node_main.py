"""One ``main()`` for every node: the Jazzy init / spin / shutdown pattern.

``run_node(make_node, args, prog=...)`` does ``rclpy.init``, builds the node, spins it, and always
ends with ``destroy_node()`` and ``rclpy.try_shutdown()`` (``close()`` first, when the node has
one). Ctrl-C and an external shutdown end the run quietly; a ``ValueError`` while building the node
(a bad parameter) becomes ``PROG: message`` on stderr and exit code 2, never a traceback.

How the node is spun:

- by default ``rclpy.spin(node)``; a node with an ``exit_code()`` method is spun until that returns
  a code (``None`` = keep going), e.g. the mission executor's 0 (done) or 3 (planning failed);
- ``loop(node, stop)`` replaces the spin (the sim bridge owns its stepping loop); ``stop()`` is true
  once a signal arrived when ``flag_signals`` is set;
- ``flag_signals=True``: SIGINT and SIGTERM only set a flag (rclpy's handlers are not installed),
  so a node in the middle of a write (the recorder) finishes it and closes properly.
"""

from __future__ import annotations

import signal
import sys
from collections.abc import Callable
from typing import Any

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

__all__ = ["run_node", "spin_until_exit_code"]


def spin_until_exit_code(node: Any, stop: Callable[[], bool], period: float = 0.1) -> int:
    """Spin ``node`` until its ``exit_code()`` is not None, rclpy shuts down or ``stop()``; returns
    the code, or ``node.stopped_code`` (default 0) when stopped without one."""
    while rclpy.ok() and not stop():
        code = node.exit_code()
        if code is not None:
            return int(code)
        rclpy.spin_once(node, timeout_sec=period)
    code = node.exit_code()
    return int(code) if code is not None else int(getattr(node, "stopped_code", 0))


def run_node(make_node: Callable[[], Node], args: list[str] | None = None, *, prog: str,
             loop: Callable[[Any, Callable[[], bool]], int] | None = None, flag_signals: bool = False,
             interrupted_code: int = 0, bad_input_code: int = 2) -> int:
    """Run one node in the Jazzy pattern and return the process exit code (see the module doc).

    Args:
        make_node: builds the node (after ``rclpy.init``); may raise ``ValueError`` for bad input.
        args: command line (``--ros-args ...``), None = ``sys.argv``.
        prog: name for error messages.
        loop: custom spin ``loop(node, stop) -> exit code``.
        flag_signals: SIGINT/SIGTERM set a stop flag instead of raising in the middle of a callback.
        interrupted_code: exit code after Ctrl-C or an external shutdown.
        bad_input_code: exit code after a ``ValueError`` from ``make_node``.
    """
    stopped: list[int] = []
    if flag_signals:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, lambda signum, frame: stopped.append(signum))
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    else:
        rclpy.init(args=args)

    def stop() -> bool:
        return bool(stopped)

    node = None
    try:
        try:
            node = make_node()
        except ValueError as exc:
            sys.stderr.write(f"{prog}: {exc}\n")
            return bad_input_code
        if loop is not None:
            return int(loop(node, stop))
        if hasattr(node, "exit_code"):
            return spin_until_exit_code(node, stop)
        if flag_signals:
            while rclpy.ok() and not stop():
                rclpy.spin_once(node, timeout_sec=0.1)
            return 0
        rclpy.spin(node)
        return 0
    except (KeyboardInterrupt, ExternalShutdownException):
        return interrupted_code
    except RCLError:
        # a signal's shutdown of the context can race the executor's next wait set ("the given
        # context is not valid"): that is the same external shutdown, not a failure
        if rclpy.ok():
            raise
        return interrupted_code
    finally:
        if node is not None:
            close = getattr(node, "close", None)
            try:
                if callable(close):
                    close()
            finally:
                node.destroy_node()
        rclpy.try_shutdown()
