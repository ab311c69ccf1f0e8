"""A ROS 2 team's workspace: colcon from PyPI builds and tests a copy of this repository.

What a user does, end to end: a scratch venv gets ``colcon-common-extensions`` from PyPI; the
heavy dependencies (rclpy, numpy, pybullet, ompl ...) are the project venv's, made visible through
a plain ``.pth`` path line (which does not run the project venv's own ``.pth`` files, so *our*
packages come only from the colcon install, never from the editable installs of ``make venv``).
The copy sits at ``ws/src/marsupial``; ``colcon build --symlink-install`` must put every package in
``install/`` with its node scripts under ``lib/<package>/``; a node started from the sourced
install must join the ROS graph; ``colcon test`` must pass on the packages' own tests.

Set ``MARSUPIAL_COLCON_TEST_ALL=1`` to run ``colcon test`` on every package (about 1-2 min more).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[2]
#: the colcon versions this was checked with (any recent colcon works the same)
COLCON = ("colcon-common-extensions==0.3.0", "colcon-core==0.21.3", "colcon-ros==0.5.0",
          "colcon-python-setup-py==0.2.9")
PACKAGES = ("marsupial", "marsupial_core", "marsupial_ros", "marsupial_sim", "tether_localizer",
            "tether_planner", "ugv_carrier")
#: package -> console scripts colcon must place in lib/<package>/ (where `ros2 run` looks)
NODE_SCRIPTS = {"tether_localizer": "marsupial-tether-localizer", "ugv_carrier": "marsupial-ugv-carrier",
                "tether_planner": "marsupial-planner", "marsupial_sim": "marsupial-sim-bridge",
                "marsupial": "marsupial-navigation"}
#: packages whose tests the default run executes (quick; their dependencies are below them)
QUICK_TEST_PACKAGES = ("marsupial_core", "marsupial_ros")


def _run(cmd: list[str], *, cwd: Path, env: dict[str, str], timeout: float) -> subprocess.CompletedProcess:
    out = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert out.returncode == 0, f"{' '.join(cmd)} -> {out.returncode}\n{out.stdout[-4000:]}\n{out.stderr[-4000:]}"
    return out


def _copy_repo(dst: Path) -> None:
    """The repository's tracked and untracked-not-ignored files (what a clone would hold)."""
    try:
        files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=REPO,
                               capture_output=True, check=True).stdout.decode().split("\0")
    except (OSError, subprocess.CalledProcessError):
        shutil.copytree(REPO, dst, ignore=shutil.ignore_patterns(".venv", ".git", "build", "install", "log",
                                                                 "__pycache__", "*.egg-info"))
        return
    for rel in filter(None, files):
        src = REPO / rel
        if src.is_file():
            (dst / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst / rel)


@pytest.fixture(scope="module")
def colcon_venv(tmp_path_factory) -> Path:
    """A scratch venv with colcon from PyPI that sees the project venv's third-party packages."""
    venv = tmp_path_factory.mktemp("colcon") / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=120)
    py = venv / "bin" / "python"
    _run([str(py), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", *COLCON],
         cwd=venv, env=dict(os.environ), timeout=600)
    site = Path(subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                               capture_output=True, text=True, check=True).stdout.strip())
    ours = {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}
    (site / "marsupial_project_venv.pth").write_text("\n".join(sorted(ours)) + "\n")
    return venv


def _workspace_env(base: dict[str, str], venv: Path) -> dict[str, str]:
    env = dict(base)
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    # our packages must come from the workspace, not from this process's editable installs
    env.pop("PYTHONPATH", None)
    env.pop("AMENT_PREFIX_PATH", None)
    return env


def _sourced(ws: Path, command: str) -> list[str]:
    return ["bash", "-c", f"source {ws / 'install' / 'setup.bash'} && {command}"]


