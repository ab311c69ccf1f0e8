"""The trial loop of the paper-grid experiment: fly each target on a localizer, hover, measure.

In-process and deterministic: the simulator and the controller are stepped directly in Python (no
ROS, no DDS), one control period per ``step()``. The UAV's own position controller (inside the sim)
flies to a set point; the set point comes from the *localizer's estimate* mapped into ``map``:
:class:`~marsupial.navigation.SetpointCorrector` (``nav="position"``) or the paper's Eq. 21 loops,
:class:`~marsupial.navigation.tether_nav.TetherNavigator` (``nav="tether"``). The reel holds a
constant tension (``reel_mode="tension"``, the UGV setup) or pays out the arc length of the
flying method's own model (``reel_mode="length"``, the ground station: see ``reel_length.py``).
A biased localizer leaves the UAV off its target by about its own bias: the tracking error
(true hover against the target), exactly what Table I of the paper measures.

The simulator is reached through :class:`SimHandle` (see ``sim_adapter.py`` for the PyBullet one);
anything with that interface works, which is how the tests drive the loop with a stand-in.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any, Protocol

import numpy as np

from marsupial.navigation.position_mode import SetpointCorrector, SetpointCorrectorParams
from marsupial.navigation.tether_nav import TetherNavigator, TetherNavParams
from marsupial.paper_experiment.reel_length import (ARC_MODEL_FOR_METHOD, model_arc_length,
                                                    paper_arc_length_from_reading)

log = logging.getLogger(__name__)

METHODS: tuple[str, ...] = ("straight", "paper", "catenary")
#: the pseudo-method that flies on ground truth (tension sweep: the estimators are then compared
#: offline on the recorded stream, uncoupled from how well each one flies)
TRUTH = "truth"


@dataclass(frozen=True)
class Reading:
    """One sensor frame as the localizer needs it.

    Attributes:
        stamp: sim time [s].
        length: paid-out tether length [m].
        elevation: tether elevation at the UAV, reel frame [rad].
        azimuth: tether azimuth, reel frame [rad].
        quat_xyzw: UAV attitude quaternion (x, y, z, w) in ``map``.
        tension: reel tension [N] (NaN when the reel does not measure it).
    """

    stamp: float
    length: float
    elevation: float
    azimuth: float
    quat_xyzw: tuple[float, float, float, float]
    tension: float


class SimHandle(Protocol):
    """What the experiment needs from a simulator (one control period per ``step``).

    Optional: ``command_reel_length(length)`` (the ground-station setup's length-mode reel) and
    ``tether_floor_state() -> (lowest tether height above the floor [m], tether lying on the floor [m])``
    (recorded when present).
    """

    bounds_min: np.ndarray
    bounds_max: np.ndarray

    @property
    def time(self) -> float: ...
    def step(self) -> None: ...
    def reading(self) -> Reading: ...
    def uav_truth(self) -> np.ndarray: ...
    def reel_pose(self) -> tuple[np.ndarray, np.ndarray]: ...
    def command_uav(self, position_map: np.ndarray, velocity_map: np.ndarray) -> None: ...
    def command_reel_tension(self, tension: float) -> None: ...
    def close(self) -> None: ...


#: offline-only variant: the general catenary given no reel tension (lean-angle tension only),
#: to show what the measured reel tension is worth
CATENARY_LEAN = "catenary_lean"

#: navigation modes: ``position`` (set point corrected on the estimate) or ``tether`` (Eq. 21)
NAV_MODES: tuple[str, ...] = ("position", "tether")
#: reel modes of a closed-loop flight: ``tension`` (constant-tension reel, the UGV setup) or
#: ``length`` (driven to each method's model arc length, the ground-station setup)
REEL_MODES: tuple[str, ...] = ("tension", "length")
#: time constant of the low-pass on the ``paper`` method's measured Eq. 18 arc length [s] (the
#: lean-angle tension it comes from is noisy; the reel cannot follow faster anyway)
PAPER_ARC_FILTER_TAU_S = 1.0

#: ``make_sim(tension [N], seed) -> SimHandle``
SimFactory = Callable[[float, int], SimHandle]
#: the localizer's ``estimate(method, length, elevation, azimuth, quat_xyzw, tension=, params=, noise=)``
EstimateFn = Callable[..., Any]


@dataclass(frozen=True)
class TrialSettings:
    """Timing and tolerances of one trial.

    Attributes:
        hover_s: hover recorded after settling [s] (paper: 5 s).
        settle_min_s: shortest time before a trial may count as settled [s].
        settle_max_s: give up settling after this long [s]; the trial then counts as failed
            ("did not settle") but its hover is still recorded and reported.
        settle_window_s: the estimate's mean over this window must sit within ``settle_tol_m``
            of the target [s].
        settle_tol_m: settle tolerance on the windowed mean estimate [m].
        min_valid_fraction: share of hover samples with a finite estimate below which the
            trial fails (``estimate diverged``).
        max_clamped_fraction: share of hover samples with the set point on the world bound
            above which the trial fails (``set point clamped``).
        restart_distance_m: after a failed trial with the UAV this far from its target [m], the
            sim is rebuilt before the next trial.
        transit_max_s: longest flight to a target with the rate-limited set point [s] (settling
            is timed from the arrival).
    """

    hover_s: float = 5.0
    settle_min_s: float = 5.0
    settle_max_s: float = 15.0
    settle_window_s: float = 1.0
    settle_tol_m: float = 0.02
    min_valid_fraction: float = 0.5
    max_clamped_fraction: float = 0.2
    restart_distance_m: float = 0.75
    transit_max_s: float = 20.0


@dataclass
class TrialRecord:
    """Everything measured in one trial (JSON-able via :meth:`to_dict`)."""

    method: str
    tension_n: float
    index: int
    target_reel: list[float]
    target_map: list[float]
    failed: bool = False
    reason: str = ""
    settled: bool = False
    settle_time_s: float = math.nan
    transit_time_s: float = math.nan
    n_samples: int = 0
    valid_fraction: float = math.nan
    clamped_fraction: float = math.nan
    tether_length_m: float = math.nan
    reel_length_cmd_m: float = math.nan
    reel_tension_n: float = math.nan
    tether_lowest_m: float = math.nan
    floor_contact_fraction: float = math.nan
    tether_on_floor_m: float = math.nan
    truth_mean: list[float] = field(default_factory=lambda: [math.nan] * 3)
    estimate_mean: list[float] = field(default_factory=lambda: [math.nan] * 3)
    loc_err_m: float = math.nan
    hover_err_m: float = math.nan
    tracking_err_m: float = math.nan
    hover_std_m: float = math.nan
    status_counts: dict[str, int] = field(default_factory=dict)
    offline_loc_err_m: dict[str, float] = field(default_factory=dict)
    offline_status: dict[str, str] = field(default_factory=dict)

    def to_dict(self) -> dict:
        """Plain dict with NaN kept as NaN (the JSON writer turns it into null)."""
        return asdict(self)


def _status_words(est: Any) -> list[str]:
    words = est.status_words()
    return [words] if isinstance(words, str) else list(words)


class Flight:
    """One simulator flying targets in sequence with one localizer in the loop."""

    def __init__(self, sim: SimHandle, method: str, estimate_fn: EstimateFn, *, tension: float,
                 corrector: SetpointCorrectorParams, localizer_params: Any = None,
                 localizer_noise: Any = None, settings: TrialSettings | None = None,
                 nav: str = "position", tether_nav: TetherNavParams | None = None,
                 reel_mode: str = "tension", floor_z: float | None = None) -> None:
        if reel_mode not in REEL_MODES:
            raise ValueError(f"reel_mode must be one of {REEL_MODES}, got {reel_mode!r}")
        if method not in METHODS + (TRUTH,):
            raise ValueError(f"method must be one of {METHODS + (TRUTH,)}, got {method!r}")
        if nav not in NAV_MODES:
            raise ValueError(f"nav must be one of {NAV_MODES}, got {nav!r}")
        # ground truth always flies in position mode (it is the reference, not a navigator test)
        self.nav = nav if method != TRUTH else "position"
        self.sim = sim
        self.method = method
        self.estimate_fn = estimate_fn
        self.tension = tension
        self.localizer_params = localizer_params
        self.localizer_noise = localizer_noise
        self.settings = settings or TrialSettings()
        bounds = SetpointCorrectorParams(
            kp=corrector.kp, ki=corrector.ki, max_correction=corrector.max_correction,
            bounds_min=tuple(float(v) for v in sim.bounds_min),
            bounds_max=tuple(float(v) for v in sim.bounds_max),
            margin=corrector.margin, max_dt=corrector.max_dt, max_rate=corrector.max_rate)
        self.corrector = SetpointCorrector(bounds)
        # tether mode: the Eq. 21 loops make the set point; a corrector without gains only
        # clamps it to the world and limits its rate
        from dataclasses import replace

        # ground truth flies in position mode on a constant-tension reel (the sweep), so a
        # length-mode reel is only ever driven for a localizer
        self.reel_mode = reel_mode if method != TRUTH else "tension"
        self.floor_z = floor_z
        nav_params = tether_nav or TetherNavParams()
        if self.reel_mode == "length":
            # the reel pays out the arc length of the method's own model for the target; the loops
            # move the UAV's set point (Eq. 21)
            nav_params = replace(nav_params, arc_model=ARC_MODEL_FOR_METHOD[method], length_from="target")
        self.tether_nav = TetherNavigator(nav_params)
        self.limiter = SetpointCorrector(replace(bounds, kp=0.0, ki=0.0))
        #: UAV centre minus tether attachment point in ``map`` for a level UAV [m] (the sim's
        #: ``attach_offset_map``; zero for a stand-in without one)
        self.setpoint_offset = np.asarray(getattr(sim, "attach_offset_map", np.zeros(3)), float)
        self._paper_arc: float | None = None
        self._paper_arc_stamp: float | None = None
        if self.reel_mode == "tension":
            self.sim.command_reel_tension(tension)

    def _estimate_map(self, r: Reading, reel_p: np.ndarray, reel_R: np.ndarray) -> tuple[np.ndarray, str]:
        if self.method == TRUTH:
            return self.sim.uav_truth(), "ok"
        try:
            est = self.estimate_fn(self.method, r.length, r.elevation, r.azimuth,
                                 np.asarray(r.quat_xyzw, float),
                                 tension=None if not math.isfinite(r.tension) else r.tension,
                                 params=self.localizer_params, noise=self.localizer_noise,
                                 floor_z=self.floor_z)
            pos = np.asarray(est.position, float).reshape(3)
            word = _status_words(est)[0]
        except Exception as exc:  # a localizer bug must not end the experiment
            log.warning("estimator %s raised %s", self.method, exc)
            return np.full(3, np.nan), f"exception: {type(exc).__name__}"
        if not np.all(np.isfinite(pos)):
            return np.full(3, np.nan), word
        return reel_p + reel_R @ pos, word

    def _measured_paper_arc(self, r: Reading) -> float:
        """Eq. 18's ``S`` from the reading, low-passed (``PAPER_ARC_FILTER_TAU_S``); NaN until the
        first valid one."""
        s = paper_arc_length_from_reading(r.elevation, r.azimuth, r.quat_xyzw, self.localizer_params)
        if math.isfinite(s):
            if self._paper_arc is None or self._paper_arc_stamp is None:
                self._paper_arc = s
            else:
                dt = max(0.0, r.stamp - self._paper_arc_stamp)
                alpha = dt / (PAPER_ARC_FILTER_TAU_S + dt)
                self._paper_arc += alpha * (s - self._paper_arc)
            self._paper_arc_stamp = r.stamp
        return self._paper_arc if self._paper_arc is not None else math.nan

    def fly(self, index: int, target_reel: np.ndarray) -> tuple[TrialRecord, dict[str, np.ndarray]]:
        """Fly to one target (reel frame [m]), settle, hover; return the record and the stream.

        The stream (hover window only) holds the sensor readings and the ground truth, for the
        offline comparison of all estimators on identical data.
        """
        st = self.settings
        sim = self.sim
        reel_p, reel_R = sim.reel_pose()
        target_map = reel_p + reel_R @ np.asarray(target_reel, float)
        rec = TrialRecord(self.method, self.tension, index, [float(v) for v in target_reel],
                          [float(v) for v in target_map])
        self.corrector.reset()
        t0 = sim.time
        window: list[tuple[float, np.ndarray]] = []
        settled_at = math.nan

        state = {"moving": True, "length_cmd": math.nan}
        target_reel = np.asarray(target_reel, float)
        length_mode = self.reel_mode == "length"

        def control(record: bool) -> tuple[Reading, np.ndarray, str, bool]:
            r = sim.reading()
            est_map, word = self._estimate_map(r, reel_p, reel_R)
            ctl = self.corrector if self.nav == "position" else self.limiter
            if not ctl.has_setpoint:
                # a length-mode reel starts slack (the sim's initial length), where no estimate
                # means much: the loop then starts from where the UAV was placed, hovering
                start = est_map if np.all(np.isfinite(est_map)) and not length_mode else sim.uav_truth()
                ctl.start_from(start + (self.setpoint_offset if self.nav == "tether" else 0.0))
            measured_arc = self._measured_paper_arc(r) if length_mode and self.method == "paper" else None
            if self.nav == "position":
                # TRUTH flies the same loop closed on ground truth (it also absorbs the offset
                # between the UAV's centre of mass, which its controller flies, and the tether end)
                cmd = self.corrector.update(r.stamp, target_map, est_map)
                if length_mode:
                    length = measured_arc if self.method == "paper" else model_arc_length(
                        self.method, target_reel, self.tether_nav.params.horizontal_tension)
                    if length is not None and math.isfinite(length):
                        state["length_cmd"] = length
            else:
                est_reel = reel_R.T @ (est_map - reel_p)
                if state["moving"]:           # in transit: hold the loops (no wind-up)
                    est_reel = np.full(3, np.nan)
                nav = self.tether_nav.update(r.stamp, target_reel, est_reel, arc_length=measured_arc)
                # the loops place the tether's attachment point; the UAV's controller flies its centre
                sp = reel_p + reel_R @ nav.setpoint_reel + self.setpoint_offset
                cmd = self.limiter.update(r.stamp, sp, sp)
                state["length_cmd"] = nav.reel_length_cmd
            if length_mode and math.isfinite(state["length_cmd"]):
                sim.command_reel_length(state["length_cmd"])
            state["moving"] = cmd.moving
            sim.command_uav(cmd.setpoint, cmd.velocity)
            sim.step()
            return r, est_map, word, cmd.clamped

        # transit (rate-limited set point), then settle
        t_arrive = None
        while sim.time - t0 < st.transit_max_s + st.settle_max_s:
            r, est_map, _, _ = control(False)
            if t_arrive is None:
                if state["moving"] and sim.time - t0 < st.transit_max_s:
                    continue
                t_arrive = sim.time
            if sim.time - t_arrive >= st.settle_max_s:
                break
            window.append((r.stamp, est_map))
            while window and window[0][0] < r.stamp - st.settle_window_s:
                window.pop(0)
            if sim.time - t_arrive >= st.settle_min_s and len(window) > 1:
                est_w = np.array([e for _, e in window])
                if np.all(np.isfinite(est_w)) and np.linalg.norm(est_w.mean(axis=0) - target_map) < st.settle_tol_m:
                    settled_at = sim.time - t_arrive
                    break
        rec.settled = math.isfinite(settled_at)
        rec.settle_time_s = settled_at if rec.settled else st.settle_max_s
        rec.transit_time_s = (t_arrive if t_arrive is not None else sim.time) - t0

        # hover
        stream: dict[str, list] = {k: [] for k in ("stamp", "length", "elevation", "azimuth", "quat",
                                                    "tension", "truth", "estimate", "clamped", "length_cmd",
                                                    "lowest", "on_floor")}
        floor_state = getattr(sim, "tether_floor_state", None)
        words: dict[str, int] = {}
        t1 = sim.time
        while sim.time - t1 < st.hover_s - 1e-9:
            r, est_map, word, clamped = control(True)
            stream["stamp"].append(r.stamp)
            stream["length"].append(r.length)
            stream["elevation"].append(r.elevation)
            stream["azimuth"].append(r.azimuth)
            stream["quat"].append(r.quat_xyzw)
            stream["tension"].append(r.tension)
            stream["truth"].append(sim.uav_truth())
            stream["estimate"].append(est_map)
            stream["clamped"].append(clamped)
            stream["length_cmd"].append(state["length_cmd"])
            lowest, on_floor = floor_state() if floor_state is not None else (math.nan, math.nan)
            stream["lowest"].append(lowest)
            stream["on_floor"].append(on_floor)
            words[word] = words.get(word, 0) + 1
        arrays = {k: np.asarray(v, dtype=float) for k, v in stream.items()}
        arrays["reel_p"], arrays["reel_R"] = reel_p, reel_R
        arrays["target_map"] = target_map
        self._score(rec, arrays, words)
        return rec, arrays

    def _score(self, rec: TrialRecord, s: dict[str, np.ndarray], words: dict[str, int]) -> None:
        st = self.settings
        n = len(s["stamp"])
        rec.n_samples = n
        rec.status_counts = words
        if n == 0:
            rec.failed, rec.reason = True, "no hover samples"
            return
        truth, est = s["truth"], s["estimate"]
        valid = np.all(np.isfinite(est), axis=1)
        rec.valid_fraction = float(valid.mean())
        rec.clamped_fraction = float(s["clamped"].mean())
        rec.tether_length_m = float(np.nanmean(s["length"]))
        rec.reel_tension_n = float(np.nanmean(s["tension"])) if np.any(np.isfinite(s["tension"])) else math.nan
        if np.any(np.isfinite(s["length_cmd"])):
            rec.reel_length_cmd_m = float(np.nanmean(s["length_cmd"]))
        if np.any(np.isfinite(s["lowest"])):
            rec.tether_lowest_m = float(np.nanmin(s["lowest"]))
            on = s["on_floor"][np.isfinite(s["on_floor"])]
            rec.floor_contact_fraction = float(np.mean(on > 0)) if on.size else math.nan
            rec.tether_on_floor_m = float(np.mean(on)) if on.size else math.nan
        truth_mean = truth.mean(axis=0)
        rec.truth_mean = truth_mean.tolist()
        rec.hover_err_m = float(np.linalg.norm(truth_mean - s["target_map"]))
        rec.tracking_err_m = rec.hover_err_m        # the paper's Table I metric: true hover vs target
        rec.hover_std_m = float(np.sqrt(np.mean(np.sum((truth - truth_mean) ** 2, axis=1))))
        if valid.any():
            est_mean = est[valid].mean(axis=0)
            rec.estimate_mean = est_mean.tolist()
            rec.loc_err_m = float(np.linalg.norm(est_mean - truth[valid].mean(axis=0)))
        reasons = []
        if rec.valid_fraction < st.min_valid_fraction:
            common = max(words, key=words.get) if words else "?"
            reasons.append(f"estimate diverged: finite in {rec.valid_fraction:.0%} of the hover (status {common})")
        if rec.clamped_fraction > st.max_clamped_fraction:
            reasons.append(f"set point clamped at the world bounds in {rec.clamped_fraction:.0%} of the hover")
        lo, hi = self.sim.bounds_min, self.sim.bounds_max
        if np.any(truth < lo - 0.05) or np.any(truth > hi + 0.05):
            reasons.append("UAV left the world bounds")
        if not rec.settled:
            reasons.append(f"did not settle within {st.settle_max_s:g} s")
        if reasons:
            rec.failed, rec.reason = True, "; ".join(reasons)


def offline_errors(stream: dict[str, np.ndarray], estimate_fn: EstimateFn, methods: tuple[str, ...],
                   localizer_params: Any = None, localizer_noise: Any = None,
                   floor_z: float | None = None) -> tuple[dict[str, float], dict[str, str]]:
    """Run every estimator on one trial's recorded hover stream (vectorized).

    Returns ``({method: localization error [m]}, {method: most common status word})``; the error is
    ``|mean(estimate) − mean(truth)|`` over the samples where the estimate is finite (NaN if none).
    """
    errs: dict[str, float] = {}
    stat: dict[str, str] = {}
    if len(stream["stamp"]) == 0:
        return {m: math.nan for m in methods}, {m: "no samples" for m in methods}
    tension = stream["tension"]
    tension_arg = tension if np.all(np.isfinite(tension)) else None
    for m in methods:
        try:
            real = "catenary" if m == CATENARY_LEAN else m
            est = estimate_fn(real, stream["length"], stream["elevation"], stream["azimuth"],
                              stream["quat"], tension=None if m == CATENARY_LEAN else tension_arg,
                              params=localizer_params, noise=localizer_noise, floor_z=floor_z)
            pos = np.asarray(est.position, float).reshape(-1, 3)
            words = _status_words(est)
        except Exception as exc:
            log.warning("offline %s raised %s", m, exc)
            errs[m], stat[m] = math.nan, f"exception: {type(exc).__name__}"
            continue
        pos_map = stream["reel_p"] + pos @ stream["reel_R"].T
        valid = np.all(np.isfinite(pos_map), axis=1)
        counts: dict[str, int] = {}
        for w in words:
            counts[w] = counts.get(w, 0) + 1
        stat[m] = max(counts, key=counts.get) if counts else "?"
        if valid.any():
            errs[m] = float(np.linalg.norm(pos_map[valid].mean(axis=0) - stream["truth"][valid].mean(axis=0)))
        else:
            errs[m] = math.nan
    return errs, stat


def fly_grid(make_sim: SimFactory, method: str, targets_reel: np.ndarray, indices: np.ndarray,
             estimate_fn: EstimateFn, *, tension: float, seed: int, corrector: SetpointCorrectorParams,
             settings: TrialSettings, localizer_params: Any = None, localizer_noise: Any = None,
             offline_methods: tuple[str, ...] = METHODS, nav: str = "position",
             tether_nav: TetherNavParams | None = None, reel_mode: str = "tension", floor_z: float | None = None,
             progress: Callable[[str], None] | None = None) -> list[TrialRecord]:
    """Fly the selected grid targets in order with one method; never raises for one bad trial.

    A trial that raises (sim error) or fails with the UAV far off gets a fresh simulator before the
    next one. Each record also carries every estimator's offline error on that trial's stream.
    """
    records: list[TrialRecord] = []
    sim: SimHandle | None = None
    flight: Flight | None = None
    restarts = 0

    def fresh() -> Flight:
        nonlocal sim, restarts
        if sim is not None:
            try:
                sim.close()
            except Exception:  # closing a broken sim is best effort
                pass
        sim = make_sim(tension, seed + 1000 * restarts)
        restarts += 1
        return Flight(sim, method, estimate_fn, tension=tension, corrector=corrector,
                      localizer_params=localizer_params, localizer_noise=localizer_noise, settings=settings,
                      nav=nav, tether_nav=tether_nav, reel_mode=reel_mode, floor_z=floor_z)

    try:
        for idx in indices:
            target = targets_reel[int(idx)]
            try:
                if flight is None:
                    flight = fresh()
                rec, stream = flight.fly(int(idx), target)
                rec.offline_loc_err_m, rec.offline_status = offline_errors(
                    stream, estimate_fn, offline_methods, localizer_params, localizer_noise, floor_z)
                far = np.linalg.norm(np.asarray(rec.truth_mean) - np.asarray(rec.target_map))
                if rec.failed and not (far < settings.restart_distance_m):
                    log.info("trial %s/%d failed far from target (%.2f m): restarting the sim", method, idx, far)
                    flight = None
            except Exception as exc:  # the experiment goes on
                log.warning("trial %s/%d raised %s: %s", method, idx, type(exc).__name__, exc)
                rec = TrialRecord(method, tension, int(idx), [float(v) for v in target], [math.nan] * 3,
                                  failed=True, reason=f"sim error: {type(exc).__name__}: {exc}")
                flight = None
            records.append(rec)
            if progress is not None:
                progress(f"{method} T={tension:g} N target {idx}: "
                         + (f"FAILED ({rec.reason})" if rec.failed else
                            f"loc {rec.loc_err_m:.3f} m, tracking {rec.tracking_err_m:.3f} m"))
    finally:
        if sim is not None:
            try:
                sim.close()
            except Exception:
                pass
    return records
