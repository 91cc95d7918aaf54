"""FleetState: the batch state as a struct of arrays, batch axis first.

Every array is shaped ``(trials, ...)``: per vehicle ``(trials, vehicles)`` or
``(trials, vehicles, 2)`` (the last axis: x east, y north, metres in the
local frame), per trial ``(trials, ...)``. Vehicles are never deleted;
``status`` says which are waiting on deck, falling, landed.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

#: Status codes.
FALLING = 0
LANDED = 1
TIMED_OUT = 2  # still falling (or not yet dropped) when the time limit was reached
PENDING = 3  # on deck: not dropped yet


@dataclass(frozen=True)
class FleetState:
    """Batch state of ``trials x vehicles`` vehicles at step ``step``.

    Vehicles (shapes; units):
        pos_m (n, v, 2): horizontal position (m); prev_pos_m, prev_depth_m: at the step's start.
        depth_m (n, v): depth below the surface (m).
        meas_rad (n, v, 2): thesis_hold: last measured angle from the ship, held (rad).
        filt_rad (n, v, 2): low-pass filtered control angle (rad).
        vel_mps (n, v, 2), dive_mps (n, v): lateral velocity and dive rate of the last step.
        next_fix_s (n, v): thesis_hold: time of the next fix opportunity (s).
        fix_off_m (n, v, 2), fix_valid_s (n, v): the held fix (offset from target, time of validity).
        pend_s (n, v), pend (n, v, 3): a fix on its way down (arrival time; offset x, y, validity).
        awaiting (n, v) int8: a fix waiting for the next downlink broadcast.
        fixes (n, v) int: fixes received; first_fix_s, last_fix_s, max_gap_s: their times.
        age_sum_s, held_s: integral of the held fix's age over time (s^2), and the time held (s).
        lat_sum_s, lat_n: sum and count of fix latency at the ship (request to fix).
        lost, collided (n, v) int: replies lost (range, cone, loss, timeout) or garbled.
        clock_off_s, clock_drift (n, v): vehicle clock error = offset + drift * t.
        slot_next_s (n, v): one_way: the next scheduled transmission (vehicle clock, s).
        fl (n, v, K, 7), fl_stage, fl_col (n, v, K), fl_count, fl_head (n, v): replies in flight.
        status (n, v) int8; landing_time_s, impact_speed_mps (n, v): NaN before landing.
    Trials:
        ship_m, prev_ship_m (n, 2): true ship position at the step's end and start (m).
        wander_m (n, 2): station-keeping wander (m).
        ch_f (n, 6), ch_i (n, 3): the channel's state (see fleet.acoustics.channel).
    Landing:
        legs_failed (n, v) bool: the legs will not deploy (drawn when the block starts).
    Contacts:
        damaged (n, v) int8: steering lost to a collision.
        nominal_mps (n, v): each vehicle's nominal dive rate (the group's plus ballasting spread).
        order (n, v): each trial's vehicles sorted by depth (the broad phase's sweep and prune).
    Water:
        cur_k (n, M, 3), cur_phase (n, M), cur_amp (n, M, 2): the shared current field.
        cand (m, 4), cand_n (1,): the broad phase's candidate pairs of the last step.
    """

    step: int
    pos_m: np.ndarray
    depth_m: np.ndarray
    prev_pos_m: np.ndarray
    prev_depth_m: np.ndarray
    meas_rad: np.ndarray
    filt_rad: np.ndarray
    vel_mps: np.ndarray
    dive_mps: np.ndarray
    next_fix_s: np.ndarray
    fix_off_m: np.ndarray
    fix_valid_s: np.ndarray
    pend_s: np.ndarray
    pend: np.ndarray
    awaiting: np.ndarray
    fixes: np.ndarray
    first_fix_s: np.ndarray
    last_fix_s: np.ndarray
    max_gap_s: np.ndarray
    age_sum_s: np.ndarray
    held_s: np.ndarray
    lat_sum_s: np.ndarray
    lat_n: np.ndarray
    lost: np.ndarray
    collided: np.ndarray
    clock_off_s: np.ndarray
    clock_drift: np.ndarray
    slot_next_s: np.ndarray
    fl: np.ndarray
    fl_stage: np.ndarray
    fl_col: np.ndarray
    fl_count: np.ndarray
    fl_head: np.ndarray
    status: np.ndarray
    landing_time_s: np.ndarray
    impact_speed_mps: np.ndarray
    ship_m: np.ndarray
    prev_ship_m: np.ndarray
    wander_m: np.ndarray
    ch_f: np.ndarray
    ch_i: np.ndarray
    legs_failed: np.ndarray
    damaged: np.ndarray
    nominal_mps: np.ndarray
    order: np.ndarray
    cur_k: np.ndarray
    cur_phase: np.ndarray
    cur_amp: np.ndarray
    cand: np.ndarray
    cand_n: np.ndarray
    #: collision events: (time_s, trial, vehicle_a, vehicle_b or -1, relative_speed_mps, phase,
    #: damaged bits, obstacle index or -1)
    collisions: tuple = ()

    #: arrays that are not per trial (the broad phase's scratch buffers)
    NOT_PER_TRIAL = ("cand", "cand_n")

    def _map_arrays(self, fn, per_trial_only: bool = False) -> FleetState:
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.ndarray):
                skip = per_trial_only and f.name in self.NOT_PER_TRIAL
                out[f.name] = value.copy() if skip else fn(value)
        return replace(self, **out)

    def copy(self) -> FleetState:
        return self._map_arrays(np.copy)

    def take(self, rows: np.ndarray) -> FleetState:
        """A copy holding only the trials ``rows`` (indices along the batch axis)."""
        return self._map_arrays(lambda a: a[rows], per_trial_only=True)

    @property
    def trials(self) -> int:
        return self.depth_m.shape[0]

    @property
    def vehicles(self) -> int:
        return self.depth_m.shape[1]
