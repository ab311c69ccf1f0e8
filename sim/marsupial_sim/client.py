"""Creating PyBullet physics clients: the one place that decides DIRECT vs GUI.

Everything else receives the client it works in (``MarsupialSim(client, config)``); nothing uses
PyBullet's global connection. Callers outside the sim get a client here instead of importing
pybullet themselves.
"""

from __future__ import annotations

import os
import sys
import weakref

#: the renderer PyBullet's DIRECT and GUI clients load at start (``getCameraImage`` without OpenGL)
TINY_RENDERER_PLUGIN = "tinyRendererPlugin"
_renderer_dropped: "weakref.WeakSet" = weakref.WeakSet()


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


def drop_renderer(client) -> bool:
    """Unload PyBullet's TinyRenderer plugin from a physics client that renders nothing.

    The plugin builds a render mesh for every link collider a body is created with (a visual shape
    or not) and follows every body each step. Rebuilding the tether's chain (a multibody of about
    20 colliders, 20 times a second while the reel moves) spent 3.5 ms of its 3.8 ms
    ``createMultiBody`` there; the reel-moving sim ran at about half the speed. Physics and
    collisions do not use it: the same run gives the same numbers. ``getCameraImage`` on the
    client returns an empty image afterwards (keep it with ``SimConfig.camera_rendering``).

    Args:
        client: a ``BulletClient``; dropped at most once per client (a second
            ``loadPlugin`` would try to open a file of that name and print PyBullet warnings).

    Returns:
        True if the plugin was unloaded now, False if it was not there (or already dropped).
    """
    if client in _renderer_dropped:
        return False
    _renderer_dropped.add(client)
    try:
        pid = client.loadPlugin(TINY_RENDERER_PLUGIN)   # the loaded plugin's id, not a new load
    except Exception:  # a PyBullet build without plugins: nothing to drop
        return False
    if pid is None or pid < 0:
        return False
    client.unloadPlugin(pid)
    return True
