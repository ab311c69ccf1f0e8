"""A fault test per watchdog, over real DDS (issue #13): a reading stamped 100 s ahead never stalls
the localizer node; a stopped (SIGSTOP) node and a NaN stream are named by the watchdog; in a whole
mission run a stopped localizer fails the run naming it, a second Ctrl-C during the shutdown still
leaves summary.json and the report, and robots blown out of the world are not ``ok``."""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from marsupial.supervisor import StopTimeouts, Supervisor, Watchdog, WatchRule
from tether_localizer.synthetic import readings_from_geometry

pytestmark = pytest.mark.ros

R = readings_from_geometry([0.6], [1.2], [0.4], [0.5])


def _localizer_cmd() -> list[str]:
    exe = shutil.which("marsupial-tether-localizer", path=str(Path(sys.executable).parent))
    assert exe, "console script marsupial-tether-localizer not installed"
    return [exe, "--ros-args", "-p", "method:=catenary", "-p", "imu_reference:=reel",
            "-p", "max_skew:=0.02", "-p", "diagnostics_period:=0.5"]


class _Stack:
    """Scripted tether + IMU publisher and pose listener (this process's own participant), feeding a
    :class:`Watchdog` with what it publishes and what comes back."""

    def __init__(self, watchdog: Watchdog) -> None:
        import rclpy
        from geometry_msgs.msg import PoseWithCovarianceStamped
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import qos_profile_sensor_data
        from sensor_msgs.msg import Imu, JointState

        self.rclpy, self.JointState, self.Imu = rclpy, JointState, Imu
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("fault_stack", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.pub_tether = self.node.create_publisher(JointState, "/tether/state", qos_profile_sensor_data)
        self.pub_imu = self.node.create_publisher(Imu, "/uav/imu", qos_profile_sensor_data)
        self.poses: list[float] = []      # wall time of each pose received
        self.watchdog = watchdog
        self.node.create_subscription(PoseWithCovarianceStamped, "/uav/pose_reel", self._pose,
                                      qos_profile_sensor_data)
        self.last = 0.0

    def _pose(self, _msg) -> None:
        now = time.monotonic()
        self.poses.append(now)
        self.watchdog.saw("/uav/pose_reel", now, now)

    def publish(self, length: float = float(R.length[0]), ahead_s: float = 0.0) -> None:
        from rclpy.time import Time

        t = self.node.get_clock().now()
        stamp = Time(nanoseconds=t.nanoseconds + int(ahead_s * 1e9)).to_msg()
        js = self.JointState()
        js.header.stamp = stamp
        js.name = ["tether_length", "tether_elevation", "tether_azimuth"]
        js.position = [length, float(R.elevation[0]), float(R.azimuth[0])]
        js.effort = [float(R.tension[0])]
        m = self.Imu()
        m.header.stamp = stamp
        m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w = map(float, R.quat[0])
        self.pub_imu.publish(m)
        self.pub_tether.publish(js)
        now = time.monotonic()
        self.watchdog.saw("/tether/state", now, now)

    def run(self, seconds: float, until=None, **publish) -> bool:
        """Publish at 20 Hz while spinning, for at most ``seconds`` (or until ``until()``)."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if until is not None and until():
                return True
            if time.monotonic() - self.last >= 0.05:
                self.last = time.monotonic()
                self.publish(**publish)
            self.executor.spin_once(timeout_sec=0.01)
        return until() if until is not None else True

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)


@pytest.fixture
def stack(ros_env):
    wd = Watchdog([WatchRule("localizer", "/uav/pose_reel", "/tether/state", stall_wall=2.0, stall_sim=None,
                             what="poses (/uav/pose_reel)")])
    s = _Stack(wd)
    try:
        yield s
    finally:
        s.close()


def _poses_flowing(stack: _Stack, n: int = 10, timeout: float = 60.0) -> None:
    start = len(stack.poses)
    assert stack.run(timeout, until=lambda: len(stack.poses) - start >= n), "no poses from the localizer"


def test_a_reading_stamped_100_s_ahead_never_stalls_the_node(ros_env, stack, tmp_path: Path) -> None:
    with Supervisor(tmp_path, StopTimeouts(sigint=8, sigterm=3, sigkill=2)) as sup:
        child = sup.start("localizer", _localizer_cmd(), env=ros_env)
        _poses_flowing(stack)
        stack.publish(ahead_s=100.0)          # the case: stalled the node for 16.7 s
        t0 = time.monotonic()
        n0 = len(stack.poses)
        stack.run(2.0)
        gaps = np.diff([t0] + [t for t in stack.poses if t >= t0])
        assert len(stack.poses) - n0 >= 15, child.log_tail()      # ~40 readings in 2 s at 20 Hz
        assert gaps.max() < 1.0, gaps.max()
        assert sup.stop()["localizer"] == 0, child.log_tail()


def test_a_stopped_localizer_is_named_by_the_watchdog(ros_env, stack, tmp_path: Path) -> None:
    with Supervisor(tmp_path, StopTimeouts(sigint=8, sigterm=3, sigkill=2)) as sup:
        child = sup.start("localizer", _localizer_cmd(), env=ros_env)
        _poses_flowing(stack)
        now = time.monotonic()
        stack.watchdog.start(now, now)
        assert stack.watchdog.stalled(now, now) == []
        os.kill(child.pid, signal.SIGSTOP)
        try:
            fired = stack.run(20.0, until=lambda: bool(stack.watchdog.stalled(time.monotonic(), time.monotonic())))
            assert fired, "the watchdog never noticed the stopped localizer"
            (node, reason), = stack.watchdog.stalled(time.monotonic(), time.monotonic())
            assert node == "localizer" and "stopped producing poses (/uav/pose_reel)" in reason
            assert "while /tether/state arrives" in reason
            assert child.state() == "stopped"
        finally:
            codes = sup.stop()   # the supervisor continues a stopped group so SIGINT stops it cleanly
        assert codes["localizer"] == 0 and child.stop_signal == "SIGINT", child.log_tail()


def test_a_nan_stream_is_named_by_the_watchdog(ros_env, stack, tmp_path: Path) -> None:
    with Supervisor(tmp_path, StopTimeouts(sigint=8, sigterm=3, sigkill=2)) as sup:
        child = sup.start("localizer", _localizer_cmd(), env=ros_env)
        _poses_flowing(stack)
        now = time.monotonic()
        stack.watchdog.start(now, now)
        fired = stack.run(20.0, until=lambda: bool(stack.watchdog.stalled(time.monotonic(), time.monotonic())),
                          length=math.nan)
        assert fired, "three seconds of NaN readings and no pose went unnoticed"
        (node, reason), = stack.watchdog.stalled(time.monotonic(), time.monotonic())
        assert node == "localizer" and "nothing for" in reason
        assert child.alive() and child.state() != "stopped"
        # good readings again: poses again, the watchdog is quiet
        _poses_flowing(stack, n=5)
        assert stack.watchdog.stalled(time.monotonic(), time.monotonic()) == []
        assert sup.stop()["localizer"] == 0


# ----------------------------------------------------------------------------- whole missions

def _cli(ros_env, *args: str) -> list[str]:
    return [sys.executable, "-m", "marsupial.cli", "mission", "run", *args, "--domain-id", ros_env["ROS_DOMAIN_ID"],
            "--no-progress"]


def _descendants(pid: int) -> list[int]:
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                continue
            children.setdefault(ppid, []).append(int(entry.name))
    out, todo = [], [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            out.append(c)
            todo.append(c)
    return out


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


def _wait_running(launcher, out: Path, timeout: float = 150.0) -> None:
    mcap = out / "bag" / "bag.mcap"
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and launcher.poll() is None:
        if mcap.exists() and mcap.stat().st_size > 150_000:
            return
        time.sleep(0.1)
    raise AssertionError("mission never got going")


@pytest.mark.slow
def test_a_stopped_localizer_fails_the_mission_naming_it(ros_env, tmp_path: Path) -> None:
    out = tmp_path / "run"
    launcher = subprocess.Popen(_cli(ros_env, "short_hover", "--out", str(out), "--speed", "1"), env=ros_env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_running(launcher, out)
        victim = next(p for p in _descendants(launcher.pid) if "tether_localizer.node:main" in _cmdline(p))
        family = _descendants(launcher.pid)
        os.kill(victim, signal.SIGSTOP)
        _, stderr = launcher.communicate(timeout=120)
    finally:
        if launcher.poll() is None:
            launcher.kill()
            launcher.communicate()
    assert launcher.returncode == 1, stderr[-2000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed"
    assert "watchdog: localizer stopped producing poses (/uav/pose_reel)" in summary["reason"], summary["reason"]
    assert "SIGSTOP" in summary["reason"]
    assert summary["failed_process"]["name"] == "localizer"
    assert all(not Path(f"/proc/{p}").exists() or "Z" in Path(f"/proc/{p}/stat").read_text().split()[2]
               for p in family)


@pytest.mark.slow
def test_a_second_ctrl_c_during_shutdown_still_writes_summary_and_report(ros_env, tmp_path: Path) -> None:
    out = tmp_path / "run"
    launcher = subprocess.Popen(_cli(ros_env, "short_hover", "--out", str(out), "--speed", "1"), env=ros_env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_running(launcher, out)
        launcher.send_signal(signal.SIGINT)
        for _ in range(5):             # an impatient user
            time.sleep(0.4)
            if launcher.poll() is not None:
                break
            launcher.send_signal(signal.SIGINT)
        _, stderr = launcher.communicate(timeout=120)
    finally:
        if launcher.poll() is None:
            launcher.kill()
            launcher.communicate()
    assert launcher.returncode == 130, stderr[-2000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    assert summary.get("signals_during_shutdown"), summary.keys()
    assert (out / "report.md").exists() and (out / "bag" / "metadata.yaml").exists()
    assert "finishing the shutdown" in stderr


@pytest.mark.slow
def test_robots_blown_out_of_the_world_are_not_ok(ros_env, tmp_path: Path) -> None:
    """The issue's 1e6 m/s wind is refused now; the strongest allowed wind still blows the UAV out
    of the 2.5 m studio, and the verdict says so."""
    from marsupial.mission import read_mission_text

    data = yaml.safe_load(read_mission_text("short_hover"))
    data["wind"] = {"mean": [30.0, 0.0, 0.0]}
    path = tmp_path / "windy.yaml"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "run"
    proc = subprocess.run(_cli(ros_env, str(path), "--out", str(out), "--speed", "0"), env=ros_env,
                          capture_output=True, text=True, timeout=400)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed" and proc.returncode == 1, (summary["reason"], proc.stderr[-1500:])
    assert "the UAV left world 'studio'" in summary["reason"]
    failed = [c for c in summary["verdict"]["checks"] if not c["passed"]]
    assert any(c["name"] == "uav_outside_world_m" and c["value"] > 0.25 for c in failed)
