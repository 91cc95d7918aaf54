"""The engine: a pure step over the batch state, and rollouts of blocks of trials.

Read ``_step_kernel`` as the table of contents of one step: for every falling
vehicle, ``deliver_fix`` (thesis sample-and-hold), ``estimate`` (low-pass
filter), ``control``, ``move_vehicles`` with exact landing detection. It is
compiled with numba and loops over trials and vehicles in machine code; a
rollout loops it over time inside the compiled code too.

Random draws per step, in this order for each vehicle (trial-major, then
vehicle): two bearing-noise normals from the measurement stream when a fix is
taken, then two process-noise normals from the process stream. Drawing
happens whatever the noise strength, so sweeps over sigma keep their common
random numbers.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, replace
from typing import NamedTuple, Protocol

import numpy as np
from numba import njit

from fleet import constants as C
from fleet.acoustics.usbl import thesis_next_fix, true_angle
from fleet.guidance import LAW_CODES
from fleet.guidance.control import command, filter_coefficient, low_pass, saturate
from fleet.rng import blocks, stream
from fleet.scenario.schema import Scenario
from fleet.state import FALLING, LANDED, TIMED_OUT, FleetState
from fleet.vehicles import MODEL_CODES
from fleet.vehicles.kinematic import dive_rate, step_to_bottom


class Params(NamedTuple):
    """Numbers the kernel needs, derived from a Scenario (shapes: (v,) per vehicle)."""

    dt_s: float
    bottom_m: float
    sound_speed_mps: float
    bearing_sigma_rad: float
    first_fix_s: float
    max_steps: int
    model: np.ndarray  # (v,) int64 motion-model code
    law: np.ndarray  # (v,) int64 control-law code
    nominal_dive_mps: np.ndarray  # (v,) float
    gain: np.ndarray  # (v,) float, 1/rad
    kf: np.ndarray  # (v,) float, filter coefficient
    vmax_mps: np.ndarray  # (v,) float, inf when unsaturated
    noise_mps: np.ndarray  # (v,) float, combined current + sway strength
    group_index: np.ndarray  # (v,) int64, index into group_names
    group_names: tuple[str, ...]


def build_params(scenario: Scenario) -> Params:
    """Flatten a scenario's groups into per-vehicle arrays."""
    dt = scenario.time.dt_s
    cols: dict[str, list] = {k: [] for k in ("model", "law", "zdot", "gain", "kf", "vmax", "noise", "group")}
    sigma_w = scenario.ocean.current.sigma_mps
    for gi, group in enumerate(scenario.fleet.values()):
        for _ in range(group.count):
            cols["model"].append(MODEL_CODES[group.model])
            cols["law"].append(LAW_CODES[group.control.law])
            cols["zdot"].append(group.dive_rate_mps)
            cols["gain"].append(group.control.gain)
            cols["kf"].append(filter_coefficient(group.control.filter_tau_s, dt))
            vmax = group.max_lateral_speed_mps
            cols["vmax"].append(math.inf if vmax is None else vmax)
            cols["noise"].append(math.hypot(sigma_w, group.sway_sigma_mps))
            cols["group"].append(gi)
    return Params(
        dt_s=dt,
        bottom_m=scenario.ocean.depth_m,
        sound_speed_mps=scenario.ocean.sound_speed_mps,
        bearing_sigma_rad=math.radians(scenario.navigation.bearing_sigma_deg),
        first_fix_s=scenario.navigation.first_fix_s,
        max_steps=scenario.max_steps,
        model=np.asarray(cols["model"], dtype=np.int64),
        law=np.asarray(cols["law"], dtype=np.int64),
        nominal_dive_mps=np.asarray(cols["zdot"], dtype=np.float64),
        gain=np.asarray(cols["gain"], dtype=np.float64),
        kf=np.asarray(cols["kf"], dtype=np.float64),
        vmax_mps=np.asarray(cols["vmax"], dtype=np.float64),
        noise_mps=np.asarray(cols["noise"], dtype=np.float64),
        group_index=np.asarray(cols["group"], dtype=np.int64),
        group_names=tuple(scenario.fleet),
    )


