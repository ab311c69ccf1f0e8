"""The planner stands on the ground floor alone: no simulator, no pybullet (issue: one vocabulary)."""

from __future__ import annotations

import subprocess
import sys
from importlib import metadata


def test_planner_imports_neither_the_sim_nor_pybullet():
    code = ("import sys, tether_planner.planning, tether_planner.cli, tether_planner.benchmark, "
            "tether_planner.world as w; w.load_world('cluttered'); "
            "bad = [m for m in ('pybullet', 'marsupial_sim') if m in sys.modules]; "
            "print(bad); sys.exit(1 if bad else 0)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr


def test_planner_does_not_depend_on_the_sim():
    reqs = [r.split(";")[0].strip().lower() for r in metadata.requires("tether-planner") or []]
    names = {r.split(">")[0].split("=")[0].split("<")[0].strip() for r in reqs}
    assert "marsupial-core" in names
    assert "marsupial-sim" not in names and "pybullet" not in names
