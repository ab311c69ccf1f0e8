"""What the PyBullet window shows: a segmentation image from the window's own camera, and a
check that a team is in view (``python -m marsupial_sim.gui_view``, run on a display or Xvfb).

:func:`team_pixels` renders the scene with the debug visualizer camera's view and projection
matrices (``getDebugVisualizerCamera``) through the window's OpenGL renderer and counts, per team,
the pixels showing its UAV, its tether and
its UGV, by the window's body ids (:mod:`marsupial_sim.viewer`: one body per UAV, UGV and tether
segment; ``ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX``).
:func:`gui_check` runs a world in a window as fast as it goes, with the reel in tension mode (so
the chain is rebuilt as the winch moves), and reports the wall-clock real-time factor and the
pixel counts; it can save the screenshot as PNG.
"""

from __future__ import annotations

import argparse
import json
import struct
import sys
import time
import zlib
from pathlib import Path

import numpy as np


def write_png(path: str | Path, rgb: np.ndarray) -> None:
    """Write an (H, W, 3) uint8 image as an 8-bit RGB PNG (no imaging library needed)."""
    rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
           + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))
    Path(path).write_bytes(png)


def window_image(sim) -> tuple[np.ndarray, np.ndarray]:
    """The scene as the window's camera sees it: RGB (H, W, 3) uint8 and the segmentation mask
    (H, W) int (``body + ((link + 1) << 24)``, -1 for background)."""
    import pybullet

    p = sim.viewer.client
    cam = p.getDebugVisualizerCamera()
    width, height, view, proj = cam[0], cam[1], cam[2], cam[3]
    img = p.getCameraImage(width, height, viewMatrix=view, projectionMatrix=proj,
                           renderer=pybullet.ER_BULLET_HARDWARE_OPENGL,
                           flags=pybullet.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX)
    w, h = img[0], img[1]
    rgb = np.reshape(np.asarray(img[2], dtype=np.uint8), (h, w, 4))[:, :, :3]
    seg = np.reshape(np.asarray(img[4], dtype=np.int64), (h, w))
    return rgb, seg


def team_pixels(sim, seg: np.ndarray) -> list[dict[str, int]]:
    """Per team, the pixels of ``seg`` (from :func:`window_image`) showing its UAV, its tether
    and its UGV: ``[{"team", "uav", "tether", "ugv"}, ...]``."""
    body = np.where(seg >= 0, seg & ((1 << 24) - 1), -1)
    out = []
    for t, vis in zip(sim.teams, sim.viewer.teams):
        out.append({"team": t.name, "uav": int(np.sum(body == vis.uav)),
                    "tether": int(np.sum(np.isin(body, vis.segments))),
                    "ugv": int(np.sum(body == vis.ugv))})
    return out


def drive_check_run(sim, tension_n: float = 0.6) -> None:
    """The commands of :func:`gui_check`: UAV 1.6 m ahead of and 1.0 m above its reel, reel in
    tension mode (so that a headless run can repeat them)."""
    team = sim.teams[0]
    reel = np.array(team.ground_truth().reel_position)
    team.set_uav_setpoint(reel + np.array([1.6, 0.0, 1.0]))
    team.set_reel_tension_cmd(tension_n)


def gui_check(world: str = "cluttered", seconds: float = 4.0, png: str | None = None,
              tension_n: float = 0.6) -> dict:
    """Run ``world`` in a PyBullet window flat out for ``seconds`` [s] of sim time, the UAV
    flying to 1.6 m ahead of and 1.0 m above its reel, the reel in tension mode; then render the
    window's view. Needs a display (``DISPLAY``). Returns a JSON-ready dict: ``rtf_wall`` (sim
    time over wall time), ``rebuilds`` (chain rebuilds meanwhile), ``frames`` (window updates),
    ``camera_target`` / ``expected_target`` [m], ``pixels`` (:func:`team_pixels`),
    ``image_size``, and the final true ``uav_position`` [m] and ``tether_length`` [m] (to compare
    with the same run headless)."""
    from marsupial_sim.client import connect
    from marsupial_sim.config import SimConfig
    from marsupial_sim.simulation import MarsupialSim

    client = connect(gui=True)
    try:
        sim = MarsupialSim(client, SimConfig(world=world))
        team = sim.teams[0]
        drive_check_run(sim, tension_n)
        rebuilds0 = team.tether_rebuilds
        steps = int(round(seconds / sim.control_period))
        wall0 = time.perf_counter()
        for _ in range(steps):
            sim.step()
        wall = time.perf_counter() - wall0
        sim.viewer.sync()              # the window shows the last step
        rgb, seg = window_image(sim)
        if png:
            write_png(png, rgb)
        cam = client.getDebugVisualizerCamera()
        expected, _ = sim.camera_target()
        gt = team.ground_truth()
        return {"world": world, "sim_seconds": steps * sim.control_period,
                "uav_position": list(gt.uav_position), "tether_length": gt.tether_length,
                "rtf_wall": steps * sim.control_period / max(wall, 1e-9),
                "rebuilds": team.tether_rebuilds - rebuilds0, "frames": sim.viewer.syncs,
                "camera_target": [float(v) for v in cam[11]], "expected_target": [float(v) for v in expected],
                "image_size": [int(rgb.shape[1]), int(rgb.shape[0])], "pixels": team_pixels(sim, seg)}
    finally:
        try:
            client.disconnect()
        except Exception:  # noqa: BLE001
            pass


def main(argv: list[str] | None = None) -> int:
    """``python -m marsupial_sim.gui_view [--world W] [--seconds S] [--png FILE]``: print the
    :func:`gui_check` result as one JSON line."""
    ap = argparse.ArgumentParser(prog="python -m marsupial_sim.gui_view", description=__doc__.splitlines()[0])
    ap.add_argument("--world", default="cluttered")
    ap.add_argument("--seconds", type=float, default=4.0)
    ap.add_argument("--png", default=None, help="save the window's view here")
    args = ap.parse_args(argv)
    from marsupial_sim.quiet import native_stdout_silenced

    try:
        with native_stdout_silenced():
            result = gui_check(args.world, args.seconds, args.png)
    except ValueError as exc:
        print(f"gui_view: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
