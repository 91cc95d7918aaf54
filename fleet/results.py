"""Results: the frames and the summary of a run, and their writers.

This is the edge where pandas enters; the engine hands over numpy arrays.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from fleet.engine import Params
from fleet.scenario import Scenario, scenario_sha256
from fleet.scoring import placement_summary
from fleet.state import LANDED, FleetState

if TYPE_CHECKING:
    import pandas as pd

LANDING_COLUMNS = (
    "trial", "vehicle", "group", "target_x_m", "target_y_m", "x_m", "y_m",
    "error_x_m", "error_y_m", "error_m", "landing_time_s", "impact_speed_mps",
    "fixes", "landed",
)  # fmt: skip


@dataclass
class Results:
    """Outcome of :func:`fleet.simulate`.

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
    trajectories: Any = field(default=None, repr=False)
    events: Any = field(default=None, repr=False)
    _landings: Any = field(default=None, repr=False)
    _summary: dict | None = field(default=None, repr=False)

    @property
    def trials(self) -> int:
        return self.state.trials

    @property
    def landings(self) -> pd.DataFrame:
        """One row per (trial, vehicle); columns as in ``LANDING_COLUMNS``."""
        if self._landings is None:
            import pandas as pd

            s = self.state
            n, v = s.trials, s.vehicles
            target = np.zeros((n, v, 2))  # ship and targets at the origin
            err = s.pos_m - target
            names = np.asarray(self.params.group_names, dtype=object)
            self._landings = pd.DataFrame(
                {
                    "trial": np.repeat(np.arange(n, dtype=np.int64), v),
                    "vehicle": np.tile(np.arange(v, dtype=np.int64), n),
                    "group": pd.Categorical(
                        np.tile(names[self.params.group_index], n),
                        categories=list(self.params.group_names),
                    ),
                    "target_x_m": target[..., 0].ravel(),
                    "target_y_m": target[..., 1].ravel(),
                    "x_m": s.pos_m[..., 0].ravel(),
                    "y_m": s.pos_m[..., 1].ravel(),
                    "error_x_m": err[..., 0].ravel(),
                    "error_y_m": err[..., 1].ravel(),
                    "error_m": np.hypot(err[..., 0], err[..., 1]).ravel(),
                    "landing_time_s": s.landing_time_s.ravel(),
                    "impact_speed_mps": s.impact_speed_mps.ravel(),
                    "fixes": s.fixes.ravel(),
                    "landed": (s.status == LANDED).ravel(),
                }
            )
        return self._landings

    @property
    def summary(self) -> dict[str, Any]:
        """Run-level figures (see README for each key)."""
        if self._summary is None:
            from fleet import __version__

            s = self.state
            landed = s.status == LANDED
            err = s.pos_m[landed]
            out: dict[str, Any] = {
                "scenario": self.scenario.name,
                "trials": s.trials,
                "vehicles_per_trial": s.vehicles,
                "landed": int(landed.sum()),
                "not_landed": int((~landed).sum()),
            }
            out.update(
                placement_summary(
                    err[:, 0], err[:, 1], self.scenario.scoring.tolerance_m, landed.size
                )
            )
            out["mean_descent_time_s"] = _mean(s.landing_time_s[landed])
            out["mean_impact_speed_mps"] = _mean(s.impact_speed_mps[landed])
            out["mean_fixes"] = _mean(s.fixes.astype(float))
            many = s.fixes >= 2
            intervals = (s.last_fix_s[many] - s.first_fix_s[many]) / (s.fixes[many] - 1)
            out["mean_fix_interval_s"] = _mean(intervals)
            out["seed"] = self.seed
            out["scenario_sha256"] = scenario_sha256(self.scenario)
            out["fleet_version"] = __version__
            self._summary = out
        return self._summary

    def write(self, out_dir: str | Path) -> dict[str, Path]:
        """Write ``summary.json``, ``landings.parquet`` and, for logged trials,
        ``log_trajectories.parquet`` and ``log_events.parquet``, each atomically."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        paths = {"landings": out / "landings.parquet"}
        frames = {"landings": self.landings}
        if self.trajectories is not None:
            paths["trajectories"] = out / "log_trajectories.parquet"
            paths["events"] = out / "log_events.parquet"
            frames.update(trajectories=self.trajectories, events=self.events)
        for key, frame in frames.items():
            tmp = paths[key].with_suffix(".parquet.tmp")
            frame.to_parquet(tmp, index=False)
            os.replace(tmp, paths[key])
        paths["summary"] = out / "summary.json"
        write_json(paths["summary"], self.summary)
        return paths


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
