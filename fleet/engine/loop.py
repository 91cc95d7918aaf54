"""The engine: one step contract for every front end, and rollouts of blocks of trials.

The loop, in public pieces (docs/engine.md):

    state, params, streams = engine.start(scenario, trials=100, seed=1)
    while not engine.done(state):
        state, events = engine.step(state, params, streams, commands=None)
    res = engine.results(state, params)       # the same frames as fleet.simulate

:func:`step` advances every trial one ``dt`` and does everything a rollout
step does: drops, the ship, the channel, the shared current, terrain, landing
(rest, tilt, legs, impact), the broad and narrow phase of collisions, damage,
and the time limit. It does not modify the state it is given. A rollout is
the same compiled step looped in machine code (:func:`rollout`), returning to
Python only to decide collision candidates; a test shows a Python loop of
``step`` equals :func:`fleet.simulate` bit for bit.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, replace
from typing import NamedTuple, Protocol

import numpy as np

from fleet.engine import constants as C
from fleet.engine import precompile
from fleet.engine.attempts import fly_retries, landed_error
from fleet.engine.commands import Commands, check_kinds
from fleet.engine.draws import KernelStreams, as_rows, give, take
from fleet.engine.kernel import advance
from fleet.engine.params import Params, build_params
from fleet.engine.state import (
    FALLING,
    LANDED,
    PENDING,
    SHIP,
    SKIPPED,
    TIMED_OUT,
    VEHICLE,
    FleetState,
    Kernel,
    copy_record,
)
from fleet.engine.state import held_fix as _held_fix
from fleet.engine.state import zeros as state_zeros
from fleet.engine.streams import blocks, stream
from fleet.guidance.driver import Driver
from fleet.guidance.policies import PolicyFactory
from fleet.guidance.tracking import ShipTracker
from fleet.physics.acoustics.calibration import calibrate
from fleet.physics.acoustics.channel import initial_channel
from fleet.physics.acoustics.errors import draw_mounting
from fleet.physics.contact import (
    BroadState,
    Candidates,
    Contact,
    Contacts,
    broad_phase,
    obstacle_phase,
)
from fleet.physics.faults import draw_faults
from fleet.physics.ocean.currents import Water, init_field
from fleet.scenario.schema import Scenario

#: Candidate rows a rollout buffers before the narrow phase decides them (per vehicle, at least).
ROLLOUT_CANDIDATES = 64
#: and in one step (grown when a step finds more)
STEP_CANDIDATES = 8


class Streams(NamedTuple):
    """The random streams one block of trials draws from, one per noise source."""

    process: np.random.Generator
    measurement: np.random.Generator
    ship: np.random.Generator
    channel: np.random.Generator
    clock: np.random.Generator
    landing: np.random.Generator
    collision: np.random.Generator
    ballast: np.random.Generator
    current: np.random.Generator
    fault: np.random.Generator
    navigation: np.random.Generator
    site: np.random.Generator

    @classmethod
    def for_block(cls, seed: int, block: int, attempt: int = 0) -> Streams:
        """The streams of block ``block`` (trials 1000 b ..), keyed by (seed, block, subsystem).

        ``attempt`` a > 0 (a retry, fleet.engine.attempts): the sea's streams (the ship's wander, the shared
        current, the row's place on the site) are the block's own, the new bodies' (sway, fixes, clocks, legs, contacts, ballast, faults,
        the per-fix navigation errors) are keyed by (RETRY, a) as well; the trial's mounting misalignment is
        the first attempt's (kept by the caller, as is the row's place).
        """
        sea = (C.STREAM_SHIP, C.STREAM_CURRENT, C.STREAM_SITE)
        ids = (C.STREAM_PROCESS, C.STREAM_MEASUREMENT, C.STREAM_SHIP, C.STREAM_CHANNEL, C.STREAM_CLOCK,
               C.STREAM_LANDING, C.STREAM_COLLISION, C.STREAM_BALLAST, C.STREAM_CURRENT, C.STREAM_FAULT,
               C.STREAM_NAVIGATION, C.STREAM_SITE)  # fmt: skip
        key = () if attempt == 0 else (C.STREAM_RETRY, int(attempt))
        return cls(*(stream(seed, block, sub, *(() if sub in sea else key)) for sub in ids))


@dataclass(frozen=True)
class StepEvents:
    """What happened during one step (arrays over the events; trials are rows of the state).

    fixes: ``fix_trial``, ``fix_vehicle``, ``fix_time_s`` (arrival), ``fix_valid_s``,
    ``fix_offset_m`` (k, 2) offset from the target as measured.
    landings: ``landed`` (n, v) mask, ``landing_trial``, ``landing_vehicle``.
    replies: ``lost`` and ``garbled`` (n, v) replies lost or garbled in the step.
    contacts: the :class:`fleet.physics.contact.Contact` records that began in the step.
    """

    fix_trial: np.ndarray
    fix_vehicle: np.ndarray
    fix_time_s: np.ndarray
    fix_valid_s: np.ndarray
    fix_offset_m: np.ndarray
    landed: np.ndarray
    landing_trial: np.ndarray
    landing_vehicle: np.ndarray
    lost: np.ndarray
    garbled: np.ndarray
    contacts: tuple[Contact, ...]


class Sink(Protocol):
    """Receives the logged trials as a rollout goes (logs, plots).

    ``record(time_s, trials, state, rows)``: ``rows`` are the logged rows of the
    block's live ``state`` and ``trials`` their global numbers; called at the
    start (time 0) and after every step. A sink copies only what it writes.
    """

    def record(self, time_s: float, trials: np.ndarray, state: FleetState, rows: np.ndarray) -> None: ...


def initial_state(params: Params, trials: int, streams: Streams) -> FleetState:
    """Vehicles on deck at their release points; clocks, ship wander, legs, ballast and the water drawn."""
    p = params.kernel
    n, v = int(trials), params.vehicles
    drift_rate, random_sign, offset_sigma = params.clock
    offsets = offset_sigma * streams.clock.standard_normal((n, v))
    signs = streams.clock.standard_normal((n, v)) if random_sign else np.ones((n, v))
    wander = p.ship.wander_sigma_m * streams.ship.standard_normal((n, 2))
    ship = np.zeros(n, SHIP)
    ship["pos_m"] = ship["prev_m"] = p.ship.track_m[0] + wander
    ship["wander_m"] = wander
    ship["heading_rad"] = p.ship.heading_rad[0]
    ship["gps_t_s"] = -np.inf
    if p.nav is not None:
        ship["mount_rad"] = draw_mounting(params.scenario, n, streams.navigation)
    spread = params.scenario.deployment.targets.origin_spread_m
    if spread > 0:  # the row's place on the site (its seafloor read there: kernel.site_floor)
        ship["row_offset_m"] = spread * (2.0 * streams.site.random((n, 2)) - 1.0)
    veh = state_zeros((n, v), VEHICLE)
    veh["pos_m"] = veh["prev_pos_m"] = p.vehicles["release_m"]
    veh["next_fix_s"] = p.vehicles["drop_s"] + p.config.first_fix_s
    for name in ("fix_valid_s", "first_fix_s", "last_fix_s", "landing_time_s", "impact_speed_mps",
                 "impact_energy_j", "floor_depth_m", "slope_deg", "tilt_deg"):
        veh[name] = np.nan
    veh["status"] = PENDING
    for name in ("half_time_s", "half_depth_m", "steady_dive_mps"):
        veh[name] = np.nan
    veh["body_axis"][..., 2] = veh["prev_axis"][..., 2] = 1.0  # bodies hang nose down at release, at rest
    spread = params.dive_sigma_mps * streams.ballast.standard_normal((n, v))
    veh["trim_dive_mps"] = np.maximum(params.plan_dive_mps + spread, 0.05 * params.plan_dive_mps)
    veh["legs_failed"] = streams.landing.random((n, v)) < params.leg_failure_p
    clock_step = draw_faults(params.scenario, veh, streams.fault) if params.scenario.faults.active else None
    water = None
    if p.ou is not None:
        water = Water(*init_field(n, params.ou_modes, p.ou.sigma_mps, params.ou_length_m, streams.current))
    channel = None
    if p.channel is not None:
        channel = initial_channel(p.channel, n, p.vehicles["drop_s"], offsets, drift_rate * signs, clock_step)
    broad = BroadState.start(n, v) if p.bodies is not None else None
    return FleetState(step=0, dt_s=p.config.dt_s, kernel=Kernel(veh, ship, channel, water, broad))


def initial_episodes(params: Params, seeds) -> tuple[FleetState, list[Streams]]:
    """Episodes with streams of their own: trial e is trial 0 of a one-trial block of ``seeds[e]``.

    Returns the state of ``len(seeds)`` trials and each trial's streams; step
    it with ``advance_in_place(..., held=draws.stack([take(s) for s in
    streams]), collision_rng=[s.collision for s in streams])``, and trial e
    draws what a one-trial run of ``seeds[e]`` draws, whatever the others do
    (the environments' batches).
    """
    streams = [Streams.for_block(int(s), 0) for s in seeds]
    if len(streams) == 1:
        return initial_state(params, 1, streams[0]), streams
    return _concat([initial_state(params, 1, s) for s in streams]), streams


def start(scenario: Scenario, trials: int | None = None, seed: int | None = None) -> tuple[FleetState, Params, Streams]:
    """The loop's start: (state, params, streams) of one block of up to 1,000 trials.

    ``trials`` and ``seed`` default to the scenario's; the block draws what
    block 0 of :func:`fleet.simulate` draws, so start, step until done, then
    results gives the same landings and summary.
    """
    trials = scenario.trials if trials is None else int(trials)
    if not 1 <= trials <= C.BLOCK_TRIALS:
        raise ValueError(f"start() runs one block of 1 to {C.BLOCK_TRIALS} trials, got {trials}; use fleet.simulate")
    _require_rollout_only(scenario)
    params = build_params(scenario, seed)
    streams = Streams.for_block(params.seed, 0)
    return initial_state(params, trials, streams), params, streams


def _require_rollout_only(scenario: Scenario) -> None:
    """The ship's tracking and adaptive release (fleet.guidance.tracking) run inside rollouts only."""
    d = scenario.deployment
    if d.tracking or d.release == "adaptive":
        what = "deployment.tracking" if d.tracking else "deployment.release 'adaptive'"
        raise ValueError(f"{what} runs in rollouts (fleet.simulate, fleet run, sweeps, trades), not in the "
                         "step loop or the environments: turn it off to step the scenario")  # fmt: skip


def estimate_bytes(scenario: Scenario, trials: int, workers: int | None = None, logged: int = 0) -> int:
    """About how much memory a run of ``trials`` holds at its peak (bytes): the process, every trial's final
    state and the results' frames, the candidate buffers, the contacts and the logged trials' recordings
    (:func:`fleet.engine.budget.estimate`, which also estimates the time). An estimate for refusing what cannot
    fit, not a measurement."""
    from fleet.engine.budget import estimate

    return estimate(scenario, trials, workers, logged, check_cache=False).bytes


def held_fix(state: FleetState, params: Params) -> np.ndarray:
    """(trials, vehicles, 2) each vehicle's held fix: its offset from its own target as measured (m).

    What a controller may know, with ``state.vehicles.fix_valid_s`` (the fix's
    time of validity; NaN before the first), ``depth_m`` and ``dive_mps``
    (docs/engine.md, the observation contract).
    """
    return _held_fix(state.vehicles)


def done(state: FleetState) -> bool:
    """True when every vehicle has landed or timed out."""
    status = state.kernel.vehicles["status"]
    return not bool(np.any((status == FALLING) | (status == PENDING)))


def results(state: FleetState, params: Params):
    """The run's :class:`fleet.Results` (landings, contacts, summary) from a final state."""
    from fleet.metrics.results import Results

    return Results(scenario=params.scenario, params=params, state=state, seed=params.seed)


def _idle_until(veh: np.ndarray, params: Params, k: int) -> int:
    """The step during which the next body drops when none is in the water (``k`` when one is, or none waits):
    the first step j whose end, j dt + dt, passes the earliest waiting drop (the kernel's own test)."""
    status = veh["status"]
    if (status == FALLING).any():
        return k
    waiting = (status == PENDING).any(axis=0)
    if not waiting.any():
        return k
    first, dt = float(params.drop_s[waiting].min()), params.dt_s
    j = max(k, int(first // dt) - 1)
    while not j * dt + dt > first:
        j += 1
    return min(j, params.max_steps)


def _advance(k0: int, k_end: int, params: Params, kern: Kernel, cand: Candidates, streams: Streams, commands,
             stop_on_contact: bool, held: KernelStreams | None = None) -> int:  # fmt: skip
    """The compiled step(s), drawing from copies of the streams' states (fleet.engine.draws), or from ``held``."""
    if held is not None:
        return advance(k0, k_end, params.kernel, kern, cand, as_rows(held), commands, stop_on_contact)
    ks = take(streams)
    try:
        return advance(k0, k_end, params.kernel, kern, cand, as_rows(ks), commands, stop_on_contact)
    finally:
        give(streams, ks)


def _require_no_external(params: Params) -> None:
    ext = params.external
    if ext.any():
        names = sorted({params.group_names[g] for g in params.group_index[ext]})
        raise ValueError(f"group(s) {', '.join(names)} have control law 'external': drive them with "
                         "fleet.engine.step(..., commands=...), a policy (fleet evaluate) or the multi-agent "
                         "environment")  # fmt: skip


def _check_commands(params: Params, state: FleetState, commands) -> np.ndarray | None:
    ext = params.commanded
    if commands is None:
        _require_no_external(params)
        if ext.any():
            names = sorted({params.group_names[g] for g in params.group_index[ext]})
            raise ValueError(f"group(s) {', '.join(names)} have a policy law: pass commands=Driver(params, "
                             "trials)(state, params) (fleet.guidance.driver) to engine.step")  # fmt: skip
        return None
    if not isinstance(commands, Commands):
        commands = Commands.lateral_velocity(commands)  # a bare array: the loop's original contract
    check_kinds(params, commands)
    cmd = np.ascontiguousarray(commands.values, dtype=np.float64)
    want = (state.trials, state.vehicle_count, 2)
    if cmd.shape != want:
        raise ValueError(f"commands must have shape {want} (trials, vehicles, 2), got {cmd.shape}")
    if not np.isfinite(cmd[:, ext]).all():
        raise ValueError("commands hold NaN or infinite values")
    return cmd


def _contacts(params: Params, state: FleetState, cand: Candidates, judge: Contacts, rng, first_trial: int):
    """Decide the buffered candidates (redoing the last step's broad phase if it overflowed); empty the buffer."""
    found = int(cand.count[0])
    if found > len(cand.tau):  # the last step overflowed: redo it with room for all
        last = int(cand.step[-1])
        keep = int(np.searchsorted(cand.step, last))  # rows of earlier steps
        bigger = Candidates.empty(found, params.vehicles)
        for name in Candidates.ROWS:
            getattr(bigger, name)[:keep] = getattr(cand, name)[:keep]
        bigger.count[0] = keep
        k, bodies = state.kernel, params.kernel.bodies
        broad_phase(last, last * params.dt_s, bodies, k.vehicles, k.broad.order.copy(), bigger)
        if len(bodies.obstacles):
            obstacle_phase(last, bodies, k.vehicles, bigger)
        rows = bigger.rows(int(bigger.count[0]))
    else:
        rows = cand.rows(found)
    cand.count[0] = 0
    return judge.decide(rows.in_step_order(), state.touching, state.vehicles.damaged, rng, first_trial)


def _time_out(state: FleetState, k: int, params: Params) -> None:
    if k >= params.max_steps:
        status = state.vehicles.status
        status[(status == FALLING) | (status == PENDING)] = TIMED_OUT


def step(state: FleetState, params: Params, streams: Streams, commands=None) -> tuple[FleetState, StepEvents]:
    """Advance every trial one ``dt``: return the next state and the step's events; ``state`` is unchanged.

    ``commands``: a :class:`fleet.engine.commands.Commands` (values (trials,
    vehicles, 2) and their kind: lateral velocity, m/s east and north,
    saturated by ``max_lateral_speed_mps``, or a dynamic body's fin
    deflections, rad), or a bare array of lateral velocities, for the
    vehicles whose law is ``external`` (or a policy or camera law, with
    commands from :class:`fleet.guidance.driver.Driver`); other vehicles
    follow their scenario's law. A kind a vehicle does not take is refused.
    The narrow phase is ``params.judge``, built on the first step that needs it.
    """
    new, contacts = advance_in_place(state.copy(), params, streams, commands)
    return new, _events(state, new, contacts)


def advance_in_place(state: FleetState, params: Params, streams: Streams, commands=None,
                     held: KernelStreams | None = None, collision_rng=None) -> tuple[FleetState, tuple]:  # fmt: skip
    """:func:`step` without the copy: advance ``state``'s records in place; return (next state, new contacts).

    For callers that own their state (the environments); the next state shares
    ``state``'s arrays, and no :class:`StepEvents` are assembled. ``held``:
    the compiled step's stream states (``fleet.engine.draws.take(streams)``), kept
    by a caller that steps many times; the kernel then draws from them and
    the Generators in ``streams`` of those five streams fall behind (only the
    kernel draws from them after :func:`initial_state`). ``held`` may hold a
    row per trial (``fleet.engine.draws.stack``): then each trial draws from
    its own, and ``collision_rng`` is a list of one Generator per trial.
    """
    cmd = _check_commands(params, state, commands)
    kern = state.kernel
    cand = Candidates.empty(max(STEP_CANDIDATES * params.vehicles, 64) if params.collide else 1, params.vehicles)
    k = _advance(state.step, state.step + 1, params, kern, cand, streams, cmd, True, held)
    contacts = ()
    if cand.count[0]:
        rng = streams.collision if collision_rng is None else collision_rng
        contacts = tuple(_contacts(params, state, cand, params.judge, rng, 0))
    new = replace(state, step=k, contacts=state.contacts + contacts)
    _time_out(new, k, params)
    return new, contacts


def _events(old: FleetState, new: FleetState, contacts: tuple) -> StepEvents:
    a, b = old.vehicles, new.vehicles
    fix_i, fix_j = np.nonzero(b.fixes > a.fixes)
    landed = (b.status == LANDED) & (a.status != LANDED)
    land_i, land_j = np.nonzero(landed)
    lost = garbled = np.zeros(b.status.shape, np.int64)
    if new.channel is not None:
        lost = new.channel.vehicle["lost"] - old.channel.vehicle["lost"]
        garbled = new.channel.vehicle["garbled"] - old.channel.vehicle["garbled"]
    held = _held_fix(b)
    return StepEvents(fix_i, fix_j, b.last_fix_s[fix_i, fix_j], b.fix_valid_s[fix_i, fix_j], held[fix_i, fix_j],
                      landed, land_i, land_j, lost, garbled, contacts)  # fmt: skip


def rollout(params: Params, trials: int, streams: Streams, sink: Sink | None = None,
            rows: np.ndarray | None = None, first_trial: int = 0, policy: PolicyFactory | None = None,
            skip: np.ndarray | None = None, ship_from: np.ndarray | None = None) -> FleetState:  # fmt: skip
    """Run one block of trials from the drop to the last landing (or the time limit).

    Without a sink the whole rollout runs in compiled code, back in Python only
    to decide collision candidates. With one, the same kernel is stepped from
    Python and the sink sees the trials ``rows`` of the block (numbered
    ``first_trial + rows``) after every step; the draws, and so the results,
    are the same either way. Vehicles driven by policies (a policy law, or
    ``policy`` for the ``external`` ones) are stepped from Python too, their
    :class:`~fleet.guidance.driver.Driver` giving each step's commands.
    ``skip`` (trials, vehicles): bodies that never drop (a retry's, fleet.engine.attempts);
    ``ship_from`` (trials,) SHIP records whose mounting misalignment, calibration and row's place to keep
    (a retry's ship is the same ship, its bias and its estimate of it the same, on the same site).
    """
    state = initial_state(params, trials, streams)
    if skip is not None:
        state.kernel.vehicles["status"][skip] = SKIPPED
    if ship_from is not None:
        for name in ("mount_rad", "cal_b", "cal_on", "row_offset_m"):
            state.kernel.ship[name] = ship_from[name]
    calibrating = params.kernel.calibration is not None
    driver = Driver(params, trials, policy, block=first_trial // C.BLOCK_TRIALS)  # the block keys the cameras' draws
    tracker = ShipTracker(params, trials)
    stepped = sink is not None or driver.active or tracker.active
    kern = state.kernel
    judge = params.new_judge()
    cand = Candidates.empty(max(8192, ROLLOUT_CANDIDATES * params.vehicles) if judge else 1, params.vehicles)
    stop_on_contact = params.damage_speed_mps is not None
    if sink is not None:
        rows = np.asarray(rows, dtype=np.int64)
        ids = first_trial + rows
        sink.record(0.0, ids, state, rows)
    contacts: list[Contact] = []
    held = take(streams) if stepped else None  # stepped: the kernel's stream states held for the whole loop
    # steps with no body in the water need nothing from Python (a retry's wait for its drop): the kernel takes
    # them in one call, the same steps and draws; not with a sink (it records every step) or cameras (they draw)
    skip_idle = stepped and sink is None and driver.cameras is None
    idle_cmd = np.zeros((trials, params.vehicles, 2)) if driver.active else None
    k = 0
    while k < params.max_steps:
        if skip_idle and (idle := _idle_until(kern.vehicles, params, k)) > k:
            k = _advance(k, idle, params, kern, cand, streams, idle_cmd, stop_on_contact, held)
            continue
        if tracker.active:
            tracker.before(replace(state, step=k), params)
        cmd = driver(replace(state, step=k), params).values if driver.active else None
        k = _advance(k, k + 1 if stepped else params.max_steps, params, kern, cand, streams, cmd,
                     stop_on_contact, held)  # fmt: skip
        now = replace(state, step=k)
        if calibrating:  # a first body down: the ship surveys it and corrects its later fixes
            calibrate(params, now, params.seed, first_trial // C.BLOCK_TRIALS, first_trial)
        if tracker.active:
            tracker.after(now, params)
        if sink is not None:
            sink.record(k * params.dt_s, ids, now, rows)
        down = done(now)
        if cand.count[0] and (down or k >= params.max_steps or stepped or stop_on_contact
                              or cand.count[0] > len(cand.tau) // 2):  # fmt: skip
            contacts += _contacts(params, now, cand, judge, streams.collision, first_trial)
        if down:
            break
    if held is not None:
        give(streams, held)
    state = replace(state, step=k, contacts=tuple(contacts), release_m=tracker.release_m,
                    estimate_m=tracker.estimate_m)  # fmt: skip
    _time_out(state, params.max_steps, params)
    return state


def run(scenario: Scenario, trials: int | None = None, seed: int | None = None, workers: int | None = None,
        progress: Callable[[int, int], None] | None = None, sink: Sink | None = None,
        log_trials: list[int] | None = None, policy: PolicyFactory | None = None) -> tuple[Params, FleetState]:  # fmt: skip
    """Run all trials in fixed blocks, on ``workers`` threads (numba releases the GIL).

    Returns the params and one FleetState holding every trial in order. The
    result does not depend on ``workers``: each block draws from its own
    streams, addressed by (seed, block, subsystem). ``progress(done_trials,
    total_trials)`` is called as blocks finish. With a ``sink``, the blocks
    holding ``log_trials`` are stepped from Python and the sink sees those
    trials after every step (same draws, same results).
    """
    trials = scenario.trials if trials is None else int(trials)
    if trials < 1:
        raise ValueError("trials must be at least 1")
    logged = sorted({int(t) for t in log_trials or ()}) if sink is not None else []
    if logged and (logged[0] < 0 or logged[-1] >= trials):
        raise ValueError(f"trials to log must lie in 0..{trials - 1}, got {log_trials}")
    check = _require_no_external if policy is None else None
    # a step that must be compiled is compiled first, a second core helping (fleet.engine.precompile)
    helper = precompile.ahead(scenario, seed, check)
    try:
        params = build_params(scenario, seed)
    finally:
        if helper is not None:  # its work is done once the records (their eigenray tables) are built
            helper.stop()
    if check is not None:
        check(params)
    plan = blocks(trials)
    results: list[FleetState | None] = [None] * len(plan)

    def one(item: tuple[int, int, int]) -> tuple[int, FleetState]:
        b, first, count = item
        streams = Streams.for_block(params.seed, b)
        rows = np.array([t - first for t in logged if first <= t < first + count], dtype=np.int64)
        if rows.size:
            st = rollout(params, count, streams, sink, rows, first, policy=policy)
        else:
            st = rollout(params, count, streams, first_trial=first, policy=policy)
        if scenario.deployment.retry.max_attempts > 1:  # retries, later in the same trials' sea
            def fly(pa, sa, skip, ship_from):
                return rollout(pa, count, sa, first_trial=first, policy=policy, skip=skip, ship_from=ship_from)

            return b, fly_retries(params, st, fly, params.seed, b)
        return b, replace(st, attempt=np.zeros(st.kernel.vehicles.shape, dtype=np.int64),
                          attempt_error_m=landed_error(params, st)[None])

    finished = 0
    own = (workers or 1) > 1 and len(plan) > 1
    pool = ThreadPoolExecutor(max_workers=workers) if own else None
    try:
        if pool is None:
            outcomes = (one(item) for item in plan)
        else:
            outcomes = (f.result() for f in as_completed([pool.submit(one, it) for it in plan]))
        for b, st in outcomes:
            results[b] = st
            finished += st.trials
            if progress is not None:
                progress(finished, trials)
    except BaseException:  # Ctrl-C or an error: queued blocks do not start, running ones are not waited for
        if own:
            pool.shutdown(wait=False, cancel_futures=True)
        raise
    if own:
        pool.shutdown(wait=True)
    return params, _concat(results)


def _concat(states: list[FleetState]) -> FleetState:
    if len(states) == 1:
        return states[0]

    def join(recs):
        first = recs[0]
        if first is None:
            return None
        if isinstance(first, np.ndarray):
            if first.dtype.names is None:
                return np.concatenate(recs, axis=0)
            # records keep their padded, cache-line layout: numpy's concatenate packs a padded dtype (448 to
            # 408 bytes for VEHICLE), which numba types as another record and compiles another kernel for
            out = state_zeros((sum(len(r) for r in recs), *first.shape[1:]), first.dtype)
            return np.concatenate(recs, axis=0, out=out)
        return type(first)(*(join([r[f] for r in recs]) for f in range(len(first))))

    kernel = join([s.kernel for s in states])
    contacts = tuple(c for s in states for c in s.contacts)
    return replace(states[0], step=max(s.step for s in states), kernel=kernel, contacts=contacts, touching={},
                   release_m=join([s.release_m for s in states]), estimate_m=join([s.estimate_m for s in states]),
                   attempt=join([s.attempt for s in states]),
                   attempt_error_m=None if states[0].attempt_error_m is None else
                   np.concatenate([s.attempt_error_m for s in states], axis=1))  # fmt: skip


__all__ = ["Commands", "FleetState", "Params", "Sink", "StepEvents", "Streams", "advance_in_place", "build_params", "copy_record",
           "done", "held_fix",
           "initial_episodes", "initial_state", "results", "rollout", "run", "start", "step"]  # fmt: skip
