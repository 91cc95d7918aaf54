"""FleetState: the batch state as a struct of arrays, batch axis first.

Every array is shaped ``(trials, vehicles)`` or ``(trials, vehicles, 2)``
(the last axis: x east, y north). Vehicles are never deleted; ``status``
says which are still falling.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

#: Status codes.
FALLING = 0
LANDED = 1
TIMED_OUT = 2  # still falling when the time limit was reached


@dataclass(frozen=True)
class FleetState:
    """Batch state of ``trials x vehicles`` vehicles at step ``step``.

    Attributes (shapes; units):
        step: int, steps taken so far; the time is ``step * dt_s``.
        pos_m: (n, v, 2) float, horizontal position relative to the target (m).
        depth_m: (n, v) float, depth below the surface (m).
        meas_rad: (n, v, 2) float, last measured angle, held between fixes (rad).
        filt_rad: (n, v, 2) float, low-pass filtered angle (rad).
        vel_mps: (n, v, 2) float, lateral velocity commanded in the last step (m/s).
        dive_mps: (n, v) float, dive rate in the last step (m/s).
        next_fix_s: (n, v) float, time of the next fix opportunity (s).
        fixes: (n, v) int, fixes received.
        first_fix_s, last_fix_s: (n, v) float, times of the first and last fix (s).
        status: (n, v) int8, FALLING, LANDED or TIMED_OUT.
        landing_time_s: (n, v) float, time of touchdown (s; NaN before).
        impact_speed_mps: (n, v) float, speed at touchdown (m/s; NaN before).
    """

    step: int
    pos_m: np.ndarray
    depth_m: np.ndarray
    meas_rad: np.ndarray
    filt_rad: np.ndarray
    vel_mps: np.ndarray
    dive_mps: np.ndarray
    next_fix_s: np.ndarray
    fixes: np.ndarray
    first_fix_s: np.ndarray
    last_fix_s: np.ndarray
    status: np.ndarray
    landing_time_s: np.ndarray
    impact_speed_mps: np.ndarray

    @classmethod
    def initial(cls, trials: int, vehicles: int, first_fix_s: float) -> FleetState:
        """All vehicles at the surface above their targets, at rest."""
        n, v = trials, vehicles
        nan = np.full((n, v), np.nan)
        return cls(
            step=0,
            pos_m=np.zeros((n, v, 2)),
            depth_m=np.zeros((n, v)),
            meas_rad=np.zeros((n, v, 2)),
            filt_rad=np.zeros((n, v, 2)),
            vel_mps=np.zeros((n, v, 2)),
            dive_mps=np.zeros((n, v)),
            next_fix_s=np.full((n, v), float(first_fix_s)),
            fixes=np.zeros((n, v), dtype=np.int64),
            first_fix_s=nan.copy(),
            last_fix_s=nan.copy(),
            status=np.zeros((n, v), dtype=np.int8),
            landing_time_s=nan.copy(),
            impact_speed_mps=nan.copy(),
        )

    def _map_arrays(self, fn) -> FleetState:
        return replace(
            self,
            **{
                f.name: fn(getattr(self, f.name))
                for f in fields(self)
                if isinstance(getattr(self, f.name), np.ndarray)
            },
        )

    def copy(self) -> FleetState:
        return self._map_arrays(np.copy)

    def take(self, rows: np.ndarray) -> FleetState:
        """A copy holding only the trials ``rows`` (indices along the batch axis)."""
        return self._map_arrays(lambda a: a[rows])

    @property
    def trials(self) -> int:
        return self.depth_m.shape[0]

    @property
    def vehicles(self) -> int:
        return self.depth_m.shape[1]
