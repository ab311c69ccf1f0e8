"""The UGV carrier: differential drive, wheel odometry, reel mount and pose composition.

Pure numpy cores (no rclpy): :mod:`ugv_carrier.odometry`, :mod:`ugv_carrier.diff_drive`,
:mod:`ugv_carrier.mount`, :mod:`ugv_carrier.composition`, :mod:`ugv_carrier.transforms`,
:mod:`ugv_carrier.pose`. The ROS 2 node is :mod:`ugv_carrier.node` (imports rclpy).
"""

from ugv_carrier.composition import compose_position, compose_position_arrays
from ugv_carrier.diff_drive import (CommandStatus, DiffDriveController, DiffDriveLimits, WheelCommand,
                                    twist_from_wheel_speeds, wheel_speeds_from_twist)
from ugv_carrier.mount import DEFAULT_REEL_TRANSLATION, ReelMount
from ugv_carrier.odometry import (DiffDriveParams, OdometryNoise, OdometryOptions, OdomState, OdomStatus,
                                  WheelOdometry)
from ugv_carrier.pose import Pose3D

__all__ = [
    "CommandStatus", "DEFAULT_REEL_TRANSLATION", "DiffDriveController", "DiffDriveLimits", "DiffDriveParams",
    "OdomState", "OdomStatus", "OdometryNoise", "OdometryOptions", "Pose3D", "ReelMount", "WheelCommand",
    "WheelOdometry", "compose_position", "compose_position_arrays", "twist_from_wheel_speeds",
    "wheel_speeds_from_twist",
]
