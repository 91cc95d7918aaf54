"""Results: the frames and the summary of a run, and their writers.

This is the edge where pandas enters; the engine hands over numpy arrays.
"""

from __future__ import annotations

import json
import math
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from fleet.engine.attempts import kept_mask
from fleet.engine.params import Params
from fleet.engine.state import LANDED, FleetState
from fleet.metrics.operations import operations_summary, simultaneous_summary
from fleet.metrics.scoring import (
    array_scores,
    array_summary,
    mean_ci,
    placement_summary,
    sigma_ci,
    wilson,
)
from fleet.scenario import Scenario, scenario_sha256

if TYPE_CHECKING:
    import pandas as pd

LANDING_COLUMNS = (
    "trial", "vehicle", "group", "target_x_m", "target_y_m", "x_m", "y_m",
    "error_x_m", "error_y_m", "error_m", "drop_time_s", "landing_time_s", "descent_time_s",
    "impact_speed_mps", "fixes", "fixes_lost_to_faults", "mean_fix_interval_s", "max_fix_interval_s", "mean_fix_age_s",
    "seafloor_depth_m", "rest_depth_m", "altitude_at_landing_m", "slope_deg", "tilt_deg", "stable", "upright", "legs_deployed", "impact_energy_j",
    "replies_lost", "replies_garbled", "collided", "damaged", "landed",
    "release_x_m", "release_y_m", "estimate_x_m", "estimate_y_m", "knowledge_error_m", "kept", "attempts", "final_error_m",
    "target_slope_deg", "row_offset_x_m", "row_offset_y_m",
)  # fmt: skip
COLLISION_COLUMNS = ("time_s", "trial", "vehicle_a", "vehicle_b", "relative_speed_mps", "phase", "damaged", "obstacle")


#: Summary keys renamed in fleet 0.2 (old -> new): each held the same values as its new name, or, for the
#: replies, a per-trial mean under the name the landings table uses for a per-vehicle count. summary.json
#: keeps the old keys, with a note, until 0.3; in Python, reading one warns and gives the new key's value.
DEPRECATED_KEYS = {
    "radial_rms_m": "radial_rmse_m",
    "mean_error_x_m": "bias_x_m",
    "mean_error_y_m": "bias_y_m",
    "replies_lost": "replies_lost_per_trial",
    "replies_garbled": "replies_garbled_per_trial",
}


class Summary(dict):
    """A run's summary figures; an old key (:data:`DEPRECATED_KEYS`) still reads, with a FutureWarning."""

    def __missing__(self, key):
        new = DEPRECATED_KEYS.get(key)
        if new is None or new not in self:
            raise KeyError(key)
        warnings.warn(f"summary key {key!r} is now {new!r} (the old name goes in fleet 0.3)", FutureWarning,
                      stacklevel=2)  # fmt: skip
        return self[new]

    def with_deprecated(self) -> dict:
        """The figures plus the old keys and a note naming their replacements (for summary.json)."""
        out = dict(self)
        old = {k: v for k, v in DEPRECATED_KEYS.items() if v in self and k not in self}
        out.update({k: self[v] for k, v in old.items()})
        if old:
            out["deprecated_keys"] = {k: f"renamed {v}; kept until fleet 0.3" for k, v in old.items()}
        return out


