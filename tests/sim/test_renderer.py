"""The physics client renders nothing unless asked (``SimConfig.camera_rendering``): PyBullet's
TinyRenderer meshed every collider of every rebuilt tether chain, half the sim's time while the reel
moved. With ``camera_rendering`` a headless camera on the physics client still sees the world."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from marsupial_sim.client import connect, drop_renderer
from marsupial_sim.config import SimConfig
from marsupial_sim.simulation import MarsupialSim


def _segmentation(client) -> np.ndarray:
    import pybullet

    view = client.computeViewMatrix([3, -3, 3], [0, 0, 0.5], [0, 0, 1])
    proj = client.computeProjectionMatrixFOV(60, 1, 0.1, 20)
    img = client.getCameraImage(64, 64, view, proj, renderer=pybullet.ER_TINY_RENDERER)
    return np.reshape(np.asarray(img[4]), (64, 64))


def test_drop_renderer_unloads_once_per_client() -> None:
    client = connect()
    try:
        assert drop_renderer(client) is True
        assert drop_renderer(client) is False      # no second loadPlugin (it would print warnings)
    finally:
        client.disconnect()


@pytest.mark.parametrize("camera", [False, True])
def test_the_sim_drops_the_renderer_unless_camera_rendering(camera: bool) -> None:
    client = connect()
    try:
        MarsupialSim(client, replace(SimConfig(), camera_rendering=camera))
        seen = np.unique(_segmentation(client))
        if camera:
            assert (seen >= 1).any()                # the UGV, the tether, the UAV
            assert drop_renderer(client) is True    # still loaded
        else:
            assert not (seen >= 1).any()            # nothing drawn
            assert drop_renderer(client) is False   # already dropped
    finally:
        client.disconnect()


def test_camera_rendering_must_be_a_bool() -> None:
    with pytest.raises(ValueError, match="SimConfig.camera_rendering: expected true or false"):
        replace(SimConfig(), camera_rendering="yes").validate()
