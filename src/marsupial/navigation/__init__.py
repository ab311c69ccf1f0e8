"""Tether-based navigation: the paper's three-loop controller (Eq. 21), position mode on the
localizer's estimate, and path followers for the UGV, UAV and reel. Pure cores (no rclpy);
``marsupial.navigation.node`` is the ROS 2 node on top."""

from marsupial.navigation.path_follow import (DriveCommand, PurePursuit, PurePursuitParams, UavPathCommand,
                                              UavPathParams, UavPathTracker)
from marsupial.navigation.pid import PID, PIDGains
from marsupial.navigation.position_mode import SetpointCommand, SetpointCorrector, SetpointCorrectorParams
from marsupial.navigation.tether_nav import (TetherNavCommand, TetherNavigator, TetherNavParams,
                                             desired_arc_length, general_arc_length, paper_arc_length,
                                             point_from_spherical, spherical_from_point)

__all__ = [
    "PID", "PIDGains", "SetpointCorrector", "SetpointCorrectorParams", "SetpointCommand",
    "TetherNavigator", "TetherNavParams", "TetherNavCommand", "desired_arc_length", "general_arc_length",
    "paper_arc_length", "point_from_spherical", "spherical_from_point", "PurePursuit",
    "PurePursuitParams", "DriveCommand", "UavPathTracker", "UavPathParams", "UavPathCommand",
]
