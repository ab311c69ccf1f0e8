"""Same seed, same run; different seed, different sensor noise."""

from __future__ import annotations

import numpy as np
import pybullet
from pybullet_utils import bullet_client

from marsupial_sim import MarsupialSim, SimConfig


def _run(seed: int, gusts: bool = True):
    cfg = SimConfig(seed=seed)
    cfg.gusts.enabled = gusts
    client = bullet_client.BulletClient(connection_mode=pybullet.DIRECT)
    try:
        sim = MarsupialSim(client, cfg)
        frames = []
        sim.set_ugv_cmd(0.3, 0.2)
        sim.set_reel_length_cmd(sim.reel_length + 0.05)
        for _ in range(90):
            sim.step()
            frames.append(sim.read_sensors())
        return frames, sim.ground_truth(), sim.tether_points()
    finally:
        client.disconnect()


def test_same_seed_gives_the_same_run():
    a_frames, a_gt, a_pts = _run(7)
    b_frames, b_gt, b_pts = _run(7)
    assert a_frames == b_frames
    assert a_gt == b_gt
    assert np.array_equal(a_pts, b_pts)


def test_other_seed_gives_other_noise():
    a_frames, _, _ = _run(7)
    c_frames, _, _ = _run(8)
    assert a_frames[-1].tether_elevation != c_frames[-1].tether_elevation
