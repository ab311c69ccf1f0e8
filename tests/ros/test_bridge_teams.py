"""The sim bridge with several teams: each team's topics under its name, its frames prefixed,
its own odometry origin and diagnostics status; one /clock (issue #11)."""

from __future__ import annotations

import math
import time
from pathlib import Path

import pytest

from marsupial.supervisor import StopTimeouts, Supervisor, python_target
from marsupial_sim.bridge_loop import BridgeLoop, parse_bridge_teams
from marsupial_sim.bridge_node import build_config

pytestmark = pytest.mark.ros

TEAMS = {"teams": [{"name": "team1", "start": [-4.0, 0.0, 0.0], "uav_start": [0.5, 0.0, 1.0]},
                   {"name": "team2", "start": [4.0, 0.0, 3.14159], "reel_mount": [0.0, 0.0, 0.5],
                    "tether_initial_length": 2.0}]}


#: team2/odom (1, 0, 1.2) in map: team2 starts at (4, 0) facing -x
TEAM2_UAV_GOAL = (3.0, 0.0, 1.2)


def test_team_list_parsed_and_named_errors() -> None:
    teams = parse_bridge_teams(TEAMS)
    assert [t.name for t in teams] == ["team1", "team2"]
    assert teams[1].reel_mount == (0.0, 0.0, 0.5) and teams[1].tether_initial_length == 2.0
    with pytest.raises(ValueError, match=r"teams\[1\].name: 'team1' is used"):
        parse_bridge_teams({"teams": [{"name": "team1"}, {"name": "team1", "start": [0, 0, 0]}]})
    with pytest.raises(ValueError, match=r"team 'b'.start: required"):
        parse_bridge_teams({"teams": [{"name": "a"}, {"name": "b"}]})
    with pytest.raises(ValueError, match=r"teams\[0\].name"):
        parse_bridge_teams({"teams": [{"name": "1x"}]})
    with pytest.raises(ValueError, match=r"team 'a'.uav_start"):
        parse_bridge_teams({"teams": [{"name": "a", "uav_start": [1, 2]}]})
    with pytest.raises(ValueError, match="unknown"):
        parse_bridge_teams({"teams": [{"name": "a", "colour": "red"}]})


def test_build_config_with_teams_keeps_each_teams_settings() -> None:
    cfg = build_config(lambda n, d: {"world": "cluttered"}.get(n, d), parse_bridge_teams(TEAMS))
    (t1, e1), (t2, e2) = cfg.team_configs()
    assert t1.name == "team1" and e1.uav.start_offset_reel_m == (0.5, 0.0, 1.0)
    assert e2.reel.mount_xyz_m == (0.0, 0.0, 0.5) and e2.tether.initial_length_m == 2.0
    assert t2.start == (4.0, 0.0, 3.14159)


def test_ugv_command_timeout_per_team() -> None:
    loop = BridgeLoop(sensor_every=2, shape_every=12, diag_every=60, cmd_timeout=0.5)
    loop.on_ugv_cmd(0.0, 0)
    loop.on_ugv_cmd(0.4, 1)
    assert loop.ugv_cmd_timed_out(0.6, 0) and not loop.ugv_cmd_timed_out(0.6, 1)
    assert not loop.ugv_cmd_timed_out(0.7, 0)   # once
    assert loop.ugv_cmd_timed_out(1.0, 1)
    assert loop.last_ugv_cmd == 0.0 and not loop.ugv_moving


@pytest.mark.slow
def test_bridge_publishes_every_team_under_its_name(ros_env: dict[str, str], tmp_path: Path) -> None:
    import rclpy
    import yaml
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import qos_profile_sensor_data
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState

    teams_file = tmp_path / "teams.yaml"
    teams_file.write_text(yaml.safe_dump(TEAMS))
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("bridge_teams_driver", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    got: dict[str, list] = {"clock": [], "diag": []}
    for team in ("team1", "team2"):
        for key, typ, topic in (("tether", JointState, "tether/state"), ("imu", Imu, "uav/imu"),
                                ("wheels", JointState, "ugv/wheel_states"),
                                ("ugv", PoseStamped, "sim/ground_truth/ugv"),
                                ("uav", PoseStamped, "sim/ground_truth/uav")):
            got[f"{team}/{key}"] = []
            node.create_subscription(typ, f"/{team}/{topic}", lambda m, k=f"{team}/{key}": got[k].append(m),
                                     qos_profile_sensor_data)
    node.create_subscription(Clock, "/clock", lambda m: got["clock"].append(m), 10)
    node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: got["diag"].extend(m.status), 10)
    cmd = node.create_publisher(PoseStamped, "/team2/uav/cmd", 10)
    try:
        with Supervisor(tmp_path, StopTimeouts(sigint=8, sigterm=3, sigkill=2)) as sup:
            bridge = sup.start("sim", python_target(
                "marsupial_sim.bridge_node:main", "--ros-args", "-p", "world:=cluttered", "-p", "speed:=2.0",
                "-p", f"teams_file:={teams_file}"), env=ros_env)
            end = time.monotonic() + 90.0
            names = set()
            while time.monotonic() < end:
                # team2's UAV: 1 m above its odom origin (its start pose (4, 0, yaw pi))
                msg = PoseStamped()
                msg.header.frame_id = "team2/odom"
                msg.pose.position.x, msg.pose.position.z = 1.0, 1.2
                cmd.publish(msg)
                executor.spin_once(timeout_sec=0.05)
                names = {st.name for st in got["diag"]}
                uav2 = got["team2/uav"][-1].pose.position if got["team2/uav"] else None
                there = uav2 is not None and math.dist((uav2.x, uav2.y, uav2.z), TEAM2_UAV_GOAL) < 0.25
                if all(len(got[k]) >= 5 for k in got if k.startswith("team")) and there and \
                        {"team1/sim_bridge: simulation", "team2/sim_bridge: simulation"} <= names and \
                        len(got["diag"]) >= 6:
                    break
                assert bridge.alive(), bridge.log_tail()
            for team in ("team1", "team2"):
                assert len(got[f"{team}/tether"]) >= 5, (team, bridge.log_tail())
                assert got[f"{team}/tether"][-1].header.frame_id == f"{team}/reel"
                assert got[f"{team}/imu"][-1].header.frame_id == f"{team}/uav"
                assert got[f"{team}/ugv"][-1].header.frame_id == "map"
            x1 = got["team1/ugv"][-1].pose.position.x
            x2 = got["team2/ugv"][-1].pose.position.x
            assert x1 == pytest.approx(-4.0, abs=0.3) and x2 == pytest.approx(4.0, abs=0.3)
            assert {"team1/sim_bridge: simulation", "team2/sim_bridge: simulation"} <= names
            # team2's set point in team2/odom (its start (4, 0, yaw pi)) reached team2's UAV only
            p2 = got["team2/uav"][-1].pose.position
            assert math.dist((p2.x, p2.y, p2.z), TEAM2_UAV_GOAL) < 0.25, (p2, bridge.log_tail())
            p1 = got["team1/uav"][-1].pose.position
            assert p1.x < -2.0, p1   # team1's UAV stays over its own carrier in room A
            st2 = [st for st in got["diag"] if st.name == "team2/sim_bridge: simulation"][-1]
            keys = {kv.key for kv in st2.values}
            assert "published./team2/tether/state" in keys and "published./team1/tether/state" not in keys
            assert "published./clock" in keys
            assert "sim_bridge: simulation" not in names   # no unnamed team
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