@dataclass
class Results:
    """Outcome of :func:`fleet.simulate` (or of :func:`fleet.engine.results`).

    Attributes:
        scenario: the validated scenario that ran.
        params: the per-vehicle numbers derived from it.
        state: the final batch state, ``(trials, vehicles)`` arrays.
        seed: the root seed used.
    """

    scenario: Scenario
    params: Params
    state: FleetState
    seed: int
    #: step-by-step frames of the logged trials (see fleet.io.record), or None
    log_trajectories: Any = field(default=None, repr=False)
    log_events: Any = field(default=None, repr=False)
    _landings: Any = field(default=None, repr=False)
    _summary: dict | None = field(default=None, repr=False)

    @property
    def trials(self) -> int:
        return self.state.trials

    def _channel(self, name: str, dtype=np.int64) -> np.ndarray:
        """A channel statistic (n, v); zeros without the shared channel (thesis_hold)."""
        ch = self.state.channel
        return ch.vehicle[name] if ch is not None else np.zeros(self.state.vehicles.status.shape, dtype)

    def _target_slope(self) -> np.ndarray:
        """(n, v) the seafloor's slope (degrees) under each target, where the trial's row sits on the site
        (0 on a flat floor)."""
        hf = self.params.heightfield
        n, v = self.state.trials_shape
        if hf is None:
            return np.zeros((n, v))
        at = self.params.target_m[None, :, :] + self.state.ship.row_offset_m[:, None, :]
        return hf.slope_deg_at(at[..., 0], at[..., 1])

    def _per_vehicle(self) -> dict[str, np.ndarray]:
        """Per-vehicle figures as (trials, vehicles) arrays, shared by landings and summary."""
        s = self.state.vehicles
        # the records are each body's first attempt; its target's retries (fleet.engine.attempts) are counted
        last = self.state.attempt if self.state.attempt is not None else np.zeros(s.depth_m.shape, np.int64)
        tries = self.state.attempt_error_m
        drop = np.broadcast_to(self.params.drop_s, s.depth_m.shape)
        with np.errstate(invalid="ignore", divide="ignore"):
            interval = np.where(s.fixes >= 2, (s.last_fix_s - s.first_fix_s) / (s.fixes - 1), np.nan)
            age = np.where(s.held_s > 0, s.age_sum_s / s.held_s, np.nan)
        landed = s.status == LANDED
        legs = self.params.kernel.vehicles["legs"] & ~s.legs_failed
        hit = np.zeros(s.depth_m.shape, dtype=bool)
        if self.state.contacts:
            trial, a, b = np.array([(c.trial, c.vehicle_a, c.vehicle_b) for c in self.state.contacts]).T
            hit[trial, a] = True
            hit[trial[b >= 0], b[b >= 0]] = True  # b = -1: an obstacle
        n, v = s.depth_m.shape
        release = self.state.release_m
        if release is None:
            release = np.broadcast_to(self.params.kernel.vehicles["release_m"], (n, v, 2))
        estimate = self.state.estimate_m
        if estimate is None:
            estimate = np.full((n, v, 2), np.nan)
        error = np.hypot(*(s.pos_m - self.params.target_m).transpose(2, 0, 1))
        if tries is None:  # one attempt (a stepped loop): its landing error
            tries = np.where(s.status == LANDED, error, np.nan)[None]
        final = np.take_along_axis(tries, last[None], axis=0)[0]
        with np.errstate(invalid="ignore"):
            knowledge = np.where(landed, np.hypot(*(estimate - s.pos_m).transpose(2, 0, 1)), np.nan)
        return {
            "release_m": release,
            "estimate_m": estimate,
            "knowledge_error_m": knowledge,
            "error_m": error,
            # the ship keeps the body it believes closest: by its estimate when it tracks, else as surveyed
            "kept": kept_mask(error if self.state.estimate_m is None else
                              np.hypot(*(estimate - self.params.target_m).transpose(2, 0, 1)),
                              landed, self.scenario.deployment.per_target),  # fmt: skip
            "seafloor_depth_m": np.where(landed, s.floor_depth_m, np.nan),
            "rest_depth_m": np.where(landed, s.depth_m, np.nan),
            "altitude_at_landing_m": np.where(landed, s.floor_depth_m - s.depth_m, np.nan),
            "collided": hit,
            "slope_deg": np.where(landed, s.slope_deg, np.nan),
            "tilt_deg": np.where(landed, s.tilt_deg, np.nan),
            "stable": landed & s.stable,
            # stands on its base, tilted at most the limit
            "upright": landed & s.stable & (s.tilt_deg <= self.scenario.scoring.max_tilt_deg),
            "legs_deployed": landed & legs,
            "impact_energy_j": np.where(landed, s.impact_energy_j, np.nan),
            "target_slope_deg": self._target_slope(),
            "drop_time_s": drop,
            "attempts": last + 1,
            "attempt_error_m": tries,  # (A, n, v): every attempt's errors, the operations' input
            "final_error_m": final,
            "descent_time_s": s.landing_time_s - drop,
            "mean_fix_interval_s": interval,
            "max_fix_interval_s": np.where(s.fixes >= 2, s.max_gap_s, np.nan),
            "mean_fix_age_s": age,
        }

    @property
    def landings(self) -> pd.DataFrame:
        """One row per (trial, vehicle); columns as in ``LANDING_COLUMNS``."""
        if self._landings is None:
            import pandas as pd

            s = self.state.vehicles
            n, v = s.array.shape
            target = np.broadcast_to(self.params.target_m, (n, v, 2))
            err = s.pos_m - target
            pv = self._per_vehicle()
            self._landings = pd.DataFrame(
                {
                    "trial": np.repeat(np.arange(n, dtype=np.int64), v),
                    "vehicle": np.tile(np.arange(v, dtype=np.int64), n),
                    "group": pd.Categorical.from_codes(np.tile(self.params.group_index, n),
                                                       categories=list(self.params.group_names)),
                    "target_x_m": target[..., 0].ravel(),
                    "target_y_m": target[..., 1].ravel(),
                    "x_m": s.pos_m[..., 0].ravel(),
                    "y_m": s.pos_m[..., 1].ravel(),
                    "error_x_m": err[..., 0].ravel(),
                    "error_y_m": err[..., 1].ravel(),
                    "error_m": np.hypot(err[..., 0], err[..., 1]).ravel(),
                    "drop_time_s": pv["drop_time_s"].ravel(),
                    "landing_time_s": s.landing_time_s.ravel(),
                    "descent_time_s": pv["descent_time_s"].ravel(),
                    "impact_speed_mps": s.impact_speed_mps.ravel(),
                    "fixes": s.fixes.ravel(),
                    "fixes_lost_to_faults": s.fixes_lost.ravel(),
                    "mean_fix_interval_s": pv["mean_fix_interval_s"].ravel(),
                    "max_fix_interval_s": pv["max_fix_interval_s"].ravel(),
                    "mean_fix_age_s": pv["mean_fix_age_s"].ravel(),
                    "seafloor_depth_m": pv["seafloor_depth_m"].ravel(),
                    "rest_depth_m": pv["rest_depth_m"].ravel(),
                    "altitude_at_landing_m": pv["altitude_at_landing_m"].ravel(),
                    "slope_deg": pv["slope_deg"].ravel(),
                    "tilt_deg": pv["tilt_deg"].ravel(),
                    "stable": pv["stable"].ravel(),
                    "upright": pv["upright"].ravel(),
                    "legs_deployed": pv["legs_deployed"].ravel(),
                    "impact_energy_j": pv["impact_energy_j"].ravel(),
                    "replies_lost": self._channel("lost").ravel(),
                    "replies_garbled": self._channel("garbled").ravel(),
                    "collided": pv["collided"].ravel(),
                    "damaged": (s.damaged > 0).ravel(),
                    "landed": (s.status == LANDED).ravel(),
                    "release_x_m": pv["release_m"][..., 0].ravel(),
                    "release_y_m": pv["release_m"][..., 1].ravel(),
                    "estimate_x_m": pv["estimate_m"][..., 0].ravel(),
                    "estimate_y_m": pv["estimate_m"][..., 1].ravel(),
                    "knowledge_error_m": pv["knowledge_error_m"].ravel(),
                    "kept": pv["kept"].ravel(),
                    "attempts": pv["attempts"].ravel(),
                    "final_error_m": pv["final_error_m"].ravel(),
                    "target_slope_deg": pv["target_slope_deg"].ravel(),
                    "row_offset_x_m": np.repeat(self.state.ship.row_offset_m[:, 0], v),
                    "row_offset_y_m": np.repeat(self.state.ship.row_offset_m[:, 1], v),
                }
            )
        return self._landings

    @property
    def collisions(self) -> pd.DataFrame:
        """One row per contact: time, trial, the pair, relative speed, phase (water or landing), damage."""
        import pandas as pd

        rows = [(float(t), int(i), int(a), int(b), float(v), ph, int(d), int(o))
                for t, i, a, b, v, ph, d, o in self.state.contacts]  # fmt: skip
        frame = pd.DataFrame(rows, columns=list(COLLISION_COLUMNS))
        return frame.astype({"time_s": float, "trial": "int64", "vehicle_a": "int64", "vehicle_b": "int64",
                             "relative_speed_mps": float, "damaged": "int64", "obstacle": "int64"})  # fmt: skip

    @property
    def summary(self) -> dict[str, Any]:
        """Run-level figures (see README for each key)."""
        if self._summary is None:
            from fleet import __version__

            s = self.state.vehicles
            sc = self.scenario
            n, v = s.array.shape
            landed = s.status == LANDED
            pv = self._per_vehicle()
            kept = pv["kept"]
            err = (s.pos_m - self.params.target_m)[landed & kept]  # error from each target (the kept bodies)
            out: dict[str, Any] = {
                "scenario": sc.name,
                "trials": n,
                "vehicles_per_trial": v,
                "landed": int(landed.sum()),
                "not_landed": int((~landed).sum()),
            }
            out.update(placement_summary(err[:, 0], err[:, 1], sc.scoring.tolerance_m, int(kept.sum())))
            out.update(self._knowledge(landed & kept, pv))
            out.update(self._array(landed, kept, pv))
            if sc.deployment.per_target > 1:
                all_err = (s.pos_m - self.params.target_m)[landed]
                spread = placement_summary(all_err[:, 0], all_err[:, 1], sc.scoring.tolerance_m)["spread_m"]
                out["simultaneous"] = simultaneous_summary(pv["error_m"], landed, kept, sc.deployment.per_target,
                                                           sc.scoring.tolerance_m, spread)  # fmt: skip
            error, drops = pv["error_m"], np.asarray(pv["drop_time_s"])
            inside = landed & kept
            for r in sc.scoring.report_radii_m:
                k = int((inside & (error <= r)).sum())
                out[f"p_within_{r:g}m"] = k / int(kept.sum())
                out[f"p_within_{r:g}m_ci95"] = list(wilson(k, int(kept.sum())))
            tries = pv["attempt_error_m"]
            out["operations"] = operations_summary(sc, error, landed, s.landing_time_s, drops, kept,
                                                   attempt_error_m=tries)
            out["operations_by_radius"] = {f"{r:g}": operations_summary(sc, error, landed, s.landing_time_s, drops,
                                                                        kept, tolerance_m=r, attempt_error_m=tries)
                                           for r in sc.scoring.report_radii_m}  # fmt: skip
            out["error_by_drop_m"], out["error_drop_halves_m"] = _by_drop(error, inside, sc.deployment.per_target)
            interval = pv["mean_fix_interval_s"]
            out["mean_descent_time_s"] = _mean(pv["descent_time_s"][landed])
            out["mean_impact_speed_mps"] = _mean(s.impact_speed_mps[landed])
            out["steady_dive_rate_mps"] = _steady_dive(s.steady_dive_mps)
            out["mean_impact_energy_j"] = _mean(pv["impact_energy_j"][landed])
            for key in ("upright", "stable"):  # of all bodies, landed or not
                k = int(pv[key].sum())
                out[f"p_{key}"] = k / landed.size if landed.size else math.nan
                out[f"p_{key}_ci95"] = list(wilson(k, landed.size)) if landed.size else [math.nan, math.nan]
            # what P(upright) was measured on: the row's independent places (one per trial when it moves over
            # the site), the slopes under its targets and where the bodies came to rest
            out["row_placements"] = n if sc.deployment.targets.origin_spread_m > 0 else 1
            out["target_slope_deg"] = _slopes(pv["target_slope_deg"])
            out["landing_slope_deg"] = _slopes(pv["slope_deg"][landed])
            contacts = self.state.contacts
            phases = [c.phase for c in contacts]
            out["collisions_per_trial"] = len(phases) / n
            out["collisions_descent_per_trial"] = phases.count("water") / n
            out["collisions_landing_per_trial"] = phases.count("landing") / n
            out["p_trial_with_collision"] = len({c.trial for c in contacts}) / n
            out["mean_fixes"] = _mean(s.fixes.astype(float))
            out["mean_fixes_lost_to_faults"] = _mean(s.fixes_lost.astype(float))
            out["mean_fix_interval_s"] = _mean(interval[np.isfinite(interval)])
            out["max_fix_interval_s"] = float(np.nanmax(pv["max_fix_interval_s"])) if np.isfinite(interval).any() else math.nan
            held = float(s.held_s.sum())
            out["mean_fix_age_s"] = float(s.age_sum_s.sum() / held) if held > 0 else math.nan
            ch = self.state.channel
            lost, garbled = self._channel("lost"), self._channel("garbled")
            lat = int(ch.vehicle["lat_n"].sum()) if ch is not None else 0
            out["mean_fix_latency_s"] = float(ch.vehicle["lat_sum_s"].sum() / lat) if lat else math.nan
            tries = int(s.fixes.sum() + lost.sum() + garbled.sum())
            failed = int(lost.sum() + garbled.sum())
            out["fixes_lost_fraction"] = failed / tries if tries and ch is not None else 0.0
            out["replies_lost_per_trial"] = float(lost.sum() / n)
            out["replies_garbled_per_trial"] = float(garbled.sum() / n)
            span = np.nanmax(s.landing_time_s, axis=1) if landed.any() else np.full(n, np.nan)
            if ch is not None:
                with np.errstate(invalid="ignore"):
                    busy = ch.trial["busy_s"] / span
                out["channel_utilisation"] = _mean(busy[np.isfinite(span)])
            else:
                out["channel_utilisation"] = math.nan
            out["seed"] = self.seed
            out["scenario_sha256"] = scenario_sha256(self.scenario)
            out["fleet_version"] = __version__
            self._summary = Summary(out)
        return self._summary

    def _knowledge(self, mask: np.ndarray, pv: dict) -> dict[str, Any]:
        """The ship's knowledge error (estimate minus truth) of tracked landings: RMS radial, with its interval."""
        k = pv["knowledge_error_m"][mask]
        k = k[np.isfinite(k)]
        if not k.size:
            return {"knowledge_rmse_m": math.nan, "knowledge_rmse_ci95_m": [math.nan, math.nan],
                    "survey_s_saved_per_lander": 0.0}  # fmt: skip
        rms = float(np.sqrt(np.mean(k * k)))
        # per axis RMS about zero with 2 k squared terms: the chi-square interval with 2 k degrees of freedom
        lo, hi = sigma_ci(rms / math.sqrt(2.0), 2 * k.size + 1)
        return {"knowledge_rmse_m": rms, "knowledge_rmse_ci95_m": [lo * math.sqrt(2.0), hi * math.sqrt(2.0)],
                "survey_s_saved_per_lander": float(self.scenario.operations.survey_s)}  # fmt: skip

    def _array(self, landed: np.ndarray, kept: np.ndarray, pv: dict) -> dict[str, Any]:
        """Array spacing scores of every trial's kept bodies (fleet.metrics.scoring.array_scores), then their means with
        intervals."""
        sc = self.scenario
        targets = sc.deployment.targets
        per = sc.deployment.per_target
        n_targets = sc.vehicles_per_trial // per
        if n_targets < 2 or targets.layout == "point":
            return {}
        n = kept.shape[0]
        slot = kept.reshape(n, n_targets, per).argmax(axis=2)[..., None]  # the kept body of each target

        def of_kept(a: np.ndarray) -> np.ndarray:
            return np.take_along_axis(a.reshape(n, n_targets, per, *a.shape[2:]), slot.reshape(
                n, n_targets, 1, *([1] * (a.ndim - 2))), axis=2)[:, :, 0]  # fmt: skip

        pos = np.where(of_kept(landed)[..., None], of_kept(self.state.vehicles.pos_m), np.nan)
        est = of_kept(pv["estimate_m"]) if self.state.estimate_m is not None else None
        scores = array_scores(self.params.target_m[::per], pos, targets.spacing_m, sc.scoring.min_separation_m,
                              estimate_m=est, coverage_radius_m=sc.scoring.coverage_radius_m)  # fmt: skip
        return {"array": array_summary(scores)}

    def write(self, out_dir: str | Path) -> dict[str, Path]:
        """Write ``summary.json``, ``landings.parquet``, ``events.parquet`` (contacts), ``landings.geojson`` (with a
        site: fleet/io/gis.py), ``scenario.json`` (the
        resolved scenario: ``fleet run DIR/scenario.json`` runs it again, ``fleet plot DIR`` draws its seafloor)
        and, for logged trials, ``log_trajectories.parquet`` and ``log_events.parquet``, each atomically."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        paths = {"landings": out / "landings.parquet", "events": out / "events.parquet"}
        frames = {"landings": self.landings, "events": self.collisions}
        if self.log_trajectories is not None:
            paths["log_trajectories"] = out / "log_trajectories.parquet"
            paths["log_events"] = out / "log_events.parquet"
            frames.update(log_trajectories=self.log_trajectories, log_events=self.log_events)
        for key, frame in frames.items():
            tmp = paths[key].with_suffix(".parquet.tmp")
            frame.to_parquet(tmp, index=False)
            os.replace(tmp, paths[key])
        if self.scenario.site is not None:  # targets and landings for a GIS (fleet/io/gis.py)
            from fleet.io.gis import write_landings_geojson
            from fleet.physics.ocean.geo import frame_of

            paths["geojson"] = write_landings_geojson(out / "landings.geojson", self.landings,
                                                      frame_of(self.scenario.site))  # fmt: skip
        paths["scenario"] = out / "scenario.json"
        write_json(paths["scenario"], self.scenario.model_dump(mode="json"))
        paths["summary"] = out / "summary.json"
        write_json(paths["summary"], self.summary.with_deprecated())
        return paths


def _slopes(slope: np.ndarray) -> dict[str, float]:
    """The distribution of seafloor slopes (degrees): mean, 10th, 50th and 90th percentiles, maximum."""
    flat = slope.ravel()
    q = np.percentile(flat, [10, 50, 90]) if flat.size else [math.nan] * 3
    return {"mean": _mean(flat), "p10": float(q[0]), "median": float(q[1]), "p90": float(q[2]),
            "max": float(flat.max()) if flat.size else math.nan}


def _by_drop(error_m: np.ndarray, inside: np.ndarray, per_target: int) -> tuple[list[list[float]], dict]:
    """Per target in drop order: [mean landing error of its kept body, 95 % interval low, high] (m); and the
    same of each trial's mean over the first and the second half of the row (adaptive aiming's test)."""
    n, v = error_m.shape
    err = np.where(inside, error_m, 0.0).reshape(n, v // per_target, per_target).sum(axis=2)
    got = inside.reshape(n, v // per_target, per_target).any(axis=2)
    err = np.where(got, err, np.nan)
    rows = []
    for k in range(err.shape[1]):
        m, (lo, hi) = mean_ci(err[:, k])
        rows.append([m, lo, hi])
    half = err.shape[1] // 2
    halves = {}
    if half >= 1:
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # a trial with no landing in a half
            for name, part in (("first", err[:, :half]), ("second", err[:, half:])):
                m, (lo, hi) = mean_ci(np.nanmean(part, axis=1))
                halves[name] = [m, lo, hi]
    return rows, halves


def _steady_dive(rate: np.ndarray) -> float:
    """Each vehicle's dive rate over the second half of its descent (from half the nominal depth to where it
    rests: depth over time, which for a steady descent is the median rate), averaged over trials, then over
    vehicles (NaN where none got there)."""
    ok = np.isfinite(rate)
    if not ok.any():
        return math.nan
    with np.errstate(invalid="ignore"):
        per = np.nansum(rate, axis=0) / ok.sum(axis=0)
    return float(np.nanmean(per))


def _mean(x: np.ndarray) -> float:
    return float(np.mean(x)) if x.size else math.nan


def _clean(value: Any) -> Any:
    """JSON has no NaN: write null instead."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, np.generic):
        return _clean(value.item())
    return value


def write_json(path: Path, data: Any) -> None:
    """Write JSON atomically (temp file, then rename)."""
    tmp = Path(str(path) + ".tmp")
    tmp.write_text(json.dumps(_clean(data), indent=2) + "\n")
    os.replace(tmp, path)