@njit(nogil=True, cache=True)
def _step_kernel(
    k, dt, bottom, c, sa, model, law, zdot0, gain, kf, vmax, noise,
    pos, depth, meas, filt, vel, dive, next_fix, fixes, first_fix, last_fix,
    status, landing_time, impact_speed, g_process, g_meas,
):  # fmt: skip
    """Advance every falling vehicle by one step in place; return how many still fall."""
    t = k * dt
    n, v = depth.shape
    sqdt = math.sqrt(dt)
    falling = 0
    for i in range(n):
        for j in range(v):
            if status[i, j] != FALLING:
                continue
            d = depth[i, j]
            x = pos[i, j, 0]
            y = pos[i, j, 1]
            mx = meas[i, j, 0]
            my = meas[i, j, 1]
            # deliver_fix: thesis sample-and-hold, true angle plus bearing noise
            if t >= next_fix[i, j]:
                mx = true_angle(x, d) + sa * g_meas.standard_normal()
                my = true_angle(y, d) + sa * g_meas.standard_normal()
                meas[i, j, 0] = mx
                meas[i, j, 1] = my
                next_fix[i, j] = thesis_next_fix(t, d, c)
                if fixes[i, j] == 0:
                    first_fix[i, j] = t
                last_fix[i, j] = t
                fixes[i, j] += 1
            # estimate: low-pass filter on the held measurement
            fx = low_pass(filt[i, j, 0], mx, kf[j])
            fy = low_pass(filt[i, j, 1], my, kf[j])
            filt[i, j, 0] = fx
            filt[i, j, 1] = fy
            # control: proportional on the angle, saturated, dive rate follows
            ref = zdot0[j]
            vx, vy, speed2 = saturate(
                command(law[j], gain[j], fx, ref), command(law[j], gain[j], fy, ref), vmax[j]
            )
            zdot = dive_rate(model[j], speed2, ref)
            # move_vehicles, stopping exactly at the bottom
            h, touchdown = step_to_bottom(d, bottom, zdot, dt)
            s = noise[j] * (sqdt if h == dt else math.sqrt(h))
            x += vx * h + s * g_process.standard_normal()
            y += vy * h + s * g_process.standard_normal()
            pos[i, j, 0] = x
            pos[i, j, 1] = y
            vel[i, j, 0] = vx
            vel[i, j, 1] = vy
            dive[i, j] = zdot
            if touchdown:
                # detect_landings
                depth[i, j] = bottom
                status[i, j] = LANDED
                landing_time[i, j] = t + h
                impact_speed[i, j] = math.sqrt(zdot * zdot + speed2)
            else:
                depth[i, j] = d + zdot * h
                falling += 1
    return falling


@njit(nogil=True, cache=True)
def _rollout_kernel(
    k0, max_steps, dt, bottom, c, sa, model, law, zdot0, gain, kf, vmax, noise,
    pos, depth, meas, filt, vel, dive, next_fix, fixes, first_fix, last_fix,
    status, landing_time, impact_speed, g_process, g_meas,
):  # fmt: skip
    """Step from ``k0`` until no vehicle falls or ``max_steps``; return the step reached."""
    k = k0
    while k < max_steps:
        falling = _step_kernel(
            k, dt, bottom, c, sa, model, law, zdot0, gain, kf, vmax, noise,
            pos, depth, meas, filt, vel, dive, next_fix, fixes, first_fix, last_fix,
            status, landing_time, impact_speed, g_process, g_meas,
        )  # fmt: skip
        k += 1
        if falling == 0:
            break
    return k


def _kernel_args(params: Params, state: FleetState) -> tuple:
    p = params
    s = state
    return (
        p.dt_s, p.bottom_m, p.sound_speed_mps, p.bearing_sigma_rad,
        p.model, p.law, p.nominal_dive_mps, p.gain, p.kf, p.vmax_mps, p.noise_mps,
        s.pos_m, s.depth_m, s.meas_rad, s.filt_rad, s.vel_mps, s.dive_mps,
        s.next_fix_s, s.fixes, s.first_fix_s, s.last_fix_s, s.status,
        s.landing_time_s, s.impact_speed_mps,
    )  # fmt: skip


@dataclass
class Streams:
    """The random streams one block of trials draws from."""

    process: np.random.Generator
    measurement: np.random.Generator

    @classmethod
    def for_block(cls, seed: int, block: int, *prefix: int) -> Streams:
        return cls(
            process=stream(seed, block, C.STREAM_PROCESS, *prefix),
            measurement=stream(seed, block, C.STREAM_MEASUREMENT, *prefix),
        )


def initial_state(params: Params, trials: int) -> FleetState:
    return FleetState.initial(trials, len(params.model), params.first_fix_s)


