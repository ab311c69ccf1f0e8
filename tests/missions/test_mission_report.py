"""Mission report from a small synthetic recording (rosbag2/MCAP written with rosbags)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from missions_standin import StandInSim

import rosbags  # noqa: F401  (a dependency: must import)
from marsupial import recording


def _msgs():
    ts = recording.typestore()
    T = ts.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    Point, Quat = T["geometry_msgs/msg/Point"], T["geometry_msgs/msg/Quaternion"]
    Pose = T["geometry_msgs/msg/Pose"]

    def header(t, frame):
        sec, ns = divmod(int(round(t * 1e9)), 1_000_000_000)
        return Header(stamp=Time(sec=sec, nanosec=ns), frame_id=frame)

    def pose(p, q=(0.0, 0.0, 0.0, 1.0)):
        return Pose(position=Point(x=float(p[0]), y=float(p[1]), z=float(p[2])),
                    orientation=Quat(x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3])))

    return ts, T, header, pose


def write_small_mission(folder, seconds=6.0, rate=20.0, with_summary=True):
    """A UGV driving 0.6 m along x while the UAV hovers 1.2 m ahead and 1 m above the reel."""
    ts, T, header, pose = _msgs()
    folder.mkdir(parents=True, exist_ok=True)
    w = recording.BagWriter(recording.bag_path(folder), flush_period=0)
    topics = {"/tether/state": "sensor_msgs/msg/JointState", "/uav/imu": "sensor_msgs/msg/Imu",
              "/sim/ground_truth/uav": "geometry_msgs/msg/PoseStamped",
              "/sim/ground_truth/ugv": "geometry_msgs/msg/PoseStamped",
              "/ugv/odom": "nav_msgs/msg/Odometry", "/uav/pose": "geometry_msgs/msg/PoseWithCovarianceStamped",
              "/tether/length_cmd": "std_msgs/msg/Float64"}
    for name, typ in topics.items():
        assert w.add_topic(name, typ)
    sim = StandInSim(tension=0.8, seed=1, noise=0.5)
    ugv0 = np.array([-1.0, 0.0, 0.0])
    cov = np.zeros(36)
    for k in range(int(seconds * rate)):
        t = 1.0 + k / rate
        ugv = ugv0 + np.array([min(0.6, 0.1 * k / rate), 0.0, 0.0])
        reel = ugv + np.array([0.0, 0.0, 0.45])
        attach = reel + np.array([1.2, 0.2, 1.0])
        sim._reel_p, sim._uav, sim._t = reel, attach.copy(), t
        r = sim.reading()
        ns = int(round(t * 1e9))

        def put(topic, msg):
            w.write(topic, ns, bytes(ts.serialize_cdr(msg, topics[topic])))

        put("/tether/state", T["sensor_msgs/msg/JointState"](
            header=header(t, "reel"), name=["tether_length", "tether_elevation", "tether_azimuth"],
            position=np.array([r.length, r.elevation, r.azimuth]), velocity=np.zeros(0),
            effort=np.array([r.tension])))
        Vec = T["geometry_msgs/msg/Vector3"]
        put("/uav/imu", T["sensor_msgs/msg/Imu"](
            header=header(t, "uav"), orientation=pose([0, 0, 0], r.quat_xyzw).orientation,
            orientation_covariance=np.zeros(9), angular_velocity=Vec(x=0.0, y=0.0, z=0.0),
            angular_velocity_covariance=np.zeros(9), linear_acceleration=Vec(x=0.0, y=0.0, z=0.0),
            linear_acceleration_covariance=np.zeros(9)))
        com = attach + np.array([0.0, 0.0, 0.05])        # attachment 5 cm under the centre of mass
        put("/sim/ground_truth/uav", T["geometry_msgs/msg/PoseStamped"](header=header(t, "map"), pose=pose(com)))
        put("/sim/ground_truth/ugv", T["geometry_msgs/msg/PoseStamped"](header=header(t, "map"), pose=pose(ugv)))
        odom_p = ugv - ugv0 + np.array([0.02 * k / rate, 0.0, 0.0])   # drifting odometry
        tw = T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](linear=Vec(x=0.1, y=0.0, z=0.0), angular=Vec(x=0.0, y=0.0, z=0.0)),
            covariance=cov)
        put("/ugv/odom", T["nav_msgs/msg/Odometry"](
            header=header(t, "odom"), child_frame_id="base_link",
            pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose(odom_p), covariance=cov), twist=tw))
        est = attach - ugv0 + np.array([0.0, 0.0, 0.03])
        put("/uav/pose", T["geometry_msgs/msg/PoseWithCovarianceStamped"](
            header=header(t, "odom"), pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose(est), covariance=cov)))
        if k % 20 == 0:
            put("/tether/length_cmd", T["std_msgs/msg/Float64"](data=float(r.length + 0.05)))
    w.close()
    if with_summary:
        # the launcher's layout: summary.json plus the mission file that ran
        (folder / "summary.json").write_text(json.dumps(
            {"mission": "tiny", "status": "ok", "localizer_method": "catenary",
             "durations": {"mission_s": seconds},
             "localization": {"offline": {"catenary": {"n": 120, "mean": 0.004, "median": 0.004,
                                                        "p95": 0.01, "max": 0.013}},
                              "in_loop": {"method": "catenary", "pose_odom": {"n": 120, "mean": 0.03}}}}))
        (folder / "mission.yaml").write_text("name: tiny\nworld: studio\nduration: 6.0\n"
                                            "reel_mount: {xyz: [0.0, 0.0, 0.45]}\n")
    return folder


def test_report_from_small_recording(tmp_path):
    from marsupial.mission_report import write_report
    from marsupial.mission_report.data import load_mission
    from marsupial.mission_report.report import Analysis

    folder = write_small_mission(tmp_path / "mission")
    data = load_mission(folder)
    assert len(data.tether) == 120 and len(data.gt_uav) == 120 and data.world == "studio"
    an = Analysis(data)
    stats = an.stats()
    online = [k for k in stats if k.startswith("online")]
    assert online and "catenary" in online[0]
    # the online estimate was built 3 cm high
    assert stats[online[0]]["mean_m"] == pytest.approx(0.03, abs=0.012)
    assert stats["catenary"]["mean_m"] < 0.05                   # fed the reel tension: accurate
    assert stats["straight"]["mean_m"] > 2 * stats["catenary"]["mean_m"]   # the sagging tether

    md = write_report(folder)
    assert md.name == "report.md"
    text = md.read_text()
    assert "Mission report: tiny" in text and "At a glance" in text
    assert "| offline catenary | 120 |" in text and "in loop catenary pose_odom" in text
    for png in ("report_map.png", "report_localization_error.png", "report_tether.png"):
        assert (folder / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert png in text
    page = (folder / "report.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and page.count("data:image/png;base64,") == 3
    assert page.rstrip().endswith("</html>")
    json.loads((folder / "report_stats.json").read_text())


def test_report_of_a_broken_folder_lists_the_problems(tmp_path):
    from marsupial.mission_report import write_report

    folder = tmp_path / "empty"
    folder.mkdir()
    (folder / "summary.json").write_text("{not json")
    text = write_report(folder).read_text()
    assert "summary.json unreadable" in text and "no recording" in text
    assert (folder / "report.html").exists()


@pytest.mark.ros
@pytest.mark.slow
def test_report_of_a_real_short_mission(tmp_path, ros_env):
    """The launcher's own output folder (short_hover over real DDS) gets a complete report."""
    import subprocess
    import sys

    import marsupial.launcher  # noqa: F401  (a dependency: must import)
    out = tmp_path / "short"
    proc = subprocess.run([sys.executable, "-m", "marsupial.cli", "mission", "run", "short_hover", "--out", str(out),
                           # real time: "as fast as possible" starves the nodes on a loaded machine, and the
                           # verdict then says degraded (too few poses), which is true but not this test's subject
                           "--speed", "1", "--no-progress", "--domain-id", ros_env["ROS_DOMAIN_ID"]],
                          env=ros_env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    from marsupial.mission_report import write_report
    from marsupial.mission_report.report import Analysis, load_mission

    md = write_report(out)
    text = md.read_text()
    assert "Mission report: short_hover" in text and "Problems" not in text
    stats = Analysis(load_mission(out)).stats()
    assert {"straight", "paper", "catenary"} <= set(stats)
    assert any(k.startswith("online (catenary") for k in stats)
    for name in ("straight", "catenary"):
        assert stats[name]["n"] > 50 and math.isfinite(stats[name]["mean_m"])
    page = (out / "report.html").read_text()
    assert page.count("data:image/png;base64,") == 3
