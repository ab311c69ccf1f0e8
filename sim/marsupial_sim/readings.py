"""What the simulation hands out per team: sensor readings and ground truth (pure dataclasses)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SensorFrame:
    """What estimators may see (noisy, quantised, biased; all figures from ``SensorNoise``).

    Attributes:
        stamp: sim time [s].
        tether_length: paid-out length from the reel encoder [m].
        tether_elevation: tether tangent at the UAV end above the reel frame's x-y plane [rad].
        tether_azimuth: same tangent's azimuth from reel +x toward +y [rad].
        tension: tether tension at the reel [N]: the control-period mean of the force the chain
            pulls on the spool, plus noise.
        imu_orientation: UAV body attitude *relative to the reel frame*, quaternion (x, y, z, w):
            ``q_reel^-1 * q_uav``; so ``n = R(q) [0, 0, 1]`` is the thrust axis in the reel frame
            and the lean angle is ``asin(n_z)``.
        imu_angular_velocity: body rates in the UAV body frame [rad/s] (3,).
        wheel_left_angle: left wheel encoder angle [rad] (mean of the two left wheels).
        wheel_right_angle: right wheel encoder angle [rad].
    """

    stamp: float
    tether_length: float
    tether_elevation: float
    tether_azimuth: float
    tension: float
    imu_orientation: tuple[float, float, float, float]
    imu_angular_velocity: tuple[float, float, float]
    wheel_left_angle: float
    wheel_right_angle: float


@dataclass(frozen=True)
class GroundTruth:
    """True state, for evaluation only (never feed it to an estimator).

    Positions [m] and quaternions (x, y, z, w) in ``map``.

    Attributes:
        stamp: sim time [s].
        ugv_position, ugv_orientation: UGV base frame (Husky base_footprint, on the ground).
        ugv_linear_velocity: [m/s] (3,) in map; ugv_angular_velocity: [rad/s] (3,) in map.
        reel_position, reel_orientation: reel frame (tether exit).
        uav_position, uav_orientation: UAV body (centre of mass).
        uav_velocity: [m/s] (3,) in map.
        tether_length: sum of the actual segment lengths [m].
        tension_reel: force the chain pulls on the reel [N], mean over the last control period
            (a taut, inextensible chain's instantaneous tension rings at the physics rate);
            tension_uav: force between tether and UAV now [N].
        tether_elevation, tether_azimuth: true end tangent angles in the reel frame [rad].
        uav_position_reel: UAV attachment point in the reel frame [m] (3,).
        uav_orientation_reel: UAV attitude relative to the reel frame (x, y, z, w).
    """

    stamp: float
    ugv_position: tuple[float, float, float]
    ugv_orientation: tuple[float, float, float, float]
    ugv_linear_velocity: tuple[float, float, float]
    ugv_angular_velocity: tuple[float, float, float]
    reel_position: tuple[float, float, float]
    reel_orientation: tuple[float, float, float, float]
    uav_position: tuple[float, float, float]
    uav_orientation: tuple[float, float, float, float]
    uav_velocity: tuple[float, float, float]
    tether_length: float
    tension_reel: float
    tension_uav: float
    tether_elevation: float
    tether_azimuth: float
    uav_position_reel: tuple[float, float, float]
    uav_orientation_reel: tuple[float, float, float, float]
