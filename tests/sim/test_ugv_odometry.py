"""The UGV drives a square on wheel velocities; odometry from its noisy, slipping wheel encoders
drifts a plausible, non-zero amount."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marsupial_sim import MarsupialSim, SimConfig
from marsupial_sim.geometry import yaw_of


class _TinyOdometry:
    """Fallback differential-drive integration (used only if ugv_carrier is not installed)."""

    def __init__(self, radius: float, track: float):
        self.r, self.b = radius, track
        self.x = self.y = self.yaw = 0.0
        self.prev = None

    def update(self, left: float, right: float) -> None:
        if self.prev is not None:
            dl = (left - self.prev[0]) * self.r
            dr = (right - self.prev[1]) * self.r
            ds, dth = 0.5 * (dl + dr), (dr - dl) / self.b
            self.x += ds * math.cos(self.yaw + 0.5 * dth)
            self.y += ds * math.sin(self.yaw + 0.5 * dth)
            self.yaw += dth
        self.prev = (left, right)


def _drive_square(seed: int):
    cfg = SimConfig(seed=seed)
    radius, track = cfg.ugv.wheel_radius_m, cfg.ugv.track_width_m * cfg.ugv.skid_factor
    try:
        from ugv_carrier.odometry import DiffDriveParams, WheelOdometry

        odo = WheelOdometry(DiffDriveParams(wheel_radius=radius, track_width=track))

        def update(frame):
            odo.update(frame.stamp, frame.wheel_left_angle, frame.wheel_right_angle)

        def pose():
            s = odo.state()
            return s.x, s.y, s.yaw
    except ImportError:  # pragma: no cover
        tiny = _TinyOdometry(radius, track)

        def update(frame):
            tiny.update(frame.wheel_left_angle, frame.wheel_right_angle)

        def pose():
            return tiny.x, tiny.y, tiny.yaw

    import pybullet
    from pybullet_utils import bullet_client

    client = bullet_client.BulletClient(connection_mode=pybullet.DIRECT)
    try:
        sim = MarsupialSim(client, cfg)
        gt0 = sim.ground_truth()
        offset = sim.uav_setpoint - np.array(gt0.reel_position)
        update(sim.read_sensors())
        path = []

        def run(v: float, w: float, seconds: float) -> None:
            sim.set_ugv_cmd(v, w)
            for _ in range(int(round(seconds / sim.control_period))):
                gt = sim.ground_truth()
                sim.set_uav_setpoint(np.array(gt.reel_position) + offset, gt.ugv_linear_velocity)
                sim.step()
                update(sim.read_sensors())
                path.append(gt.ugv_position[:2])

        for _ in range(4):
            run(0.5, 0.0, 3.0)
            run(0.0, 0.5, math.pi / 2 / 0.5)
        run(0.0, 0.0, 1.0)
        gt = sim.ground_truth()
        uav_err = float(np.linalg.norm(np.array(gt.uav_position) - sim.uav_setpoint))
        return gt, pose(), np.array(path), uav_err
    finally:
        client.disconnect()


def test_square_drive_odometry_drifts_plausibly():
    gt, (ox, oy, oyaw), path, uav_err = _drive_square(seed=0)
    # it really drove: a square-ish loop about 1.5 m on a side
    extent = path.max(axis=0) - path.min(axis=0)
    assert np.all(extent > 1.0), extent
    drift = math.hypot(gt.ugv_position[0] - ox, gt.ugv_position[1] - oy)
    heading = abs(math.remainder(yaw_of(np.array(gt.ugv_orientation)) - oyaw, 2 * math.pi))
    # ~6 m driven: skid steering, tyre radius mismatch and slip give a few percent drift
    assert 0.02 < drift < 1.0, drift
    assert 0.005 < heading < 1.0, heading
    # the UAV followed the moving reel
    assert uav_err < 0.3


@pytest.mark.parametrize("seed", [1])
def test_encoder_noise_depends_on_seed_not_the_physics(seed):
    gt_a, pose_a, _, _ = _drive_square(seed=0)
    gt_b, pose_b, _, _ = _drive_square(seed=seed)
    assert np.allclose(gt_a.ugv_position, gt_b.ugv_position, atol=1e-9)   # same physics
    assert not np.allclose(pose_a, pose_b)                                 # different encoders