@pytest.mark.ros
def test_colcon_build_symlink_install_test_and_a_node_from_the_install(colcon_venv, ros_env, tmp_path) -> None:
    ws = tmp_path / "ws"
    _copy_repo(ws / "src" / "marsupial")
    env = _workspace_env(ros_env, colcon_venv)
    colcon = str(colcon_venv / "bin" / "colcon")

    listed = _run([colcon, "list", "--names-only"], cwd=ws, env=env, timeout=120).stdout.split()
    assert sorted(listed) == sorted(PACKAGES)

    _run([colcon, "build", "--symlink-install"], cwd=ws, env=env, timeout=600)
    for pkg in PACKAGES:
        assert (ws / "install" / pkg / "share" / pkg / "package.xml").exists(), pkg
        assert (ws / "install" / pkg / "share" / "ament_index" / "resource_index" / "packages" / pkg).exists(), pkg
    for pkg, script in NODE_SCRIPTS.items():
        exe = ws / "install" / pkg / "lib" / pkg / script
        assert exe.is_file() and os.access(exe, os.X_OK), f"{script} not in lib/{pkg}/"
    assert not (ws / "install" / "tether_localizer" / "bin").exists(), "node scripts belong in lib/<package>/"

    # the sourced install provides our packages, from the workspace (symlinked sources)
    where = _run(_sourced(ws, "python -c 'import marsupial, tether_localizer, marsupial_sim; "
                              "print(marsupial.__file__); print(tether_localizer.__file__); "
                              "print(marsupial_sim.__file__)'"), cwd=ws, env=env, timeout=120)
    for line in where.stdout.split():
        assert Path(line).resolve().is_relative_to(ws), line
    assert "AMENT_PREFIX_PATH" in _run(_sourced(ws, "env"), cwd=ws, env=env, timeout=60).stdout

    # a node from the install joins the graph (as `ros2 run ugv_carrier marsupial-ugv-carrier` would)
    import rclpy

    proc = subprocess.Popen(_sourced(ws, f"exec {ws}/install/ugv_carrier/lib/ugv_carrier/marsupial-ugv-carrier "
                                      "--ros-args -r __node:=ws_carrier"),
                            cwd=ws, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            start_new_session=True)
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        from rclpy.executors import SingleThreadedExecutor

        node = rclpy.create_node("colcon_probe", context=context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        deadline, seen = time.monotonic() + 60.0, False
        while time.monotonic() < deadline and not seen and proc.poll() is None:
            executor.spin_once(timeout_sec=0.2)
            seen = "ws_carrier" in node.get_node_names()
        assert seen, f"node from the install never joined the graph (exit {proc.poll()})"
        topics = dict(node.get_topic_names_and_types())
        deadline = time.monotonic() + 20.0
        while "/ugv/odom" not in topics and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.2)
            topics = dict(node.get_topic_names_and_types())
        assert topics.get("/ugv/odom") == ["nav_msgs/msg/Odometry"]
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
        os.killpg(proc.pid, 2)
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, 9)
            proc.wait(timeout=5)

    # colcon test: the packages' own tests, from the install
    select = [] if os.environ.get("MARSUPIAL_COLCON_TEST_ALL") else ["--packages-select", *QUICK_TEST_PACKAGES]
    _run([colcon, "test", *select], cwd=ws, env=env, timeout=900)
    result = _run([colcon, "test-result", "--all", "--verbose"], cwd=ws, env=env, timeout=120).stdout
    tested = [line for line in result.splitlines() if line.endswith("skipped") and "pytest.xml" in line]
    assert len(tested) == (len(PACKAGES) if not select else len(QUICK_TEST_PACKAGES)), result
    for line in tested:  # "build/<pkg>/pytest.xml: N tests, 0 errors, 0 failures, M skipped"
        assert int(line.split(": ")[1].split()[0]) > 0, f"no test ran: {line}"


def test_plain_colcon_build_installs_copies(colcon_venv, tmp_path) -> None:
    """Without --symlink-install (a copy in install/, scripts still in lib/<package>/)."""
    ws = tmp_path / "ws"
    _copy_repo(ws / "src" / "marsupial")
    env = _workspace_env(dict(os.environ), colcon_venv)
    _run([str(colcon_venv / "bin" / "colcon"), "build", "--packages-up-to", "ugv_carrier"],
         cwd=ws, env=env, timeout=600)
    site = next((ws / "install" / "ugv_carrier" / "lib").glob("python3*/site-packages"))
    assert (site / "ugv_carrier" / "node.py").is_file() and not (site / "ugv_carrier").is_symlink()
    assert (ws / "install" / "ugv_carrier" / "lib" / "ugv_carrier" / "marsupial-ugv-carrier").is_file()
    where = _run(_sourced(ws, "python -c 'import ugv_carrier, marsupial_core; print(ugv_carrier.__file__)'"),
                 cwd=ws, env=env, timeout=120).stdout.strip()
    assert Path(where).resolve().is_relative_to(ws / "install")


def test_each_package_installs_by_path_in_dependency_order(tmp_path) -> None:
    """The README's install line for one package resolves (pip, from the repo, ours by path);
    leaving out a package it needs names that package."""
    base = [sys.executable, "-m", "pip", "install", "--dry-run", "--ignore-installed", "--quiet",
            "--disable-pip-version-check", "--report", str(tmp_path / "report.json"),
            "-c", str(REPO / "constraints.txt")]
    chain = ["packages/marsupial_core", "packages/marsupial_ros", "packages/ugv_carrier", "packages/tether_localizer"]
    args = [a for p in chain for a in ("-e", str(REPO / p))]
    _run(base + args, cwd=REPO, env=dict(os.environ), timeout=600)
    import json

    names = {i["metadata"]["name"] for i in json.loads((tmp_path / "report.json").read_text())["install"]}
    assert {"marsupial-core", "marsupial-ros", "ugv-carrier", "tether-localizer", "ros-jazzy-rclpy"} <= names

    short = [a for p in chain if p != "packages/ugv_carrier" for a in ("-e", str(REPO / p))]
    out = subprocess.run(base + short, cwd=REPO, capture_output=True, text=True, timeout=600)
    assert out.returncode != 0 and "ugv-carrier" in (out.stdout + out.stderr)
