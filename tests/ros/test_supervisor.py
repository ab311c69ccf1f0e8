"""The process supervisor stops everything it started, escalating signals, with bounded waits.

Stand-in children (tiny Python scripts) replace the ROS nodes: no DDS needed.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from marsupial.supervisor import ChildExited, StopTimeouts, Supervisor

FAST = StopTimeouts(sigint=1.5, sigterm=1.5, sigkill=2.0)


def _script(body: str) -> list[str]:
    return [sys.executable, "-c", textwrap.dedent(body)]


POLITE = """
    import time
    print("ready", flush=True)
    try:
        while True: time.sleep(0.05)
    except KeyboardInterrupt:
        print("bye", flush=True)
"""

DEAF_TO_SIGINT = """
    import signal, time
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    print("ready", flush=True)
    while True: time.sleep(0.05)
"""

STUBBORN = """
    import signal, time
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    print("ready", flush=True)
    while True: time.sleep(0.05)
"""

WITH_GRANDCHILD = """
    import subprocess, sys, time
    g = subprocess.Popen([sys.executable, "-c", "import signal,time; signal.signal(signal.SIGINT, signal.SIG_IGN); time.sleep(60)"])
    print(g.pid, flush=True)
    try:
        while True: time.sleep(0.05)
    except KeyboardInterrupt:
        pass
"""


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie still answers kill(0); look at its state
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split(") ")[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


def _wait_for_log(child, text: str, timeout: float = 10.0) -> str:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        tail = child.log_tail()
        if text in tail:
            return tail
        time.sleep(0.02)
    raise AssertionError(f"{child.name} never logged {text!r}: {child.log_tail()!r}")


def test_sigint_is_enough_for_a_polite_child(tmp_path: Path) -> None:
    with Supervisor(tmp_path, FAST) as sup:
        child = sup.start("polite", _script(POLITE))
        _wait_for_log(child, "ready")
        codes = sup.stop()
    assert codes["polite"] == 0
    assert child.stop_signal == "SIGINT"
    assert "bye" in child.log_tail()


def test_escalates_to_sigterm_then_sigkill(tmp_path: Path) -> None:
    sup = Supervisor(tmp_path, FAST)
    deaf = sup.start("deaf", _script(DEAF_TO_SIGINT))
    stubborn = sup.start("stubborn", _script(STUBBORN))
    _wait_for_log(deaf, "ready")
    _wait_for_log(stubborn, "ready")
    t0 = time.monotonic()
    codes = sup.stop()
    elapsed = time.monotonic() - t0
    assert deaf.stop_signal == "SIGTERM" and codes["deaf"] == -signal.SIGTERM
    assert stubborn.stop_signal == "SIGKILL" and codes["stubborn"] == -signal.SIGKILL
    assert not _pid_alive(deaf.pid) and not _pid_alive(stubborn.pid)
    # bounded: deaf waits 1 step, stubborn 2 steps (+ slack for a loaded machine)
    assert elapsed < 3 * FAST.sigint + 2 * FAST.sigterm + 5.0


def test_grandchildren_in_the_group_are_stopped_too(tmp_path: Path) -> None:
    sup = Supervisor(tmp_path, FAST)
    child = sup.start("parent", _script(WITH_GRANDCHILD))
    deadline = time.monotonic() + 10
    grandchild = None
    while time.monotonic() < deadline and grandchild is None:
        lines = child.log_tail().split()
        grandchild = int(lines[0]) if lines else None
        time.sleep(0.02)
    assert grandchild is not None and _pid_alive(grandchild)
    sup.stop()
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and _pid_alive(grandchild):
        time.sleep(0.05)
    assert not _pid_alive(grandchild)


def test_wait_until_reports_a_child_that_died(tmp_path: Path) -> None:
    with Supervisor(tmp_path, FAST) as sup:
        sup.start("crasher", _script("import sys; sys.exit(3)"))
        with pytest.raises(ChildExited) as info:
            sup.wait_until(lambda: False, timeout=10)
        assert info.value.child.returncode == 3


def test_wait_until_is_bounded(tmp_path: Path) -> None:
    with Supervisor(tmp_path, FAST) as sup:
        sup.start("polite", _script(POLITE))
        t0 = time.monotonic()
        assert sup.wait_until(lambda: False, timeout=0.3) is False
        assert time.monotonic() - t0 < 2.0


LAUNCHER = """
    import sys, time
    from marsupial.supervisor import Supervisor, python_target
    sup = Supervisor(None)
    c = sup.start("sleeper", python_target("marsupial_test_blocker:main"))
    print(c.pid, flush=True)
    time.sleep(60)
"""


def test_children_die_when_the_launcher_is_sigkilled(tmp_path: Path) -> None:
    """PR_SET_PDEATHSIG: even a SIGKILLed launcher leaves no orphan."""
    marker = tmp_path / "child_ready"
    script = LAUNCHER
    blocker = tmp_path / "marsupial_test_blocker.py"
    # the target runs only after marsupial.child has set PR_SET_PDEATHSIG
    blocker.write_text(f"import pathlib, time\ndef main():\n    pathlib.Path({str(marker)!r}).touch()\n"
                       "    time.sleep(60)\n")
    env = dict(os.environ, PYTHONPATH=f"{tmp_path}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    launcher = subprocess.Popen([sys.executable, "-c", textwrap.dedent(script)], env=env,
                                stdout=subprocess.PIPE, text=True)
    try:
        line = launcher.stdout.readline()
        child_pid = int(line)
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline and not marker.exists():
            time.sleep(0.02)
        assert marker.exists() and _pid_alive(child_pid)
        launcher.kill()
        launcher.wait(timeout=5)
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and _pid_alive(child_pid):
            time.sleep(0.05)
        assert not _pid_alive(child_pid), "child outlived its SIGKILLed launcher"
    finally:
        if launcher.poll() is None:
            launcher.kill()
        launcher.stdout.close()
