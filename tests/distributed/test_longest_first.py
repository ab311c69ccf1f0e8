"""Longest first (issue 14): a cluster starts the tasks with the largest cost hints first, so a long
task is not left for the end while the other workers sit idle; the results keep the given order. The
paper grid's hints put the catenary's ground-station flight, the longest, first."""

from __future__ import annotations

import math
import tempfile
import time
from pathlib import Path

import pytest

from marsupial.paper_experiment.experiment import ExperimentConfig, flight_cost_hints, flight_specs
from marsupial_core.distributed import TaskRunner, submission_order


def test_submission_order_is_longest_first_and_stable() -> None:
    assert submission_order(None, 3) == [0, 1, 2]
    assert submission_order([1.0, 3.0, 2.0, 3.0], 4) == [1, 3, 2, 0]
    assert submission_order([math.nan, 1.0, math.inf], 3) == [1, 0, 2]   # non-finite counts as 0
    with pytest.raises(ValueError, match="expected 3 values"):
        submission_order([1.0, 2.0], 3)


def _started_at(item: int) -> tuple[int, float]:
    """The item and when its task started [s, this process's monotonic clock]."""
    return item, time.monotonic()


@pytest.mark.slow
def test_one_worker_runs_the_costliest_first_and_results_keep_their_order() -> None:
    costs = [1.0, 5.0, 3.0, 4.0]
    with TaskRunner(workers=1) as runner:
        batch = runner.map(_started_at, [0, 1, 2, 3], costs=costs)
    assert [v[0] for v in batch.values] == [0, 1, 2, 3]
    started = sorted(batch.values, key=lambda v: v[1])
    assert [v[0] for v in started] == [1, 3, 2, 0]


def test_serial_ignores_the_costs() -> None:
    batch = TaskRunner().map(_started_at, [0, 1, 2], costs=[1.0, 3.0, 2.0])
    assert [v[1] for v in batch.values] == sorted(v[1] for v in batch.values)


def test_paper_grid_hints_put_the_catenary_ground_station_flight_first() -> None:
    from tether_localizer import estimate

    from marsupial.paper_experiment.sim_adapter import localizer_models, prepare_setup

    cfg = ExperimentConfig(points=6)
    with tempfile.TemporaryDirectory() as tmp:
        _, targets, setup, sim_cfg = prepare_setup(cfg, "studio", Path(tmp))
    params, noise = localizer_models(sim_cfg)
    specs = flight_specs(cfg)
    hints = flight_cost_hints(specs, cfg, estimate, targets, localizer_params=params, localizer_noise=noise,
                              floor_z=setup["floor_z_m"])
    assert len(hints) == len(specs) and all(h > 0 and math.isfinite(h) for h in hints)
    first = specs[submission_order(hints, len(specs))[0]]
    assert (first.method, first.sweep) == ("catenary", False)
    sweep = [h for s, h in zip(specs, hints) if s.sweep]
    assert max(sweep) <= min(h for s, h in zip(specs, hints) if not s.sweep)
