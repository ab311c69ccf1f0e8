"""Entry point of every process the launcher starts: ties the child's life to the launcher's.

``python -m marsupial.child --parent PID -- MODULE:FUNCTION [ARGS...]`` asks Linux to send the
child SIGTERM when the launcher dies (``PR_SET_PDEATHSIG``, so even a SIGKILLed launcher leaves no
orphan), exits at once if the launcher is already gone, then calls ``FUNCTION()`` with ``sys.argv``
set to ``[MODULE, ARGS...]`` (so ``rclpy.init()`` sees the ROS arguments) and exits with its
return value.
"""

from __future__ import annotations

import ctypes
import importlib
import os
import signal
import sys

_PR_SET_PDEATHSIG = 1


def _die_with_parent(parent: int) -> None:
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - non-glibc systems
            pass
    if parent > 0 and os.getppid() != parent:  # the launcher died before prctl took effect
        sys.exit(143)


def main(argv: list[str] | None = None) -> int:
    """Parse ``--parent PID -- MODULE:FUNCTION ARGS...``, then run the target."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parent = 0
    if len(argv) >= 2 and argv[0] == "--parent":
        try:
            parent = int(argv[1])
        except ValueError:
            sys.stderr.write(f"marsupial.child: --parent: expected a process id, got {argv[1]!r}\n")
            return 2
        argv = argv[2:]
    if argv and argv[0] == "--":
        argv = argv[1:]
    if not argv or ":" not in argv[0]:
        sys.stderr.write("usage: python -m marsupial.child [--parent PID] -- MODULE:FUNCTION [ARGS...]\n")
        return 2
    _die_with_parent(parent)
    module_name, func_name = argv[0].split(":", 1)
    sys.argv = [module_name, *argv[1:]]
    func = getattr(importlib.import_module(module_name), func_name)
    result = func()
    return int(result or 0)


if __name__ == "__main__":
    sys.exit(main())
