"""Creating PyBullet physics clients: the one place that decides DIRECT vs GUI.

Everything else receives the client it works in (``MarsupialSim(client, config)``); nothing uses
PyBullet's global connection. Callers outside the sim get a client here instead of importing
pybullet themselves.
"""

from __future__ import annotations

import os
import sys


def connect(gui: bool = False):
    """Open a new physics client.

    Args:
        gui: open a window (``pybullet.GUI``) instead of the headless ``pybullet.DIRECT``.

    Returns:
        a ``pybullet_utils.bullet_client.BulletClient``; disconnect it (or ``MarsupialSim.close()``)
        when done.

    Raises:
        ValueError: ``gui`` on Linux without ``DISPLAY``/``WAYLAND_DISPLAY`` (PyBullet would print
            "cannot connect to X server" and exit the process from C).
    """
    import pybullet
    from pybullet_utils.bullet_client import BulletClient

    if gui and sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                         or os.environ.get("WAYLAND_DISPLAY")):
        raise ValueError("gui: no display (DISPLAY is not set); run headless, without --gui")
    return BulletClient(connection_mode=pybullet.GUI if gui else pybullet.DIRECT)
