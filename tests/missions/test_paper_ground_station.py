"""The paper's setup (issue 9, part 3): reel-frame grid, the reel's length set point per method,
the Eq. 21 navigator's arc models, the temporary floor_z guard, and short real PyBullet runs of
both setups through the CLI."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from marsupial.navigation.tether_nav import TetherNavigator, TetherNavParams, vertex_arc_length
from marsupial.paper_experiment.experiment import ExperimentConfig
from marsupial.paper_experiment.grid import GridSpec, grid_targets
from marsupial.paper_experiment.reel_length import (lean_angle, model_arc_length,
                                                    paper_arc_length_from_reading)


def test_ground_station_grid_is_in_the_reel_frame(tmp_path):
    from marsupial.paper_experiment.sim_adapter import prepare_setup

    make_sim, targets, setup, cfg = prepare_setup(ExperimentConfig(setup="ground_station"), "studio", tmp_path)
    assert targets.shape == (24, 3)
    np.testing.assert_allclose(np.arctan2(targets[:, 1], targets[:, 0]), math.radians(-45.0))
    assert sorted(set(np.round(np.hypot(targets[:, 0], targets[:, 1]), 9))) == [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
    # heights above the REEL (the reel is on the floor), not above the floor minus a mount
    assert sorted(set(np.round(targets[:, 2], 9))) == [0.5, 1.0, 1.5, 2.0]
    np.testing.assert_allclose(targets, grid_targets(GridSpec(), reel_height=0.0))
    assert setup["floor_z_m"] == 0.0 and setup["reel_height_m"] == pytest.approx(0.002)
    assert setup["reel_map"][:2] == [-1.2, 1.2] and "station_pose" in setup
    assert cfg.ground_station.enabled and cfg.uav.mass_kg * cfg.gravity_m_s2 == pytest.approx(6.0, abs=0.02)
    assert cfg.tether.linear_density_kg_m == 0.0061
    # the tension at which the published model is exact on this grid (H of the vertex-at-reel catenary)
    ex = setup["paper_exact_tension_n"]
    assert ex["min"] == pytest.approx(0.0089, abs=5e-4) and ex["max"] == pytest.approx(0.5435, abs=5e-4)
    assert ex["median"] == pytest.approx(0.0837, abs=5e-4)
    _, _, ugv_setup, _ = prepare_setup(ExperimentConfig(setup="ugv"), "studio", tmp_path)
    assert ugv_setup["floor_z_m"] == -0.45 and ugv_setup["paper_exact_tension_n"]["max"] == pytest.approx(5.386, abs=1e-3)


def test_length_set_points_per_method_against_hand_values():
    # straight: the chord |p|
    t = np.array([0.5 / math.sqrt(2), -0.5 / math.sqrt(2), 0.5])
    assert model_arc_length("straight", t) == pytest.approx(math.sqrt(0.5), abs=1e-12)
    # catenary: the general catenary at H = 0.5 N through X = 1, Z = 0.5: a = H / (rho g) =
    # 8.35547534 m, S = sqrt(Z^2 + (2 a sinh(X / 2a))^2) = 1.11856793
    t = np.array([1.0 / math.sqrt(2), -1.0 / math.sqrt(2), 0.5])
    assert model_arc_length("catenary", t) == pytest.approx(1.1185679320, abs=1e-9)
    # a tighter design tension pays out less, towards the chord
    assert math.hypot(1.0, 0.5) < model_arc_length("catenary", t, 5.0) < model_arc_length("catenary", t)
    # the paper's rule applied to the target (kept as the `vertex` arc model): vertex at the reel
    # through X = 1, Z = 0.5 (a = 1.07432018826 by Newton on a (cosh(1/a) - 1) = 0.5),
    # S = sqrt(Z^2 + 2 a Z) = 1.15079111409
    assert vertex_arc_length(1.0, 0.5) == pytest.approx(math.sqrt(0.25 + 2 * 1.0743201882596 * 0.5), abs=1e-9)
    assert math.isnan(model_arc_length("paper", t))
    # paper: Eq. 18, S = a tan(theta) from the readings; build a hovering UAV for a = 2 m, theta = 0.5
    from tether_localizer import LocalizerParams, estimate

    params = LocalizerParams(uav_weight_n=6.0, tether_density_kg_m=0.0061, gravity_m_s2=9.81)
    a, th = 2.0, 0.5
    h = a * 0.0061 * 9.81
    beta = math.atan2(h * math.tan(th) + 6.0, h)             # force balance, Eqs. 2-3
    alpha = math.pi / 2 - beta                               # thrust axis tilted away from the reel (+x)
    q = (0.0, math.sin(alpha / 2), 0.0, math.cos(alpha / 2))
    assert lean_angle(q, 0.0) == pytest.approx(beta, abs=1e-12)
    s = paper_arc_length_from_reading(th, 0.0, q, params)
    assert s == pytest.approx(2.0 * math.tan(0.5), abs=1e-9)   # 1.0926049797
    # and it is the arc of the published model's own estimate: S = Lx tan(theta) / asinh(tan(theta))
    lx = float(np.hypot(*np.asarray(estimate("paper", 3.0, th, 0.0, q, params=params).position)[:2]))
    assert s == pytest.approx(lx * math.tan(th) / math.asinh(math.tan(th)), rel=1e-9)
    # no S where the published model has none
    assert math.isnan(paper_arc_length_from_reading(-0.1, 0.0, q, params))
    assert math.isnan(paper_arc_length_from_reading(th, 0.0, (0.0, 0.0, 0.0, 2.0), params))


def test_navigator_pays_out_each_models_arc_for_the_target():
    target = np.array([1.0 / math.sqrt(2), -1.0 / math.sqrt(2), 0.5])
    est = target + np.array([0.0, 0.0, 0.2])             # biased estimate: the set point moves, not the reel
    for model, want in (("straight", math.hypot(1.0, 0.5)), ("vertex", 1.150791114086)):
        nav = TetherNavigator(TetherNavParams(arc_model=model, length_from="target"))
        nav.update(0.0, target, est)
        cmd = nav.update(0.1, target, est)
        assert cmd.reel_length_cmd == pytest.approx(want, abs=1e-9), model
        assert cmd.setpoint_reel[2] < target[2]          # the elevation loop lowers the set point
    nav = TetherNavigator(TetherNavParams(arc_model="measured", length_from="target"))
    assert nav.update(0.0, target, est).reel_length_cmd == pytest.approx(math.hypot(1.0, 0.5))  # none yet: chord
    assert nav.update(0.1, target, est, arc_length=1.3).reel_length_cmd == pytest.approx(1.3)
    assert nav.update(0.2, target, est, arc_length=math.nan).reel_length_cmd == pytest.approx(1.3)  # held
    with pytest.raises(ValueError, match="length_from"):
        TetherNavParams(length_from="moon")


def _cli(tmp_path, *args: str) -> dict:
    out = tmp_path / "pg"
    cmd = [sys.executable, "-m", "marsupial.cli", "experiment", "paper-grid", *args, "--out", str(out),
           "--json", "--quiet"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout)


@pytest.mark.slow
def test_short_ground_station_run_has_the_json_layout(tmp_path):
    """One target per method in the paper's setup, real PyBullet, through the CLI (~20 s)."""
    data = _cli(tmp_path, "--points", "1", "--hover", "1", "--settle-min", "1", "--settle-max", "3",
                "--tensions", "0.1", "--sweep-points", "1")
    assert data["setup"]["name"] == "ground_station"
    assert data["setup"]["reel_mode"] == "length" and data["setup"]["floor_z_m"] == 0.0
    for m in ("straight", "paper", "catenary"):
        s = data["methods"][m]
        assert s["n_trials"] == 1
        for key in ("tracking_err_mean_m", "loc_err_mean_m", "hover_err_mean_m"):
            assert key in s, (m, key)
        assert s["tracking_err_mean_m"] == s["hover_err_mean_m"]   # the paper's metric: truth vs target
    s = data["methods"]["straight"]
    assert s["tracking_err_mean_m"] is not None and math.isfinite(s["tracking_err_mean_m"])
    assert "paper_tracking_vs_straight_pct" in data["improvement"]
    assert [e["tension_n"] for e in data["sweep"]] == [0.1]
    results = json.loads((tmp_path / "pg" / "results.json").read_text())
    flown = [t for t in results["trials"] if t["method"] == "straight"]
    # the reel ran in length mode on the chord of the (longest) target
    t = flown[0]
    assert t["reel_length_cmd_m"] == pytest.approx(float(np.linalg.norm(t["target_reel"])), abs=1e-6)
    assert t["tether_lowest_m"] is not None and t["tether_lowest_m"] < 0.05    # the tether reaches the floor
    md = (tmp_path / "pg" / "report.md").read_text()
    assert "tracking err mean" in md and "0.5335" in md and "ground_station" in md
