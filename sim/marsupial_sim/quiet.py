"""Silence PyBullet's native stdout chatter (``argv[0]=``, build time, URDF importer warnings).

PyBullet's C++ code writes straight to file descriptor 1, so ``contextlib.redirect_stdout``
cannot catch it; :func:`native_stdout_silenced` points fd 1 at ``/dev/null`` for the duration.
Python-level ``print`` inside the block is silenced too, so keep reporting outside it.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator


@contextlib.contextmanager
def native_stdout_silenced(enabled: bool = True) -> Iterator[None]:
    """Context manager: file descriptor 1 goes to ``/dev/null`` inside (no-op if disabled or
    stdout has no file descriptor, e.g. under some test runners)."""
    if not enabled:
        yield
        return
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):
        yield
        return
    sys.stdout.flush()
    saved = os.dup(fd)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, fd)
        os.close(saved)
        os.close(devnull)
