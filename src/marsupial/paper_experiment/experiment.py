"""The paper-grid experiment end to end: closed-loop flights per method, offline comparison on
identical data, and the reel-tension sweep, in the ``ground_station`` (default) or ``ugv`` setup.
Returns one JSON-able result dictionary (``setup.name``; per method ``tracking_err_mean_m``, the
paper's Table I metric, beside ``loc_err_mean_m``).

See ``runner.py`` for the trial loop and ``report.py`` for the files written from the result.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from marsupial.navigation.pid import PIDGains
from marsupial.navigation.position_mode import SetpointCorrectorParams
from marsupial.navigation.tether_nav import TetherNavParams, vertex_catenary_parameter
from marsupial.paper_experiment.defaults import (DEFAULT_KI, DEFAULT_MAX_RATE_M_S, DEFAULT_SETUP,
                                                 DEFAULT_NAV_TENSION_N, DEFAULT_SWEEP_N, DEFAULT_TENSION_N,
                                                 SETUPS)
from marsupial.paper_experiment.grid import GridSpec, select_points
from marsupial.paper_experiment.runner import (CATENARY_LEAN, METHODS, NAV_MODES, TRUTH, EstimateFn,
                                               SimFactory, TrialSettings, fly_grid)
from marsupial.paper_experiment.stats import (PAPER_TABLE_I, improvement_pct, summarize_closed_loop,
                                              summarize_offline)

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class ExperimentConfig:
    """Options of the paper-grid experiment.

    Attributes:
        setup: ``ground_station`` (the paper's: the reel fixed on the floor, LENGTH mode driven to
            each method's model arc length, Eq. 21 navigation; targets 0.5-2 m above the reel) or
            ``ugv`` (the reel on the parked UGV 0.45 m above the floor, constant tension; targets
            0.5-2 m above the floor).
        methods: localizers flown in the loop (and compared offline).
        tension_n: reel tension of the main (Table I) run [N], constant-tension reel mode
            (``ugv`` setup; the ground station's reel runs in length mode).
        sweep_tensions_n: reel tensions of the sweep [N]; empty = no sweep.
        points: number of grid targets (None = all 24); spread over the tether lengths.
        sweep_points: targets per sweep tension (None = same as ``points``).
        seed: sim noise seed.
        trial: timing and tolerances (hover 5 s after settling, as the paper).
        corrector: the set-point correction loop closed on the estimate.
        grid: the target grid.
        park_margin_m: the grid stays this far inside the world's walls [m].
        nav: ``position`` (set point corrected on the estimate) or ``tether`` (the paper's Eq. 21
            loops on length, elevation and azimuth of the estimate); None (default) = ``tether``
            for the ground station, ``position`` for the UGV.
        tether_nav: the Eq. 21 loops' gains (``tether`` mode).
    """

    setup: str = DEFAULT_SETUP
    methods: tuple[str, ...] = METHODS
    tension_n: float = DEFAULT_TENSION_N
    sweep_tensions_n: tuple[float, ...] = DEFAULT_SWEEP_N
    points: int | None = None
    sweep_points: int | None = None
    seed: int = 0
    trial: TrialSettings = field(default_factory=TrialSettings)
    corrector: SetpointCorrectorParams = field(default_factory=lambda: SetpointCorrectorParams(
        kp=0.0, ki=DEFAULT_KI, max_correction=1.5, margin=0.1, max_rate=DEFAULT_MAX_RATE_M_S))
    grid: GridSpec = field(default_factory=GridSpec)
    park_margin_m: float = 0.15
    nav: str | None = None
    tether_nav: TetherNavParams = field(default_factory=lambda: TetherNavParams(
        horizontal_tension=DEFAULT_NAV_TENSION_N,
        length_gains=PIDGains(kp=0.0, ki=0.4, out_min=-1.5, out_max=1.5),
        elevation_gains=PIDGains(kp=0.0, ki=0.4, out_min=-0.6, out_max=0.6),
        azimuth_gains=PIDGains(kp=0.0, ki=0.4, out_min=-0.6, out_max=0.6)))

    def __post_init__(self) -> None:
        if self.setup not in SETUPS:
            raise ValueError(f"setup must be one of {SETUPS}, got {self.setup!r}")
        if self.nav is None:
            object.__setattr__(self, "nav", "tether" if self.setup == "ground_station" else "position")
        if self.nav not in NAV_MODES:
            raise ValueError(f"nav must be one of {NAV_MODES}, got {self.nav!r}")
        bad = [m for m in self.methods if m not in METHODS]
        if bad or not self.methods:
            raise ValueError(f"methods must be a non-empty subset of {METHODS}, got {self.methods}")
        for t in (self.tension_n, *self.sweep_tensions_n):
            if not (math.isfinite(t) and t > 0):
                raise ValueError(f"tensions must be finite and > 0 N, got {t!r}")

    @property
    def reel_mode(self) -> str:
        """``length`` (ground station: each method's model arc length) or ``tension`` (UGV)."""
        return "length" if self.setup == "ground_station" else "tension"


def _nanmin(values: list[float]) -> float:
    arr = np.asarray([v for v in values if v is not None], float)
    arr = arr[np.isfinite(arr)]
    return float(arr.min()) if arr.size else math.nan


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return f if math.isfinite(f) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


@dataclass(frozen=True)
class FlightSpec:
    """One flight of the experiment, the unit a cluster runs: ``method`` (a localizer, or ``truth``
    for the sweep) flies the main grid (``sweep`` False) or the sweep's targets at ``tension_n`` [N]."""

    method: str
    tension_n: float
    sweep: bool = False

    @property
    def key(self) -> str:
        """Unique name of the flight (Dask key)."""
        return f"flight-{'sweep' if self.sweep else 'main'}-{self.method}-{self.tension_n:g}N"

    def points(self, config: "ExperimentConfig") -> int | None:
        """How many grid targets this flight flies (None = all): ``config.points`` on the main
        grid, ``config.sweep_points`` (default: the same) in the sweep."""
        if not self.sweep or config.sweep_points is None:
            return config.points
        return config.sweep_points


def flight_specs(config: ExperimentConfig) -> list[FlightSpec]:
    """The experiment's flights in serial order: each method on the main grid, then the sweep."""
    return ([FlightSpec(m, float(config.tension_n)) for m in config.methods]
            + [FlightSpec(TRUTH, float(t), sweep=True) for t in config.sweep_tensions_n])


def fly_flight(spec: FlightSpec, config: ExperimentConfig, make_sim: SimFactory, estimate_fn: EstimateFn,
               targets_reel: np.ndarray, *, localizer_params: Any = None, localizer_noise: Any = None,
               floor_z: float | None = None, progress: Callable[[str], None] | None = None) -> list[dict]:
    """Fly one :class:`FlightSpec` on a fresh simulator (seeded by ``config.seed``); its trial records
    as dicts. The same flight gives the same records in any process and order."""
    idx = select_points(targets_reel, spec.points(config))
    offline_methods = tuple(config.methods) + ((CATENARY_LEAN,) if "catenary" in config.methods else ())
    recs = fly_grid(make_sim, spec.method, targets_reel, idx, estimate_fn, tension=spec.tension_n,
                    seed=config.seed, corrector=config.corrector, settings=config.trial,
                    localizer_params=localizer_params, localizer_noise=localizer_noise,
                    offline_methods=offline_methods, progress=progress, nav=config.nav,
                    tether_nav=config.tether_nav, floor_z=floor_z,
                    **({} if spec.sweep else {"reel_mode": config.reel_mode}))
    return [r.to_dict() for r in recs]


#: sim and control per control step [s], the localizer apart; a scheduling hint only (a straight
#: flight's wall time over its control steps on the 2-core CI machine: 3.7 s over about 4,600 steps)
SIM_STEP_COST_S = 0.8e-3
#: noisy synthetic readings per target on which :func:`flight_cost_hints` times a localizer
COST_PROBE_READINGS = 4


def flight_cost_hints(specs: list[FlightSpec], config: ExperimentConfig, estimate_fn: EstimateFn,
                      targets_reel: np.ndarray, *, localizer_params: Any = None, localizer_noise: Any = None,
                      floor_z: float | None = None) -> list[float]:
    """Expected run time of each flight, in seconds per control step times targets, so that a
    cluster starts the longest first (:meth:`marsupial_core.distributed.TaskRunner.map`'s ``costs``).
    It orders the work only; no result depends on it.

    Every flight runs about the same number of control steps per target; what differs between the
    methods is the localizer called at each step (the catenary's tension posterior at low tension
    is the expensive one). Its time per call is measured here, on noisy synthetic readings at the
    flight's targets: horizontal tension the reel's (``ugv`` setup, sweep) or, the reel driven to
    the model's arc (``ground_station``), the one that leaves the tether level at the reel. ``truth`` flights cost the sim and control only (``SIM_STEP_COST_S``).
    """
    per_call: dict[tuple, float] = {}
    hints = []
    for spec in specs:
        idx = np.asarray(select_points(targets_reel, spec.points(config)), int)
        pts = targets_reel[idx]
        if spec.sweep or config.reel_mode == "tension":
            h = np.full(len(pts), spec.tension_n)
        else:   # the reel driven to the model's arc: the tether leaves the reel level (Sec. IV-C)
            h = level_at_reel_tension(pts, _weight_per_length(localizer_params))
        key = (spec.method, tuple(np.round(h, 6)), tuple(idx))
        if key not in per_call:
            per_call[key] = 0.0 if spec.method == TRUTH else _localizer_seconds_per_call(
                spec.method, estimate_fn, pts, h, localizer_params, localizer_noise, floor_z)
        hints.append(len(idx) * (SIM_STEP_COST_S + per_call[key]))
    return hints


def _weight_per_length(params: Any) -> float:
    from tether_localizer.params import LocalizerParams

    return float((params or LocalizerParams()).weight_per_length)


def level_at_reel_tension(targets_reel: np.ndarray, weight_per_length: float) -> np.ndarray:
    """Horizontal tension [N] of the catenary through each target (reel frame [m]) whose vertex is
    at the reel, ``H = a w`` (:func:`~marsupial.navigation.tether_nav.vertex_catenary_parameter`,
    ``w`` the tether's weight per length [N/m]); NaN for targets at or below the reel or straight
    above it."""
    return np.asarray([vertex_catenary_parameter(math.hypot(p[0], p[1]), p[2]) * weight_per_length
                       for p in np.asarray(targets_reel, float).reshape(-1, 3)])


def _localizer_seconds_per_call(method: str, estimate_fn: EstimateFn, targets: np.ndarray, h_tension: np.ndarray,
                                params: Any, noise: Any, floor_z: float | None) -> float:
    """Mean wall time [s] of one ``estimate_fn`` call (one reading, as in the loop) on noisy
    readings of a UAV at ``targets`` (reel frame [m]) with horizontal tensions ``h_tension`` [N]
    (one per target)."""
    from tether_localizer.params import LocalizerParams, SensorNoise
    from tether_localizer.synthetic import add_noise, readings_from_geometry

    pts = np.repeat(np.asarray(targets, float).reshape(-1, 3), COST_PROBE_READINGS, axis=0)
    h = np.repeat(np.asarray(h_tension, float).reshape(-1), COST_PROBE_READINGS)
    span = np.hypot(pts[:, 0], pts[:, 1])
    ok = (span > 1e-6) & np.isfinite(span) & np.isfinite(h) & (h > 0)
    if not ok.any():
        return 0.0
    pts, span, h = pts[ok], span[ok], h[ok]
    exact = readings_from_geometry(span, pts[:, 2], np.arctan2(pts[:, 1], pts[:, 0]), h,
                                   params or LocalizerParams(), floor_z=floor_z)
    r = add_noise(exact, noise or SensorNoise(), np.random.default_rng(0))
    calls = [(float(r.length[i]), float(r.elevation[i]), float(r.azimuth[i]), r.quat[i], float(r.tension[i]))
             for i in range(len(r.length))]

    def call(c):
        try:
            estimate_fn(method, c[0], c[1], c[2], c[3], tension=c[4], params=params, noise=noise, floor_z=floor_z)
        except Exception:  # a hint: a reading the localizer refuses costs what it cost
            pass

    call(calls[0])                      # first call: imports and caches
    t0 = time.perf_counter()
    for c in calls:
        call(c)
    return (time.perf_counter() - t0) / len(calls)


#: ``fly_all(specs) -> [records of each spec]``: runs the flights (serially, or on a cluster)
FlightsRunner = Callable[[list[FlightSpec]], list[list[dict]]]


def run_experiment(config: ExperimentConfig, make_sim: SimFactory, estimate_fn: EstimateFn,
                   targets_reel: np.ndarray, *, localizer_params: Any = None, localizer_noise: Any = None,
                   setup: dict | None = None, floor_z: float | None = None,
                   progress: Callable[[str], None] | None = None, fly_all: FlightsRunner | None = None) -> dict:
    """Run the whole experiment and return the result dictionary (JSON-able, NaN as None).

    Args:
        config: experiment options.
        make_sim: ``make_sim(tension [N], seed) -> SimHandle`` (a fresh parked-UGV studio sim).
        estimate_fn: the localizer's ``estimate`` function.
        targets_reel: the full grid ``(N, 3)`` in the reel frame [m] (see ``grid.grid_targets``).
        localizer_params: ``LocalizerParams`` matching the simulated UAV and tether.
        localizer_noise: ``SensorNoise`` matching the simulated sensors.
        setup: free-form description of the setup (park pose, reel height, sim settings) to keep
            in the result (``name`` is set to ``config.setup``).
        floor_z: the floor's height in the reel frame [m] passed to the estimator (0.0 for a reel
            on the floor, minus the reel's height above it on the UGV; None = no floor).
        progress: called with one line per trial.
        fly_all: runs the flights of :func:`flight_specs` and returns their records in the same order
            (e.g. on Dask, :func:`marsupial.paper_experiment.sim_adapter.run_paper_grid`); default:
            :func:`fly_flight` in this process, one after the other.
    """
    t_start = time.monotonic()
    idx = select_points(targets_reel, config.points)
    offline_methods = tuple(config.methods) + ((CATENARY_LEAN,) if "catenary" in config.methods else ())
    specs = flight_specs(config)
    if fly_all is None:
        flown = [fly_flight(spec, config, make_sim, estimate_fn, targets_reel, localizer_params=localizer_params,
                            localizer_noise=localizer_noise, floor_z=floor_z, progress=progress) for spec in specs]
    else:
        flown = fly_all(specs)
    trials: list[dict] = []
    methods_out: dict[str, dict] = {}
    for spec, dicts in zip(specs, flown):
        if spec.sweep:
            continue
        trials.extend(dicts)
        methods_out[spec.method] = summarize_closed_loop(dicts)

    offline_main = summarize_offline(trials, offline_methods)
    offline_by_flight = {flown: {m: v["loc_err_mean_m"] for m, v in summarize_offline(
        [t for t in trials if t["method"] == flown], offline_methods).items()} for flown in config.methods}
    for m in config.methods:
        methods_out[m]["offline_loc_err_mean_m"] = offline_main[m]["loc_err_mean_m"]
        methods_out[m]["offline_loc_err_max_m"] = offline_main[m]["loc_err_max_m"]

    sweep: list[dict] = []
    for spec, dicts in zip(specs, flown):
        if not spec.sweep:
            continue
        tension = spec.tension_n
        trials.extend(dicts)
        entry = {"tension_n": tension, "n_trials": len(dicts),
                 "n_failed": sum(1 for d in dicts if d["failed"]),
                 "tether_length_mean_m": float(np.nanmean([d["tether_length_m"] for d in dicts]))
                 if dicts else math.nan,
                 "tether_lowest_min_m": _nanmin([d.get("tether_lowest_m", math.nan) for d in dicts]),
                 "floor_contact_trials": sum(1 for d in dicts if (d.get("floor_contact_fraction") or 0) > 0),
                 "tether_on_floor_mean_m": float(np.nanmean([d.get("tether_on_floor_m") if d.get("tether_on_floor_m")
                                                             is not None else math.nan for d in dicts]))
                 if dicts and any(d.get("tether_on_floor_m") is not None and math.isfinite(d["tether_on_floor_m"])
                                  for d in dicts) else math.nan,
                 "offline": summarize_offline(dicts, offline_methods)}
        sweep.append(entry)

    base = methods_out.get("straight", {}).get("loc_err_mean_m", math.nan)
    improvements = {f"{m}_vs_straight_pct": improvement_pct(base, methods_out[m]["loc_err_mean_m"])
                    for m in config.methods if m != "straight"}
    base_tr = methods_out.get("straight", {}).get("tracking_err_mean_m", math.nan)
    improvements.update({f"{m}_tracking_vs_straight_pct": improvement_pct(base_tr, methods_out[m]["tracking_err_mean_m"])
                         for m in config.methods if m != "straight"})
    off_base = offline_main.get("straight", {}).get("loc_err_mean_m", math.nan)
    improvements.update({f"offline_{m}_vs_straight_pct": improvement_pct(off_base, offline_main[m]["loc_err_mean_m"])
                         for m in config.methods if m != "straight"})
    checks: dict[str, Any] = {}
    if "catenary" in config.methods and "straight" in config.methods:
        cut = improvements.get("catenary_vs_straight_pct", math.nan)
        checks["catenary_loc_cut_vs_straight_pct"] = cut
        checks["catenary_loc_cut_ge_80pct"] = bool(cut >= 80.0)
        checks["catenary_cut_ge_60pct"] = bool(cut >= 60.0)
        for metric in ("tracking_err_mean_m", "loc_err_mean_m"):
            vals = {m: methods_out[m][metric] for m in config.methods}
            cat = vals["catenary"]
            others = [v for m, v in vals.items() if m != "catenary"]
            checks[f"catenary_lowest_{metric.replace('_mean_m', '')}"] = bool(
                math.isfinite(cat) and all(not math.isfinite(v) or cat < v for v in others))
        worst = -math.inf
        for e in sweep:
            c = e["offline"]["catenary"]["loc_err_mean_m"]
            s = e["offline"]["straight"]["loc_err_mean_m"]
            if math.isfinite(c) and math.isfinite(s):
                worst = max(worst, c - s)
        checks["catenary_minus_straight_worst_in_sweep_m"] = worst if math.isfinite(worst) else math.nan
        checks["catenary_never_worse_than_straight_by_1cm"] = bool(math.isfinite(worst) and worst <= 0.01) \
            if sweep else None

    setup_out = {"name": config.setup, "reel_mode": config.reel_mode, "nav": config.nav, "floor_z_m": floor_z}
    setup_out.update({k: v for k, v in (setup or {}).items() if k != "name"})
    cfg_out = asdict(config)
    cfg_out["nav"] = config.nav
    result = {
        "experiment": "paper-grid",
        "in_process": True,
        "config": cfg_out,
        "setup": setup_out,
        "paper_table_i": PAPER_TABLE_I,
        "methods": methods_out,
        "offline": offline_main,
        "offline_by_flight": offline_by_flight,
        "improvement": improvements,
        "sweep": sweep,
        "checks": checks,
        "targets_reel": targets_reel.tolist(),
        "selected_indices": idx.tolist(),
        "trials": trials,
        "wall_time_s": time.monotonic() - t_start,
    }
    return _jsonable(result)
