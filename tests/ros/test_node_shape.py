"""Every node in one shape: a module-level Node class built in-process, a tiny main() through
marsupial_ros.node_main.run_node, bad parameters as one line and exit code 2 (real DDS, no mocks)."""

from __future__ import annotations

import numpy as np
import pytest

from marsupial.tf_pairing import MapOdomPairing
from marsupial_core import transforms as tf

pytestmark = pytest.mark.ros


@pytest.fixture
def rclpy_context(ros_env):
    import rclpy

    context = rclpy.Context()
    rclpy.init(context=context)
    yield context
    rclpy.try_shutdown(context=context)


def test_nodes_are_importable_and_built_in_process(rclpy_context, tmp_path) -> None:
    from rclpy.parameter import Parameter

    from marsupial.executor_node import MissionExecutorNode
    from marsupial.navigation.node import NavigationNode
    from marsupial.recorder_node import RecorderNode

    nav = NavigationNode(context=rclpy_context, parameter_overrides=[Parameter("world", value="studio")])
    assert nav.get_name() == "navigation" and nav.ctl is not None
    nav.destroy_node()
    ex = MissionExecutorNode(context=rclpy_context,
                             parameter_overrides=[Parameter("mission", value="short_hover")])
    assert ex.mission.name == "short_hover" and ex.exit_code() is None and ex.core.route_odom
    ex.destroy_node()
    rec = RecorderNode(context=rclpy_context, parameter_overrides=[Parameter("output", value=str(tmp_path / "bag"))])
    rec.close()
    rec.destroy_node()
    assert (tmp_path / "bag" / "metadata.yaml").exists()
    from tether_localizer.node import TetherLocalizerNode
    loc = TetherLocalizerNode(context=rclpy_context,
                              parameter_overrides=[Parameter("reel_mount", value=[0.0, 0.0, 0.3])])
    assert loc.core.method == "catenary" and loc.core.floor_z == pytest.approx(-0.3)
    loc.destroy_node()


@pytest.mark.parametrize("module,prog,message", [
    ("marsupial.executor_node", "mission_executor", "parameter 'mission' is required"),
    ("marsupial.recorder_node", "mission_recorder", "parameter 'output' (bag folder) is required"),
    ("marsupial.navigation.node", "navigation", "unknown world"),
    ("tether_localizer.node", "marsupial-tether-localizer", "parameter method"),
])
def test_bad_parameters_exit_2_with_one_line(ros_env, module, prog, message) -> None:
    import subprocess
    import sys

    args = (["--ros-args", "-p", "world:=no_such_world"] if module.endswith("navigation.node")
            else ["--ros-args", "-p", "method:=bogus"] if module.startswith("tether_localizer")
            else [])
    out = subprocess.run([sys.executable, "-m", module, *args], env=ros_env, capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 2, out.stderr
    assert f"{prog}: " in out.stderr and message in out.stderr and "Traceback" not in out.stderr


def test_map_odom_pairing_any_order() -> None:
    pairing = MapOdomPairing(tolerance_ns=5_000_000)
    odom_q = tf.quat_from_yaw(0.3)
    assert pairing.add_odom(1_000_000_000, [1.0, 0.0, 0.0], odom_q, "odom") is None
    gt_q = tf.quat_from_yaw(0.8)
    stamp, frame, t, q = pairing.add_ground_truth(1_002_000_000, [3.0, 1.0, 0.0], gt_q)
    assert stamp == 1_000_000_000 and frame == "odom"
    # map -> odom ∘ odom -> base_link == map -> base_link
    tb, qb = tf.compose(t, q, [1.0, 0.0, 0.0], odom_q)
    np.testing.assert_allclose(tb, [3.0, 1.0, 0.0], atol=1e-12)
    assert tf.yaw_of(qb) == pytest.approx(0.8)
    assert pairing.add_ground_truth(1_003_000_000, [3.0, 1.0, 0.0], gt_q) is None   # emitted once
    assert pairing.add_ground_truth(2_000_000_000, [3.0, 1.0, 0.0], gt_q) is None   # no odometry near