def step(state: FleetState, params: Params, streams: Streams) -> tuple[FleetState, dict]:
    """Pure single step: return the next state and this step's events.

    ``state`` is not modified. Events: ``{"landed": (n, v) bool}`` for the
    vehicles that touched down during this step.
    """
    new = state.copy()
    _step_kernel(state.step, *_kernel_args(params, new), streams.process, streams.measurement)
    landed = (new.status == LANDED) & (state.status == FALLING)
    return replace(new, step=state.step + 1), {"landed": landed}


class Sink(Protocol):
    """Receives snapshots of chosen trials as a rollout goes (logs, plots).

    ``snapshot(time_s, trials, state)``: ``trials`` are the global trial
    numbers of the rows of ``state`` (a copy the sink may keep), taken at the
    start (time 0) and after every step.
    """

    def snapshot(self, time_s: float, trials: np.ndarray, state: FleetState) -> None: ...


def rollout(
    params: Params,
    trials: int,
    streams: Streams,
    sink: Sink | None = None,
    rows: np.ndarray | None = None,
    first_trial: int = 0,
) -> FleetState:
    """Run one block of trials from the drop to the last landing (or the time limit).

    Without a sink the whole rollout runs in compiled code. With one, the same
    kernel is stepped from Python and the sink sees the trials ``rows`` of the
    block (numbered ``first_trial + rows``) after every step; the draws, and so
    the results, are the same either way.
    """
    state = initial_state(params, trials)
    args = (*_kernel_args(params, state), streams.process, streams.measurement)
    if sink is None:
        k = _rollout_kernel(0, params.max_steps, *args)
    else:
        rows = np.asarray(rows, dtype=np.int64)
        ids = first_trial + rows
        sink.snapshot(0.0, ids, state.take(rows))
        k = 0
        while k < params.max_steps:
            falling = _step_kernel(k, *args)
            k += 1
            sink.snapshot(k * params.dt_s, ids, state.take(rows))
            if falling == 0:
                break
    state.status[state.status == FALLING] = TIMED_OUT
    return replace(state, step=int(k))


def run(
    scenario: Scenario,
    trials: int | None = None,
    seed: int | None = None,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    stream_prefix: tuple[int, ...] = (),
    sink: Sink | None = None,
    log_trials: list[int] | None = None,
) -> tuple[Params, FleetState]:
    """Run all trials in fixed blocks, on ``workers`` threads (numba releases the GIL).

    Returns the params and one FleetState holding every trial in order. The
    result does not depend on ``workers``: each block draws from its own
    streams, addressed by (seed, *stream_prefix, block, subsystem).
    ``progress(done_trials, total_trials)`` is called as blocks finish.
    With a ``sink``, the blocks holding ``log_trials`` are stepped from Python
    and the sink sees those trials after every step (same draws, same results).
    """
    trials = scenario.trials if trials is None else int(trials)
    seed = scenario.seed if seed is None else int(seed)
    if trials < 1:
        raise ValueError("trials must be at least 1")
    params = build_params(scenario)
    plan = blocks(trials)
    results: list[FleetState | None] = [None] * len(plan)
    logged = sorted({int(t) for t in log_trials or ()}) if sink is not None else []
    if logged and (logged[0] < 0 or logged[-1] >= trials):
        raise ValueError(f"trials to log must lie in 0..{trials - 1}, got {log_trials}")

    def one(item: tuple[int, int, int]) -> tuple[int, FleetState]:
        b, start, count = item
        streams = Streams.for_block(seed, b, *stream_prefix)
        rows = np.array([t - start for t in logged if start <= t < start + count], dtype=np.int64)
        if rows.size:
            return b, rollout(params, count, streams, sink, rows, start)
        return b, rollout(params, count, streams)

    done = 0
    own = (workers or 1) > 1 and len(plan) > 1
    pool = ThreadPoolExecutor(max_workers=workers) if own else None
    try:
        if pool is None:
            outcomes = (one(item) for item in plan)
        else:
            outcomes = (f.result() for f in as_completed([pool.submit(one, it) for it in plan]))
        for b, st in outcomes:
            results[b] = st
            done += st.trials
            if progress is not None:
                progress(done, trials)
    finally:
        if own:
            pool.shutdown(wait=True, cancel_futures=True)
    return params, _concat(results)


def _concat(states: list[FleetState]) -> FleetState:
    if len(states) == 1:
        return states[0]
    first = states[0]
    arrays = {
        name: np.concatenate([getattr(s, name) for s in states], axis=0)
        for name, value in vars(first).items()
        if isinstance(value, np.ndarray)
    }
    return replace(first, step=max(s.step for s in states), **arrays)
