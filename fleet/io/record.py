"""A sink that records chosen trials step by step, and the frames built from it.

Frames (pandas, built once at the end):

* ``trajectories``: one row per (trial, vehicle, snapshot) while the vehicle
  falls, and one at touchdown: ``trial``, ``vehicle``, ``group``, ``time_s``,
  ``x_m``, ``y_m``, ``depth_m`` (true position relative to the target; x east,
  y north, depth down; x and y in the local frame), ``offset_x_m``,
  ``offset_y_m`` (true offset from the vehicle's target), ``est_offset_x_m``,
  ``est_offset_y_m`` (the offset the vehicle believes from its held fix),
  ``fix_age_s`` (time since the held fix's validity),
  ``dive_rate_mps``, ``cmd_vx_mps``, ``cmd_vy_mps``.
* ``events``: ``time_s``, ``trial``, ``vehicle``, ``kind`` (``fix`` or
  ``landing``), ``slant_range_m``, ``x_m``, ``y_m``, ``depth_m`` (where the
  vehicle was at that time); ``lost`` and ``collided`` replies are stamped with
  the end of the step in which the ship gave up on them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fleet.state import FALLING, LANDED, FleetState


@dataclass
class Recorder:
    """Collects snapshots (implements :class:`fleet.engine.Sink`).

    Blocks may be recorded concurrently (one per worker thread); snapshots are
    kept apart by the block's first logged trial.
    """

    group_names: tuple[str, ...]
    group_index: np.ndarray
    target_m: np.ndarray  # (v, 2)
    thesis_timing: bool  # the held quantity is the angle from the ship, not a fix offset
    _blocks: dict[int, tuple[np.ndarray, list[float], list[FleetState]]] = field(default_factory=dict)

    def snapshot(self, time_s: float, trials: np.ndarray, state: FleetState) -> None:
        key = int(trials[0])
        if key not in self._blocks:
            self._blocks[key] = (np.asarray(trials), [], [])
        _, times, snaps = self._blocks[key]
        times.append(time_s)
        snaps.append(state)

    def _parts(self):
        names = ("pos_m", "depth_m", "fix_off_m", "fix_valid_s", "meas_rad", "vel_mps", "dive_mps",
                 "fixes", "last_fix_s", "status", "landing_time_s", "lost", "collided",
                 "prev_ship_m")  # fmt: skip
        for key in sorted(self._blocks):
            trials, times, snaps = self._blocks[key]
            yield trials, np.asarray(times), {n: np.stack([getattr(s, n) for s in snaps]) for n in names}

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
        if self.thesis_timing:  # where the held angle puts the vehicle, less its target
            est = a["prev_ship_m"][:, :, None, :] + np.tan(a["meas_rad"]) * a["depth_m"][..., None] - self.target_m
        else:
            est = a["fix_off_m"]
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
        garbled[1:] = a["collided"][1:] > a["collided"][:-1]
        out = []
        for kind, mask, when, at in (
            ("fix", new_fix, a["last_fix_s"], -1),  # a fix arrives at its time, in the step before
            ("landing", landed, a["landing_time_s"], 0),
            ("lost", lost, stamp, 0),
            ("collided", garbled, stamp, 0),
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
