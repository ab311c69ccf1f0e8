"""One analysis of a recording: summary.json, the report and ``mission evaluate`` agree, and the
estimator is called in one place (with the floor height ready for the estimator that takes it)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from missions_standin import StandInSim  # noqa: F401  (the report test's helper needs it)
from test_mission_report import write_small_mission

from marsupial import evaluation


def test_report_and_evaluate_share_the_numbers(tmp_path) -> None:
    from marsupial.mission_report.data import load_mission
    from marsupial.mission_report.report import Analysis

    folder = write_small_mission(tmp_path / "mission")
    noise = evaluation.recorded_mission_noise(evaluation.mission_of_bag(folder / "bag"))   # the launcher's
    summary = evaluation.evaluate(folder / "bag", evaluation.physical_params(), noise)
    stats = Analysis(load_mission(folder)).stats()
    for m in ("straight", "paper", "catenary"):
        s = summary["localization"]["offline"][m]
        for key in ("mean", "median", "p95", "max", "nees_mean"):
            assert s[key] is not None
            assert stats[m][key] == pytest.approx(s[key], rel=1e-9), (m, key)
    assert summary["localization"]["offline"]["catenary"]["mean"] < 0.05
    online = [k for k in stats if k.startswith("online")][0]
    assert stats[online]["mean"] == pytest.approx(summary["localization"]["in_loop"]["pose_odom"]["mean"])
    out = subprocess.run([sys.executable, "-m", "marsupial.cli", "mission", "evaluate", str(folder / "bag"), "--json"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    cli = json.loads(out.stdout)
    assert cli["localization"]["offline"]["catenary"]["max"] == pytest.approx(
        summary["localization"]["offline"]["catenary"]["max"])


def test_floor_z_from_the_recorded_mount_and_guarded_keyword(monkeypatch) -> None:
    rec = evaluation.Recording()
    assert evaluation.floor_z(rec) == pytest.approx(-0.45)
    assert evaluation.floor_z(rec, [0.1, 0.0, 0.6]) == pytest.approx(-0.6)
    rec.reel_mount = (np.array([0.0, 0.0, 0.5]), np.array([0.0, 0.0, 0.0, 1.0]))
    assert evaluation.floor_z(rec, [0.1, 0.0, 0.6]) == pytest.approx(-0.5)
    seen = {}
    import tether_localizer

    real = tether_localizer.estimate

    def with_floor(*args, floor_z=None, **kwargs):
        seen["floor_z"] = floor_z
        return real(*args, **kwargs)

    tether = np.array([[1.5, 0.6, 0.1, 0.5]])
    quat = np.array([[0.0, 0.0, 0.0, 1.0]])
    evaluation.run_estimators(tether, quat, ("catenary",), floor_z=-0.45)   # today's estimate: no keyword
    monkeypatch.setattr(tether_localizer, "estimate", with_floor)
    out = evaluation.run_estimators(tether, quat, ("catenary",), floor_z=-0.45)
    assert seen["floor_z"] == -0.45 and np.all(np.isfinite(out["catenary"].position))
