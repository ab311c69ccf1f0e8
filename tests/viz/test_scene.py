"""The scene and the transform tree, pure (no rclpy.init, no server)."""

from __future__ import annotations

import math
from types import SimpleNamespace as NS

import numpy as np
import pytest

from marsupial_core import frames
from marsupial_core.world import load_world
from marsupial.tf_tree import TF, TF_STATIC, TfTree
from marsupial.viz import scene


def test_world_markers_hold_every_obstacle_in_map_with_its_size_and_yaw() -> None:
    world = load_world("cluttered")
    markers = scene.world_markers(world)
    boxes = [m for m in markers if m.ns.startswith("world/") and m.ns not in ("world/floor", "world/bounds")]
    assert len(boxes) == len(world.obstacles) > 0
    for m, box in zip(boxes, world.obstacles):
        assert m.frame_id == frames.MAP and m.kind == scene.CUBE and m.text == box.name
        assert m.position == pytest.approx(box.center) and m.scale == pytest.approx(box.size)
        assert 2 * math.atan2(m.orientation[2], m.orientation[3]) == pytest.approx(box.yaw)
        assert m.ns == f"world/{box.kind}"
    bounds = next(m for m in markers if m.ns == "world/bounds")
    assert len(bounds.points) == 24  # 12 edges of the bounding box
    assert np.min(bounds.points, axis=0) == pytest.approx(world.bounds_min)


def test_believed_tether_is_a_catenary_of_the_paid_out_length_from_the_reel_to_the_estimate() -> None:
    est, length = (1.0, 0.3, 1.2), 1.9
    m = scene.believed_tether(est, length)
    pts = np.array(m.points)
    assert m.frame_id == frames.REEL and m.kind == scene.LINE_STRIP
    assert pts[0] == pytest.approx([0, 0, 0], abs=1e-9) and pts[-1] == pytest.approx(est, abs=1e-9)
    assert np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)) == pytest.approx(length, rel=2e-3)
    assert pts[:, 2].min() < 0  # slack: it sags below the reel
    taut = np.array(scene.believed_tether(est, 0.5).points)  # shorter than the chord: straight
    assert np.allclose(np.cross(taut[1:] - taut[0], np.array(est)), 0, atol=1e-9)
    assert scene.believed_tether((math.nan, 0, 1), 2.0) is None
    assert scene.believed_tether(est, -1.0) is None


def test_polyline_drops_non_finite_points_and_needs_two() -> None:
    m = scene.polyline_marker("path/uav", [(0, 0, 1), (math.nan, 0, 0), (1, 0, 1)], "odom", (1, 1, 1, 1))
    assert m.points == ((0.0, 0.0, 1.0), (1.0, 0.0, 1.0))
    assert scene.polyline_marker("x", [(0, 0, 0)], "map", (1, 1, 1, 1)) is None


def _t(sec: float):
    return NS(stamp=NS(sec=int(sec), nanosec=int(round((sec % 1) * 1e9))))


def test_tf_tree_gives_map_odom_base_reel_uav() -> None:
    tree = TfTree()
    q = (0.0, 0.0, 0.0, 1.0)
    mount = NS(header=NS(frame_id="base_link", **vars(_t(0))), pose=NS(position=NS(x=0, y=0, z=0.45),
                                                                      orientation=NS(x=0, y=0, z=0, w=1)))
    (topic, tr), = tree.update("/ugv/reel_mount", "geometry_msgs/msg/PoseStamped", mount)
    assert topic == TF_STATIC and (tr.parent, tr.child) == ("base_link", "reel")
    odom = NS(header=NS(frame_id="odom", **vars(_t(1.5))), child_frame_id="base_link",
              pose=NS(pose=NS(position=NS(x=1.0, y=0, z=0), orientation=NS(x=0, y=0, z=0, w=1))))
    got = tree.update("/ugv/odom", "nav_msgs/msg/Odometry", odom)
    assert [(t, x.parent, x.child) for t, x in got] == [(TF, "odom", "base_link")]
    truth = NS(header=NS(frame_id="map", **vars(_t(1.5))), pose=NS(position=NS(x=3.0, y=1.0, z=0),
                                                                  orientation=NS(x=0, y=0, z=0, w=1)))
    (topic, tr), = tree.update("/sim/ground_truth/ugv", "geometry_msgs/msg/PoseStamped", truth)
    assert (topic, tr.parent, tr.child) == (TF, "map", "odom")
    assert tr.translation == pytest.approx((2.0, 1.0, 0.0)) and tr.rotation == pytest.approx(q)
    est = NS(header=NS(frame_id="reel", **vars(_t(1.6))),
             pose=NS(pose=NS(position=NS(x=0.5, y=0, z=1.0), orientation=NS(x=0, y=0, z=0, w=1))))
    (topic, tr), = tree.update("/uav/pose_reel", "geometry_msgs/msg/PoseWithCovarianceStamped", est)
    assert (tr.parent, tr.child, tr.stamp_ns) == ("reel", "uav", 1_600_000_000)
    assert set(tree.latest) == {"reel", "base_link", "odom", "uav"}
    assert tree.update("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", NS()) == []
