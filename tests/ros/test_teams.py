"""Teams on one domain (#11) and ROS parameter conventions (#12), checked from outside over DDS.

- two localizer nodes in ``/team1`` and ``/team2`` (frame prefixes ``team1/``, ``team2/``) on one
  domain: each hears only its own team's tether and publishes under its namespace, with prefixed
  frames; nothing lands in the root namespace. The listener subscribes with the *default*
  (reliable) QoS profile, as a user's first subscriber does (REP-2003);
- the carrier started with a namespace and a prefix, checked from an outside rclpy client:
  topics under ``/team1``, frame ids ``team1/odom`` / ``team1/base_link``, its diagnostics named
  for the team;
- parameters from outside through the node's parameter services: descriptors with units and
  ranges, an integer accepted for a double at run time, a bad value and a read-only parameter
  refused with a reason;
- bad start-up values: one line and exit 2, never a traceback.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from marsupial.supervisor import StopTimeouts, Supervisor

pytestmark = pytest.mark.ros

LENGTHS = {"team1": 2.0, "team2": 5.0}   # each team's tether length [m]: tells the teams apart
ELEVATION, AZIMUTH = 0.6, 0.3


def _exe(name: str) -> str:
    exe = shutil.which(name, path=str(Path(sys.executable).parent))
    assert exe, f"console script {name} not installed"
    return exe


def localizer_cmd(team: str) -> list[str]:
    return [_exe("marsupial-tether-localizer"), "--ros-args", "-r", f"__ns:=/{team}",
            "-p", f"frame_prefix:={team}", "-p", "method:=straight", "-p", "diagnostics_period:=0.2",
            "-p", "health_warn_age:=0.5", "-p", "health_error_age:=1"]


class _Client:
    """An outside rclpy participant (its own context) with helpers to wait, bounded."""

    def __init__(self) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("outside_client", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_until(self, predicate, timeout: float, every=None, period: float = 0.05) -> bool:
        end = time.monotonic() + timeout
        last = -1.0
        while time.monotonic() < end:
            if predicate():
                return True
            if every is not None and time.monotonic() - last >= period:
                last = time.monotonic()
                every()
            self.executor.spin_once(timeout_sec=0.01)
        return predicate()

    def call(self, client, request, timeout: float = 10.0):
        assert client.wait_for_service(timeout_sec=timeout), f"service {client.srv_name} not available"
        future = client.call_async(request)
        assert self.spin_until(future.done, timeout), f"no answer from {client.srv_name}"
        return future.result()

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)


@pytest.fixture
def client(ros_env):
    c = _Client()
    try:
        yield c
    finally:
        c.close()


def _reading(node, length: float):
    from sensor_msgs.msg import JointState

    js = JointState()
    js.header.stamp = node.get_clock().now().to_msg()
    js.name = ["tether_length", "tether_elevation", "tether_azimuth"]
    js.position = [length, ELEVATION, AZIMUTH]
    return js


def test_two_localizers_in_two_namespaces_each_hear_only_their_team(ros_env, client, tmp_path: Path) -> None:
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import JointState

    node = client.node
    pubs = {t: node.create_publisher(JointState, f"/{t}/tether/state", qos_profile_sensor_data) for t in LENGTHS}
    poses: dict[str, list[tuple[float, str]]] = {t: [] for t in LENGTHS}
    root: list[int] = []
    statuses: dict[str, tuple[int, str, dict[str, str]]] = {}
    for t in LENGTHS:
        # the default profile (reliable, volatile, depth 10): what a user writes first
        node.create_subscription(PoseWithCovarianceStamped, f"/{t}/uav/pose_reel",
                                 lambda m, t=t: poses[t].append(
                                     (float(np.linalg.norm([m.pose.pose.position.x, m.pose.pose.position.y,
                                                            m.pose.pose.position.z])), m.header.frame_id)), 10)
    node.create_subscription(PoseWithCovarianceStamped, "/uav/pose_reel", lambda m: root.append(1), 10)
    from marsupial_ros.diagnostics import level_of
    node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: statuses.update(
        {st.name: (level_of(st), st.message, {kv.key: kv.value for kv in st.values}) for st in m.status}), 10)
    names = {t: f"{t}/tether_localizer: tether localizer" for t in LENGTHS}

    def publish() -> None:
        for t, length in LENGTHS.items():
            pubs[t].publish(_reading(node, length))

    with Supervisor(tmp_path, StopTimeouts(sigint=8, sigterm=3, sigkill=2)) as sup:
        procs = {t: sup.start(f"localizer_{t}", localizer_cmd(t), env=ros_env) for t in LENGTHS}
        ok = client.spin_until(lambda: all(len(poses[t]) >= 10 for t in LENGTHS), timeout=60, every=publish)
        assert ok, {t: p.log_tail() for t, p in procs.items()}
        # no odometry here: WARN for that input, nothing about the output
        healthy = lambda n: n in statuses and statuses[n][0] <= 1 and "uav/pose_reel" not in statuses[n][1]  # noqa: E731
        assert client.spin_until(lambda: all(healthy(n) for n in names.values()), timeout=10, every=publish), statuses
        for t, n in names.items():
            values = statuses[n][2]
            assert int(values["output.uav/pose_reel.published"]) >= 1 and float(values["output.uav/pose_reel.rate_hz"]) > 0
            assert values["frame_prefix"] == f"{t}/"
        # health from outputs: team2 stops getting readings, its localizer says so (ERROR), team1 stays OK
        team1_only = lambda: pubs["team1"].publish(_reading(node, LENGTHS["team1"]))  # noqa: E731
        assert client.spin_until(lambda: statuses[names["team2"]][0] == 2
                                 and "uav/pose_reel: no output" in statuses[names["team2"]][1],
                                 timeout=20, every=team1_only), statuses[names["team2"]]
        client.spin_until(lambda: False, timeout=0.5, every=team1_only)
        assert healthy(names["team1"]), statuses[names["team1"]]
    for t, length in LENGTHS.items():
        norms = np.array([n for n, _ in poses[t]])
        # straight: the UAV is the tether's length from the reel; never the other team's length
        np.testing.assert_allclose(norms, length, atol=1e-6)
        assert {f for _, f in poses[t]} == {f"{t}/reel"}
    assert not root, "a namespaced localizer published in the root namespace"


def test_carrier_with_namespace_and_prefix_seen_from_outside(ros_env, client, tmp_path: Path) -> None:
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Odometry
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data
    from sensor_msgs.msg import JointState

    node = client.node
    wheels = node.create_publisher(JointState, "/team1/ugv/wheel_states", qos_profile_sensor_data)
    odom: list[tuple[str, str]] = []
    mount: list[str] = []
    diag: dict[str, dict[str, str]] = {}
    node.create_subscription(Odometry, "/team1/ugv/odom",
                             lambda m: odom.append((m.header.frame_id, m.child_frame_id)), 10)  # default profile
    node.create_subscription(PoseStamped, "/team1/ugv/reel_mount", lambda m: mount.append(m.header.frame_id),
                             QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                                        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: diag.update(
        {st.name: {kv.key: kv.value for kv in st.values} for st in m.status}), 10)
    k = [0]

    def publish() -> None:
        k[0] += 1
        js = JointState()
        js.header.stamp = node.get_clock().now().to_msg()
        js.name = ["left_wheel", "right_wheel"]
        js.position = [0.01 * k[0], 0.012 * k[0]]
        wheels.publish(js)

    cmd = [_exe("marsupial-ugv-carrier"), "--ros-args", "-r", "__ns:=/team1", "-p", "frame_prefix:=team1/",
           "-p", "diagnostics_rate:=5"]
    with Supervisor(tmp_path, StopTimeouts(sigint=8, sigterm=3, sigkill=2)) as sup:
        proc = sup.start("carrier", cmd, env=ros_env)
        ok = client.spin_until(lambda: len(odom) >= 5 and mount and "team1/ugv_carrier: odometry" in diag,
                               timeout=60, every=publish)
        assert ok, (odom[-3:], mount, sorted(diag), proc.log_tail())
        names = {n for n, ns in node.get_node_names_and_namespaces() if ns == "/team1"}
        topics = {n for n, _ in node.get_topic_names_and_types()}
    assert set(odom) == {("team1/odom", "team1/base_link")}
    assert mount[-1] == "team1/base_link"
    assert "ugv_carrier" in names
    assert {"/team1/ugv/odom", "/team1/ugv/wheel_cmd", "/team1/ugv/reel_mount"} <= topics
    assert not {"/ugv/odom", "/ugv/wheel_cmd"} & topics
    odo = diag["team1/ugv_carrier: odometry"]
    assert int(odo["output.ugv/odom.published"]) >= 1 and "output.ugv/odom.rate_hz" in odo


def test_parameters_from_outside(ros_env, client, tmp_path: Path) -> None:
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import DescribeParameters, GetParameters, SetParameters

    node = client.node
    base = "/team1/tether_localizer"
    describe = node.create_client(DescribeParameters, f"{base}/describe_parameters")
    get = node.create_client(GetParameters, f"{base}/get_parameters")
    set_ = node.create_client(SetParameters, f"{base}/set_parameters")

    def param(name: str, **value) -> Parameter:
        return Parameter(name=name, value=ParameterValue(**value))

    def set_one(p: Parameter):
        return client.call(set_, SetParameters.Request(parameters=[p])).results[0]

    with Supervisor(tmp_path, StopTimeouts(sigint=8, sigterm=3, sigkill=2)) as sup:
        # an integer for a double at start-up too
        sup.start("localizer", localizer_cmd("team1") + ["-p", "uav_weight:=6"], env=ros_env)
        d = client.call(describe, DescribeParameters.Request(
            names=["uav_weight", "method", "reel_mount", "diagnostics_period", "frame_prefix"])).descriptors
        by = {x.name: x for x in d}
        assert "[N]" in by["uav_weight"].description and not by["uav_weight"].read_only
        r = by["uav_weight"].floating_point_range[0]
        assert r.from_value == 0.0 and r.to_value > 0
        assert "catenary" in by["method"].additional_constraints
        assert by["reel_mount"].read_only and by["frame_prefix"].read_only
        assert by["diagnostics_period"].floating_point_range[0].from_value > 0

        ok = set_one(param("uav_weight", type=ParameterType.PARAMETER_INTEGER, integer_value=7))
        assert ok.successful, ok.reason
        v = client.call(get, GetParameters.Request(names=["uav_weight"])).values[0]
        assert v.type == ParameterType.PARAMETER_DOUBLE and v.double_value == 7.0

        bad = set_one(param("method", type=ParameterType.PARAMETER_STRING, string_value="bogus"))
        assert not bad.successful and "method" in bad.reason and "catenary" in bad.reason
        zero = set_one(param("uav_weight", type=ParameterType.PARAMETER_DOUBLE, double_value=0.0))
        assert not zero.successful and "uav_weight" in zero.reason
        huge = set_one(param("noise_elevation", type=ParameterType.PARAMETER_DOUBLE, double_value=1e200))
        assert not huge.successful and "noise_elevation" in huge.reason
        ro = set_one(param("reel_mount", type=ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=[0.0, 0.0, 1.0]))
        assert not ro.successful and "read-only" in ro.reason
        good = set_one(param("method", type=ParameterType.PARAMETER_STRING, string_value="paper"))
        assert good.successful, good.reason
        v = client.call(get, GetParameters.Request(names=["uav_weight", "method"])).values
        assert v[0].double_value == 7.0 and v[1].string_value == "paper"


@pytest.mark.parametrize("exe, arg, words", [
    ("marsupial-tether-localizer", "uav_weight:=0.0", ["uav_weight", "(0, 1000]"]),
    ("marsupial-tether-localizer", "gravity:=0.0", ["gravity"]),
    ("marsupial-tether-localizer", "tether_density:=0.0", ["tether_density"]),
    ("marsupial-tether-localizer", "noise_elevation:=1e200", ["noise_elevation"]),
    ("marsupial-tether-localizer", "diagnostics_period:=0.0", ["diagnostics_period"]),
    ("marsupial-tether-localizer", "method:=bogus", ["method", "bogus"]),
    ("marsupial-ugv-carrier", "wheel_radius:=0", ["wheel_radius"]),
    ("marsupial-planner", "planner:=NoSuchPlanner", ["planner", "NoSuchPlanner"]),
    ("marsupial-sim-bridge", "physics_rate:=0", ["physics_rate"]),
])
def test_bad_start_up_values_are_one_line_and_exit_2(ros_env, exe, arg, words) -> None:
    proc = subprocess.run([_exe(exe), "--ros-args", "-p", arg], env=ros_env, capture_output=True, text=True,
                          timeout=60)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 2, out
    assert "Traceback" not in out, out
    line = [ln for ln in out.splitlines() if words[0] in ln]
    assert line and all(w in line[0] for w in words), out


def test_sim_bridge_in_a_namespace_publishes_the_team_under_it(ros_env, client, tmp_path: Path) -> None:
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState

    node = client.node
    got: dict[str, set[str]] = {"tether": set(), "imu": set(), "gt": set()}
    clock: list[int] = []
    diag: dict[str, dict[str, str]] = {}
    # default (reliable) profiles throughout: REP-2003 publishers let them connect
    node.create_subscription(JointState, "/team1/tether/state", lambda m: got["tether"].add(m.header.frame_id), 10)
    node.create_subscription(Imu, "/team1/uav/imu", lambda m: got["imu"].add(m.header.frame_id), 10)
    node.create_subscription(PoseStamped, "/team1/sim/ground_truth/ugv", lambda m: got["gt"].add(m.header.frame_id),
                             10)
    node.create_subscription(Clock, "/clock", lambda m: clock.append(1), 10)
    node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: diag.update(
        {st.name: {kv.key: kv.value for kv in st.values} for st in m.status}), 10)
    cmd = [_exe("marsupial-sim-bridge"), "--ros-args", "-r", "__ns:=/team1", "-p", "frame_prefix:=team1",
           "-p", "speed:=2.0", "-p", "ugv_input:=cmd_vel"]
    with Supervisor(tmp_path, StopTimeouts(sigint=8, sigterm=3, sigkill=2)) as sup:
        proc = sup.start("sim", cmd, env=ros_env)
        ok = client.spin_until(lambda: all(got.values()) and clock and "team1/sim_bridge: simulation" in diag,
                               timeout=90)
        assert ok, (got, len(clock), sorted(diag), proc.log_tail())
    assert got == {"tether": {"team1/reel"}, "imu": {"team1/uav"}, "gt": {"map"}}
    values = diag["team1/sim_bridge: simulation"]
    assert int(values["published./team1/tether/state"]) > 0 and int(values["published./clock"]) > 0
    assert "output.tether/state.rate_hz" in values
