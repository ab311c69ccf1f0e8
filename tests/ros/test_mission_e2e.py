"""End to end over real DDS: ``marsupial mission run`` with every node in its own process.

- a short mission (UGV driving, UAV hovering tethered): ``/uav/pose`` tracks ground truth within
  the error the localizer achieves offline on the same recorded sensor stream, and the recording
  reads back with the library that wrote it (rosbags) and with mcap-ros2-support;
- killing the sim (or the recorder) mid-mission: the launcher stops everything, exits non-zero,
  leaves no process behind, and what was recorded up to then stays readable;
- Ctrl-C and SIGTERM: every node stopped with SIGINT, the bag closed;
- a broken mission file is refused before anything starts.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from marsupial.recording import read_messages, topic_counts

pytestmark = pytest.mark.ros

MARSUPIAL = [sys.executable, "-m", "marsupial.cli"]


def _cli(ros_env: dict[str, str], *args: str) -> list[str]:
    return [*MARSUPIAL, "mission", "run", *args, "--domain-id", ros_env["ROS_DOMAIN_ID"], "--no-progress"]


def _descendants(pid: int) -> list[int]:
    """All live descendants of ``pid`` (via /proc), for the no-orphan checks."""
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            ppid = int(stat.rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue
        children.setdefault(ppid, []).append(int(entry.name))
    out, todo = [], [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            out.append(c)
            todo.append(c)
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


@pytest.mark.slow
def test_short_mission_end_to_end(ros_env: dict[str, str], tmp_path: Path) -> None:
    out = tmp_path / "run"
    proc = subprocess.run(_cli(ros_env, "short_hover", "--out", str(out), "--speed", "1", "--json"),
                          env=ros_env, capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok"
    assert all(p["returncode"] == 0 for p in summary["processes"].values()), summary["processes"]

    loc = summary["localization"]
    method = summary["localizer_method"]
    offline = loc["offline"][method]
    in_loop = loc["in_loop"]
    assert set(loc["offline"]) == {"straight", "paper", "catenary"}
    # the node published a pose for (nearly) every reading it saw, in both frames
    readings = in_loop["readings_recorded"]
    assert readings > 100
    assert in_loop["pose_reel"]["n"] >= 0.9 * readings
    assert in_loop["pose_odom"]["n"] >= 0.9 * readings
    # in the reel frame the node computes exactly what the offline run computes
    assert in_loop["pose_reel"]["median"] == pytest.approx(offline["median"], rel=0.05, abs=0.005)
    # in odom, the only extra error is the carrier's odometry drift
    drift = summary["odometry"]["position_error"]["max"]
    assert in_loop["pose_odom"]["median"] <= offline["median"] + drift + 0.02
    assert in_loop["pose_odom"]["p95"] <= offline["p95"] + drift + 0.05

    # the recording: rosbag2 + MCAP, every topic, /tf tree included; reads back with rosbags
    bag = out / "bag"
    meta = (bag / "metadata.yaml").read_text()
    assert "storage_identifier: mcap" in meta
    counts = topic_counts(bag)
    for topic in ("/clock", "/tether/state", "/uav/imu", "/ugv/wheel_states", "/ugv/odom", "/ugv/cmd_vel",
                  "/ugv/wheel_cmd", "/uav/cmd", "/uav/pose", "/uav/pose_reel", "/sim/ground_truth/ugv",
                  "/sim/ground_truth/reel", "/sim/ground_truth/uav", "/diagnostics", "/tf", "/tf_static"):
        assert counts.get(topic, 0) > 0, (topic, counts)
    edges = set()
    for _, _, _, msg in read_messages(bag, ["/tf", "/tf_static"]):
        edges |= {(tr.header.frame_id, tr.child_frame_id) for tr in msg.transforms}
    assert {("map", "odom"), ("odom", "base_link"), ("base_link", "reel"), ("reel", "uav")} <= edges
    # and with the other library in the venv
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    with (bag / "bag.mcap").open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        n_pose = sum(1 for _ in reader.iter_decoded_messages(topics=["/uav/pose"]))
    assert n_pose == counts["/uav/pose"]
    # bridge-side drop accounting is present
    assert summary["drops"]["/tether/state"]["published"] >= counts["/tether/state"]


@pytest.mark.slow
@pytest.mark.parametrize("victim", ["marsupial_sim.bridge_node", "marsupial.recorder_node"])
def test_killing_a_process_stops_everything(ros_env: dict[str, str], tmp_path: Path, victim: str) -> None:
    """SIGKILL the sim (or the recorder itself) mid-mission: everything stops, exit non-zero, and
    the recording up to then reads back (for a killed recorder: rebuilt from its flushed chunks)."""
    out = tmp_path / "run"
    launcher = subprocess.Popen(_cli(ros_env, "short_hover", "--out", str(out), "--speed", "1"),
                                env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        mcap = out / "bag" / "bag.mcap"
        deadline = time.monotonic() + 120
        sim_pid = None
        # bounded wait: the sim runs and data reaches the disk (chunks are flushed every second)
        while time.monotonic() < deadline and launcher.poll() is None:
            if sim_pid is None:
                sim_pid = next((p for p in _descendants(launcher.pid) if victim in _cmdline(p)), None)
            if sim_pid is not None and mcap.exists() and mcap.stat().st_size > 150_000:
                break
            time.sleep(0.1)
        assert sim_pid is not None and launcher.poll() is None, "mission never got going"
        family = _descendants(launcher.pid)
        assert len([p for p in family if "marsupial.child" in _cmdline(p)]) == 5
        os.kill(sim_pid, signal.SIGKILL)
        _, stderr = launcher.communicate(timeout=90)
    finally:
        if launcher.poll() is None:
            launcher.kill()
            launcher.communicate()
    assert launcher.returncode not in (0, None), stderr[-2000:]
    assert all(not _alive(p) for p in family), [(p, _cmdline(p)) for p in family if _alive(p)]
    summary = json.loads((out / "summary.json").read_text())
    name = "sim" if "bridge" in victim else "recorder"
    assert summary["status"] == "failed" and f"{name} exited with code -9" in summary["reason"]
    bag = out / "bag"
    if name == "recorder":
        # it never got to close the bag: the recovered recording took the bag's place
        assert not (Path(summary["bag_truncated"]) / "metadata.yaml").exists()
        assert Path(summary["bag_recovered_from_truncated_file"]) == bag
        # ... so the report counts the recovered messages (it said "0.0 s recorded")
        from marsupial.mission_report.data import load_mission

        assert load_mission(out).bag == bag and "0.0 s recorded" not in (out / "report.md").read_text()
    counts = topic_counts(bag)
    assert counts["/tether/state"] > 10 and counts["/uav/pose"] > 0
    assert sum(1 for _ in read_messages(bag, ["/tether/state"])) == counts["/tether/state"]
    assert summary["localization"]["offline"]["catenary"]["n"] > 0


def test_broken_mission_is_refused_before_anything_starts(ros_env: dict[str, str], tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nworld: studio\nduration: 5\nuav:\n  targets:\n"
                   "    - {t: 0, position: [0.5, 0.0, oops]}\n")
    out = tmp_path / "run"
    proc = subprocess.run(_cli(ros_env, str(bad), "--out", str(out)), env=ros_env, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 2
    assert "uav.targets[0].position[2]" in proc.stderr
    assert not out.exists()


@pytest.mark.slow
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_ctrl_c_stops_everything_cleanly(ros_env: dict[str, str], tmp_path: Path, sig, code) -> None:
    """Ctrl-C (SIGINT to the launcher) or SIGTERM: every node stopped, bag closed and readable."""
    out = tmp_path / "run"
    launcher = subprocess.Popen(_cli(ros_env, "short_hover", "--out", str(out), "--speed", "1"),
                                env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        mcap = out / "bag" / "bag.mcap"
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and launcher.poll() is None:
            if mcap.exists() and mcap.stat().st_size > 150_000:
                break
            time.sleep(0.1)
        assert launcher.poll() is None, "mission ended before the signal"
        family = _descendants(launcher.pid)
        assert len([p for p in family if "marsupial.child" in _cmdline(p)]) == 5
        launcher.send_signal(sig)
        _, stderr = launcher.communicate(timeout=90)
    finally:
        if launcher.poll() is None:
            launcher.kill()
            launcher.communicate()
    assert launcher.returncode == code, stderr[-2000:]
    assert all(not _alive(p) for p in family)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    # every node stopped on the first signal (SIGINT): a clean stop, not a kill
    assert all(p["stop_signal"] in ("SIGINT", None) for p in summary["processes"].values()), summary["processes"]
    assert (out / "bag" / "metadata.yaml").exists()
    assert topic_counts(out / "bag")["/tether/state"] > 10
