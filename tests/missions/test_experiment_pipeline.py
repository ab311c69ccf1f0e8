"""The paper-grid pipeline (grid, trial loop, statistics, fits, plots, JSON) on an analytic stand-in."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from marsupial.paper_experiment.experiment import ExperimentConfig, run_experiment
from marsupial.paper_experiment.grid import GridSpec, grid_targets, park_pose_for_grid, select_points
from marsupial.paper_experiment.report import write_outputs
from marsupial.paper_experiment.runner import TrialSettings
from marsupial.paper_experiment.stats import linear_fit, mean_max
from missions_standin import StandInSim, solve_catenary

import tether_localizer


def test_grid_is_24_points_in_the_minus_45_plane():
    t = grid_targets(GridSpec(), reel_height=0.45)
    assert t.shape == (24, 3)
    np.testing.assert_allclose(np.arctan2(t[:, 1], t[:, 0]), math.radians(-45.0))
    horiz = np.hypot(t[:, 0], t[:, 1])
    assert sorted(set(np.round(horiz, 9))) == [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
    assert sorted(set(np.round(t[:, 2] + 0.45, 9))) == [0.5, 1.0, 1.5, 2.0]
    steps = np.linalg.norm(np.diff(t, axis=0), axis=1)
    assert np.all(steps <= 0.5 + 1e-9)                  # serpentine: neighbours 0.5 m apart


def test_park_pose_fits_the_studio_and_rejects_too_big_grids():
    t = grid_targets(GridSpec(), reel_height=0.45)
    x, y, yaw = park_pose_for_grid(np.array([-1.25, -1.25, 0]), np.array([1.25, 1.25, 2.5]),
                                   np.zeros(2), t, margin=0.15)
    world_xy = t[:, :2] + [x, y]
    assert np.all(np.abs(world_xy) <= 1.25 - 0.15 + 1e-9)
    assert x == pytest.approx(-1.2) and y == pytest.approx(1.2)   # reel 5 cm inside the corner
    # the farthest target has room beyond it for set-point corrections
    assert np.max(world_xy[:, 0]) < 1.25 - 0.25
    big = grid_targets(GridSpec(horizontal=(0.5, 4.0)), 0.45)
    with pytest.raises(ValueError, match="spans"):
        park_pose_for_grid(np.array([-1.25, -1.25, 0]), np.array([1.25, 1.25, 2.5]), np.zeros(2), big, 0.15)


def test_select_points_keeps_the_longest():
    t = grid_targets(GridSpec())
    sel = select_points(t, 3)
    assert len(sel) == 3 and int(np.argmax(np.linalg.norm(t, axis=1))) in sel
    assert list(select_points(t, None)) == list(range(24))


def test_stats_helpers():
    assert mean_max([1.0, math.nan, 3.0]) == (2.0, 3.0, 2)
    fit = linear_fit([1, 2, 3], [0.1, 0.2, 0.3])
    assert fit["slope"] == pytest.approx(0.1) and fit["r2"] == pytest.approx(1.0)
    assert math.isnan(linear_fit([1.0], [2.0])["slope"])


def test_standin_catenary_is_consistent():
    a, u0, u1, length = solve_catenary(2.0, 1.0, 0.5)
    assert length > math.hypot(2.0, 1.0)
    assert 0.0061 * 9.81 * a * math.sqrt(1 + u0 * u0) == pytest.approx(0.5, rel=1e-6)


def _run(tmp_path, **kw):
    from tether_localizer import LocalizerParams, SensorNoise, estimate

    cfg = ExperimentConfig(setup="ugv", points=3, sweep_points=2, sweep_tensions_n=(0.3, 3.0),
                           trial=TrialSettings(hover_s=1.0, settle_min_s=1.0, settle_max_s=6.0), **kw)
    targets = grid_targets(GridSpec(), reel_height=0.45)
    made = []

    def make_sim(tension, seed):
        sim = StandInSim(tension, seed)
        made.append(sim)
        return sim

    result = run_experiment(cfg, make_sim, estimate, targets,
                            localizer_params=LocalizerParams(uav_weight_n=0.61 * 9.81),
                            localizer_noise=SensorNoise(), setup={"reel_map": [-1.0, 1.0, 0.45],
                                                                   "reel_height_m": 0.45})
    assert all(s.closed for s in made)
    return result


def test_pipeline_end_to_end_on_standin(tmp_path):
    result = _run(tmp_path, tension_n=0.5)
    methods = result["methods"]
    assert set(methods) == {"straight", "paper", "catenary"}
    for m, s in methods.items():
        assert s["n_trials"] == 3
        assert math.isfinite(s["loc_err_mean_m"]) or s["n_failed"] == 3, m
    # the stand-in's tether sags: straight is off, catenary (fed the reel tension) is not
    assert methods["catenary"]["loc_err_mean_m"] < 0.5 * methods["straight"]["loc_err_mean_m"]
    assert result["offline"]["catenary"]["loc_err_mean_m"] < result["offline"]["straight"]["loc_err_mean_m"]
    assert len(result["sweep"]) == 2 and result["sweep"][0]["n_trials"] == 2
    paths = write_outputs(result, tmp_path / "out", command="test")
    data = json.loads(paths["results"].read_text())        # strict JSON: NaN became null
    assert data["methods"]["straight"]["n_trials"] == 3
    for key in ("fig7", "grid", "sweep"):
        assert paths[key].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    md = paths["report"].read_text()
    assert "Table I" in md and "0.5335" in md and "fig7_error_vs_length.png" in md
    assert paths["trials"].read_text().count("\n") == 1 + len(result["trials"])


class _BrokenSim(StandInSim):
    """Raises mid-run on its first instance; the experiment must go on."""

    count = 0

    def __init__(self, *a, **k):
        super().__init__(*a, **k)
        type(self).count += 1
        self._broken = type(self).count == 1

    def step(self):
        if self._broken and self._t > 0.2:
            raise RuntimeError("physics exploded")
        super().step()


def test_a_crashing_sim_and_a_diverging_estimator_do_not_end_the_run():
    from tether_localizer import estimate

    def bad_estimate(method, *a, **k):
        est = estimate(method, *a, **k)
        if method == "paper":   # diverges: far below the floor
            return est._replace(position=np.asarray(est.position) + np.array([0.0, 0.0, -40.0]))
        return est

    cfg = ExperimentConfig(setup="ugv", points=2, sweep_tensions_n=(), methods=("straight", "paper"),
                           trial=TrialSettings(hover_s=0.5, settle_min_s=0.5, settle_max_s=3.0))
    targets = grid_targets(GridSpec(), reel_height=0.45)
    _BrokenSim.count = 0
    result = run_experiment(cfg, lambda T, s: _BrokenSim(T, s), bad_estimate, targets)
    straight = [t for t in result["trials"] if t["method"] == "straight"]
    assert straight[0]["failed"] and "sim error" in straight[0]["reason"]
    # a fresh sim: the experiment went on and measured the next target
    assert "sim error" not in straight[1]["reason"] and straight[1]["n_samples"] > 0
    assert math.isfinite(straight[1]["loc_err_m"])
    paper = [t for t in result["trials"] if t["method"] == "paper"]
    assert all(t["failed"] for t in paper)
    assert any("clamped" in t["reason"] for t in paper)
    for t in paper:   # the set point stayed in the world: the UAV never left it
        assert t["truth_mean"][2] >= 0.0 and "left the world" not in t["reason"]


def test_tether_navigation_mode_flies_the_grid_on_standin():
    """--nav tether: the paper's Eq. 21 loops close on the estimate as well as position mode does."""
    from tether_localizer import LocalizerParams, estimate

    cfg = ExperimentConfig(setup="ugv", points=2, sweep_tensions_n=(), methods=("catenary",), nav="tether",
                           trial=TrialSettings(hover_s=1.0, settle_min_s=1.0, settle_max_s=8.0))
    targets = grid_targets(GridSpec(), reel_height=0.45)
    result = run_experiment(cfg, lambda T, s: StandInSim(T, s), estimate, targets,
                            localizer_params=LocalizerParams(uav_weight_n=0.61 * 9.81))
    cat = result["methods"]["catenary"]
    assert cat["n_failed"] == 0, cat["failures"]
    assert cat["hover_err_max_m"] < 0.05
    with pytest.raises(ValueError, match="nav"):
        ExperimentConfig(nav="bogus")
    with pytest.raises(ValueError, match="setup"):
        ExperimentConfig(setup="rooftop")
    assert ExperimentConfig().nav == "tether" and ExperimentConfig().reel_mode == "length"
    assert ExperimentConfig(setup="ugv").nav == "position" and ExperimentConfig(setup="ugv").reel_mode == "tension"


def test_obstacles_in_the_way_of_the_grid_are_named():
    from types import SimpleNamespace

    targets = grid_targets(GridSpec(), reel_height=0.45)
    reel = np.array([-1.2, 1.2, 0.45])
    crate = SimpleNamespace(name="crate", center=(0.0, 0.0, 1.0), half_extents=(0.2, 0.2, 0.2), yaw=0.3)
    far = SimpleNamespace(name="far", center=(5.0, 5.0, 1.0), half_extents=(0.2, 0.2, 0.2), yaw=0.0)
    from marsupial.paper_experiment.grid import obstacles_in_the_way

    assert obstacles_in_the_way([crate, far], reel, targets + reel) == ["crate"]


def test_cluttered_world_is_refused_with_a_clear_error(tmp_path):
    import marsupial_sim.config  # noqa: F401  (a dependency: must import)
    from marsupial.paper_experiment.sim_adapter import prepare_setup

    with pytest.raises(ValueError, match="in the way"):
        prepare_setup(ExperimentConfig(), "cluttered", tmp_path)
    make_sim, targets, setup, _ = prepare_setup(ExperimentConfig(), "studio", tmp_path)
    assert targets.shape == (24, 3) and setup["reel_map"][:2] == [-1.2, 1.2]
