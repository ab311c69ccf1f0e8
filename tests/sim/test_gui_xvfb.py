"""The PyBullet window under Xvfb: the camera follows the team, which is in view (a segmentation
image rendered with the window's own camera shows the UAV, the tether and the UGV), while the reel
moves and the chain is rebuilt; the window changes nothing in the physics (same numbers as
headless). Skipped where Xvfb is not installed (Debian package ``xvfb``)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time

import pytest

pytestmark = pytest.mark.skipif(shutil.which("Xvfb") is None,
                                reason="Xvfb not installed (Debian/Ubuntu: apt-get install xvfb): "
                                       "the PyBullet window needs an X display")

SECONDS = 1.5


@pytest.fixture
def xvfb_display():
    """A private Xvfb server on a free display number; yields the DISPLAY value."""
    for n in range(91, 140):
        if os.path.exists(f"/tmp/.X{n}-lock") or os.path.exists(f"/tmp/.X11-unix/X{n}"):
            continue
        proc = subprocess.Popen(["Xvfb", f":{n}", "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + 15.0
        while time.monotonic() < deadline and proc.poll() is None and not os.path.exists(f"/tmp/.X11-unix/X{n}"):
            time.sleep(0.1)
        if proc.poll() is None and os.path.exists(f"/tmp/.X11-unix/X{n}"):
            try:
                yield f":{n}"
            finally:
                proc.terminate()
                try:
                    proc.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    proc.kill()
            return
        proc.kill()
    pytest.skip("no free X display number for Xvfb")


def test_window_follows_the_team_and_shows_it(xvfb_display, tmp_path, client):
    png = tmp_path / "window.png"
    env = dict(os.environ, DISPLAY=xvfb_display)
    out = subprocess.run([sys.executable, "-m", "marsupial_sim.gui_view", "--world", "cluttered",
                          "--seconds", str(SECONDS), "--png", str(png)],
                         capture_output=True, text=True, timeout=600, env=env)
    assert out.returncode == 0, out.stderr[-2000:]
    r = json.loads(out.stdout.strip().splitlines()[-1])
    # the reel moved (tension mode) and the chain was rebuilt meanwhile
    assert r["rebuilds"] > 0
    # the camera looks at the team's centroid
    assert all(abs(a - b) < 0.01 for a, b in zip(r["camera_target"], r["expected_target"]))
    # the team is in view: UAV, tether and UGV in the segmentation image of the window's camera
    (team,) = r["pixels"]
    assert team["uav"] > 100 and team["tether"] > 20 and team["ugv"] > 500, team
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the window changes nothing in the physics: a headless run of the same commands agrees
    from marsupial_sim import MarsupialSim, SimConfig
    from marsupial_sim.gui_view import drive_check_run

    sim = MarsupialSim(client, SimConfig(world="cluttered"))
    drive_check_run(sim)
    sim.run_for(SECONDS)
    gt = sim.ground_truth()
    assert list(gt.uav_position) == r["uav_position"] and gt.tether_length == r["tether_length"]
