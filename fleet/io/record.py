"""A sink that records chosen trials step by step, and the frames built from it.

Frames (pandas, built once at the end):

* ``trajectories``: one row per (trial, vehicle, snapshot) while the vehicle
  falls, and one at touchdown: ``trial``, ``vehicle``, ``group``, ``time_s``,
  ``x_m``, ``y_m``, ``depth_m`` (true position relative to the target; x east,
  y north, depth down; x and y in the local frame), ``offset_x_m``,
  ``offset_y_m`` (true offset from the vehicle's target), ``est_offset_x_m``,
  ``est_offset_y_m`` (the held fix: the offset from the target it measured),
  ``fix_age_s`` (time since the held fix's validity),
  ``dive_rate_mps``, ``cmd_vx_mps``, ``cmd_vy_mps``, ``ship_x_m``, ``ship_y_m``
  (the ship's simulated position).
* ``events``: ``time_s``, ``trial``, ``vehicle``, ``kind`` (``fix`` or
  ``landing``), ``slant_range_m``, ``x_m``, ``y_m``, ``depth_m`` (where the
  vehicle was at that time); ``lost`` and ``garbled`` replies are stamped with
  the end of the step in which the ship gave up on them.

The recorder copies only these fields, of the logged trials only, at each step
(a few kilobytes per step for a trial of 32 vehicles), never whole states.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fleet.engine.state import FALLING, LANDED, FleetState, held_fix

#: (name in the recording, how it is read from the state's records)
FIELDS = {
    "pos_m": lambda s: s.vehicles.pos_m,
    "depth_m": lambda s: s.vehicles.depth_m,
    "fix_off_m": lambda s: held_fix(s.vehicles),
    "fix_valid_s": lambda s: s.vehicles.fix_valid_s,
    "vel_mps": lambda s: s.vehicles.vel_mps,
    "dive_mps": lambda s: s.vehicles.dive_mps,
    "fixes": lambda s: s.vehicles.fixes,
    "last_fix_s": lambda s: s.vehicles.last_fix_s,
    "status": lambda s: s.vehicles.status,
    "landing_time_s": lambda s: s.vehicles.landing_time_s,
    "lost": lambda s: s.channel.vehicle["lost"] if s.channel is not None else np.zeros(s.trials_shape, np.int64),
    "garbled": lambda s: s.channel.vehicle["garbled"] if s.channel is not None else np.zeros(s.trials_shape, np.int64),
    "ship_m": lambda s: s.ship.pos_m,
}


@dataclass
class Recorder:
    """Records the logged trials step by step (implements :class:`fleet.engine.Sink`).

    Blocks may be recorded concurrently (one per worker thread); recordings
    are kept apart by the block's first logged trial.
    """

    group_names: tuple[str, ...]
    group_index: np.ndarray
    target_m: np.ndarray  # (v, 2)
    _blocks: dict[int, tuple[np.ndarray, list[float], dict[str, list]]] = field(default_factory=dict)

    def record(self, time_s: float, trials: np.ndarray, state: FleetState, rows: np.ndarray) -> None:
        key = int(trials[0])
        if key not in self._blocks:
            self._blocks[key] = (np.asarray(trials), [], {name: [] for name in FIELDS})
        _, times, cols = self._blocks[key]
        times.append(time_s)
        for name, read in FIELDS.items():
            cols[name].append(read(state)[rows])  # fancy indexing: a copy of the logged rows only

    def _parts(self):
        for key in sorted(self._blocks):
            trials, times, cols = self._blocks[key]
            yield trials, np.asarray(times), {n: np.stack(c) for n, c in cols.items()}

    def frames(self):
        """Return (trajectories, events) DataFrames."""
        import pandas as pd

        traj, ev = [], []
        for trials, times, a in self._parts():
            traj.append(self._trajectories(trials, times, a))
            ev.append(self._events(trials, times, a))
        return (pd.concat(traj, ignore_index=True), pd.concat(ev, ignore_index=True).sort_values(
            ["time_s", "trial", "vehicle"], kind="stable", ignore_index=True))

    def _trajectories(self, trials, times, a):
        import pandas as pd

        s, n, v = a["depth_m"].shape
        status = a["status"]
        prev = np.concatenate([np.full((1, n, v), FALLING, status.dtype), status[:-1]])
        keep = prev == FALLING  # falling before this snapshot: still falling or just landed
        t = np.broadcast_to(times[:, None, None], (s, n, v)).copy()
        landed_now = keep & (status == LANDED)
        t[landed_now] = a["landing_time_s"][landed_now]
        offset = a["pos_m"] - self.target_m
        est = a["fix_off_m"]
        ship = np.broadcast_to(a["ship_m"][:, :, None, :], a["pos_m"].shape)
        age = np.where(a["fixes"] > 0, t - a["fix_valid_s"], np.nan)
        idx = np.nonzero(keep)
        names = np.asarray(self.group_names, dtype=object)
        frame = pd.DataFrame({
            "trial": trials[idx[1]],
            "vehicle": idx[2],
            "group": names[self.group_index[idx[2]]],
            "time_s": t[idx],
            "x_m": a["pos_m"][..., 0][idx],
            "y_m": a["pos_m"][..., 1][idx],
            "depth_m": a["depth_m"][idx],
            "offset_x_m": offset[..., 0][idx],
            "offset_y_m": offset[..., 1][idx],
            "est_offset_x_m": est[..., 0][idx],
            "est_offset_y_m": est[..., 1][idx],
            "fix_age_s": age[idx],
            "dive_rate_mps": a["dive_mps"][idx],
            "cmd_vx_mps": a["vel_mps"][..., 0][idx],
            "cmd_vy_mps": a["vel_mps"][..., 1][idx],
            "ship_x_m": ship[..., 0][idx],
            "ship_y_m": ship[..., 1][idx],
        })  # fmt: skip
        return frame.sort_values(["trial", "vehicle", "time_s"], kind="stable", ignore_index=True)

    def _events(self, trials, times, a):
        import pandas as pd

        fixes = a["fixes"]
        new_fix = np.zeros_like(fixes, dtype=bool)
        new_fix[1:] = fixes[1:] > fixes[:-1]
        landed = np.zeros_like(new_fix)
        landed[1:] = (a["status"][1:] == LANDED) & (a["status"][:-1] == FALLING)
        stamp = np.broadcast_to(times[:, None, None], fixes.shape)
        lost = np.zeros_like(new_fix)
        lost[1:] = a["lost"][1:] > a["lost"][:-1]
        garbled = np.zeros_like(new_fix)
        garbled[1:] = a["garbled"][1:] > a["garbled"][:-1]
        out = []
        for kind, mask, when, at in (
            ("fix", new_fix, a["last_fix_s"], -1),  # a fix arrives at its time, in the step before
            ("landing", landed, a["landing_time_s"], 0),
            ("lost", lost, stamp, 0),
            ("garbled", garbled, stamp, 0),
        ):
            k, i, j = np.nonzero(mask)
            ka = k + at
            pos = a["pos_m"][ka, i, j]
            depth = a["depth_m"][ka, i, j]
            out.append(pd.DataFrame({
                "time_s": when[k, i, j],
                "trial": trials[i],
                "vehicle": j,
                "kind": kind,
                "slant_range_m": np.sqrt(depth**2 + (pos**2).sum(axis=1)),
                "x_m": pos[:, 0],
                "y_m": pos[:, 1],
                "depth_m": depth,
            }))  # fmt: skip
        return pd.concat(out, ignore_index=True)
