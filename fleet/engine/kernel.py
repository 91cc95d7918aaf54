"""The compiled step: one time step of every trial, as a table of contents of named processes.

:func:`advance` loops steps inside machine code (a rollout is one call; a
single step is ``k_end = k0 + 1``). Each step, for each trial: ``move_ship``,
``move_water``, then ``move_vehicles``: for each vehicle in the water its
command (the law on the fix it holds, or the caller's), ``move`` and
``land``; then the channel's events (``deliver_fixes``), then
``take_fixes``: the fixes due by the step's end reach the vehicles, for the
next step's law; then ``detect_contacts`` (the broad phase), while the
trial's records are still in cache.

Every function takes its subsystem's records, not their fields one by one:
``p`` the run's constants (:class:`fleet.engine.params.KernelParams`), ``s``
the state (:class:`fleet.engine.state.Kernel`), ``streams`` the random
streams' states (:class:`fleet.engine.draws.KernelStreams`), ``commands``
(trials, vehicles, 2) or None. Features are records that are None when a
scenario does not use them (the channel, terrain, the shared current, the
depth profile, bodies to check, commands); numba compiles one kernel per
combination and removes what is None, so the study's case runs the bare
kinematic loop.

Random draws, per stream, in this order (part of the reproducibility
contract, docs/decisions/0001): the ship stream, two normals per trial per
step when the ship wanders; the current stream, two normals per mode per
trial per step; the process stream, two normals per falling vehicle per step
(trial-major, then vehicle); the channel stream, a fixed set per reply in
event order; the measurement stream, two normals per thesis_hold fix, taken
at the end of the step (trial-major, then vehicle). Draws are made whatever
the noise strength, so sweeps keep their common random numbers.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from fleet.engine.draws import normal, trial_streams
from fleet.engine.jit import compiled, optional
from fleet.engine.state import Status
from fleet.guidance.control import Law, hold_angle, saturate, study_law
from fleet.physics.acoustics.calibration import calibration_due
from fleet.physics.acoustics.channel import pickup
from fleet.physics.acoustics.errors import from_transducer, measured
from fleet.physics.acoustics.events import deliver_fixes
from fleet.physics.acoustics.usbl import seen_from_target, thesis_next_fix, true_angle
from fleet.physics.contact.broad import closing, detect_contacts
from fleet.physics.faults import fix_lost, stuck
from fleet.physics.landing import (
    UPRIGHT,
    Landing,
    Path,
    descend,
    impact,
    rest_pose,
    shape_of,
    turn_of,
)
from fleet.physics.ocean.currents import drift_velocity, move_water
from fleet.physics.ocean.seafloor import site_floor
from fleet.physics.ship import move_ship, wander_coefficients
from fleet.physics.vehicles.dynamic import (
    integrate,
    reach_below,
    restore_body,
    save_body,
    substeps_of,
)
from fleet.physics.vehicles.kinematic import dive_rate


class Span(NamedTuple):
    """The step being taken: its start and end times (s) and sqrt(dt)."""

    t: float
    end_t: float
    sqdt: float


class Motion(NamedTuple):
    """A vehicle's motion over a step: its command (c1, c2: lateral velocity m/s, or fin deflections rad), the
    water's velocity (cu, cv m/s) and the step's white displacement per sqrt(s) (sig1, sig2)."""

    c1: float
    c2: float
    cu: float
    cv: float
    sig1: float
    sig2: float


@compiled(nogil=True)
def advance(k0, k_end, p, s, cand, streams, commands, stop_on_contact):
    """Advance every trial in place from step ``k0`` until all are down or step ``k_end``.

    ``cand``: the candidate buffer (:class:`fleet.physics.contact.broad.Candidates`).
    ``streams``: the
    :class:`fleet.engine.draws.KernelStreams` as rows, one the trials share in
    turn or one per trial (:func:`fleet.engine.draws.trial_streams`). Returns the step reached. It returns early, after a step, when the broad
    phase found candidates and ``stop_on_contact`` is set (contacts act on
    the dynamics) or the buffer is half full: the caller decides them and
    calls again.
    """
    veh = s.vehicles
    vp = p.vehicles
    n, v = veh.shape
    dt = p.config.dt_s
    sqdt = math.sqrt(dt)
    k = k0
    while k < k_end:
        t = k * dt
        span = Span(t, t + dt, sqdt)
        dropped = 0  # vehicles drop in index order
        while dropped < v and vp[dropped].drop_s < span.end_t:
            dropped += 1
        busy = (v - dropped) * n
        found = 0
        wa, wb = wander_coefficients(p.ship, dt)
        ship_moves = wb > 0.0 or p.ship.track_s.shape[0] > 1
        for i in range(n):
            ts = trial_streams(streams, i)
            if ship_moves:
                move_ship(s.ship[i], span.end_t, wa, wb, p.ship, ts.ship)
            move_water(p.ou, i, dt, s.water, ts.current)
            falling, dirty, closed = move_vehicles(p, s, ts, commands, i, span, dropped)
            busy += falling
            deliver_fixes(p.channel, p, s, ts, i, t, dt, dirty)
            take_fixes(p, s, ts, i, span.end_t, dropped)
            found += detect_contacts(p.bodies, k, t, i, veh, s.broad, cand, dirty, closed)
        k += 1
        if found > 0 and (stop_on_contact or cand.count[0] > cand.trial.shape[0] // 2):
            break
        if calibration_due(p.calibration, s):  # a first body is down: the ship calibrates (in Python)
            break
        if busy == 0:
            break
    return k


@compiled(inline=True)
def move_vehicles(p, s, streams, commands, i, span, dropped):
    """Every vehicle of trial i in the water; returns (vehicles still falling, any dropped or landed, closing).

    ``closing``: with bodies to check, the most any pair can have closed over
    the step (:func:`fleet.physics.contact.broad.closing`), from the moves just made.
    """
    veh = s.vehicles
    vp = p.vehicles
    floor = site_floor(p.floor, s.ship[i].row_offset_m)  # the seafloor under this trial's row, once a step
    falling = 0
    dirty = False
    dh, lo, hi = 0.0, math.inf, -math.inf
    for j in range(dropped):
        r = veh[i, j]
        st = r.status
        if st == Status.PENDING:  # dropped during this step
            r.status = Status.FALLING
            start = max(span.t, vp[j].drop_s)
            dirty = True
            deliver_fix(s.channel, p, s, streams, i, j, start, True)
            see_fix(s.channel, r)
        elif st == Status.SKIPPED:  # a retry its target did not need: never in the water
            continue
        elif st != Status.FALLING:  # resting: it stays where it is
            remember(p.previous, r)
            lo, hi = min(lo, 0.0), max(hi, 0.0)
            continue
        else:
            start = span.t
        if move_vehicle(p, s, streams, commands, floor, i, j, start, span):
            dirty = True
        else:
            falling += 1
        dh, lo, hi = closing(p.bodies, r, dh, lo, hi)
    return falling, dirty, (max(2.0 * dh, hi - lo) if falling > 0 or dirty else -1.0)


@compiled(inline=True)
def move_vehicle(p, s, streams, commands, floor, i, j, start, span):
    """Vehicle j of trial i over [start, span.end_t): command, move, land; returns True at touchdown.

    ``floor``: the seafloor under the trial's row (:func:`fleet.physics.ocean.seafloor.site_floor`; None: flat).

    The fix it acts on is the one held at the step's start (:func:`take_fixes`). A vehicle of
    the dynamic model moves as a body (:func:`move_body`); the others here.
    """
    r = s.vehicles[i, j]
    pj = p.vehicles[j]
    cfg = p.config
    d = r.depth_m
    x = r.pos_m[0]
    y = r.pos_m[1]
    remember(p.previous, r)
    c1, c2 = command_of(commands, i, j, pj, r)
    c1, c2 = stuck(p.faults, r, d, c1, c2)
    vx, vy, speed2 = saturate(c1, c2, pj.vmax_mps)  # (fin commands are never saturated: vmax is inf)
    avail = span.end_t - start
    cu, cv, drifting = drift_velocity(s.water, p.profile, p.sea, i, 0.5 * (start + span.end_t), x, y, d)  # here, now
    noise = pj.noise_m_per_sqrt_s
    n1 = normal(streams.process)
    n2 = normal(streams.process)
    body, touched = move_body(p.dynamic, p, floor, j, r, pj, Motion(vx, vy, cu, cv, noise * n1, noise * n2), start,
                              avail, span.sqdt)  # fmt: skip
    if body:
        return touched
    zdot = dive_rate(pj.model, speed2, r.trim_dive_mps)
    h, touchdown = descend(floor, p.shapes, shape_of(p.shapes, j, r.legs_failed),
                           Path(x, y, d, zdot, vx + cu, vy + cv, noise * n1, noise * n2), avail, cfg.depth_m,
                           UPRIGHT)  # fmt: skip
    sig = noise * (span.sqdt if h == cfg.dt_s else math.sqrt(h))
    if drifting:
        x += cu * h
        y += cv * h
    x += vx * h + sig * n1
    y += vy * h + sig * n2
    r.pos_m[0] = x
    r.pos_m[1] = y
    r.vel_mps[0] = vx
    r.vel_mps[1] = vy
    r.dive_mps = zdot
    half_way(r, cfg, start, h, d, zdot * h)
    if not touchdown:
        r.depth_m = d + zdot * h
        return False
    lateral2 = speed2
    if drifting:  # over the ground: commanded plus the water's motion
        lateral2 = (vx + cu) * (vx + cu) + (vy + cv) * (vy + cv)
    land(p, floor, j, r, pj, (x, y), (zdot, lateral2), start + h, UPRIGHT, cfg.depth_m)
    return True


def _kernel_law(commands, i, j, pj, r):
    if r.damaged:
        return 0.0, 0.0
    return study_law(pj, r.filt_rad, r.held_rad[0], r.held_rad[1])


@optional(_kernel_law)
def command_of(commands, i, j, pj, r):
    """Vehicle j of trial i's command before saturation: the kernel's law (:func:`fleet.guidance.control.study_law`)
    or, for a vehicle whose law's commands come in (``pj.commanded``), ``commands[i, j]`` (lateral velocity, or
    fin deflections for a dynamic body without its inner loop). A damaged vehicle no longer steers."""
    if r.damaged:
        return 0.0, 0.0
    if pj.commanded:
        return commands[i, j, 0], commands[i, j, 1]
    return study_law(pj, r.filt_rad, r.held_rad[0], r.held_rad[1])


def _no_body(dyn, p, floor, j, r, pj, m, start, avail, sqdt):
    return False, False


@optional(_no_body)
def move_body(dyn, p, floor, j, r, pj, m, start, avail, sqdt):
    """(moved as a body, touched down): vehicle j of the dynamic model over ``avail`` s from ``start``.

    The body is integrated over the step (:func:`fleet.physics.vehicles.dynamic.integrate`;
    (m.c1, m.c2) its commands: lateral velocity or fin deflections), the nose
    follows the step's mean velocity for the touchdown search, and a step
    that ends on the bottom is integrated again to the touchdown instant, so
    impact speed and energy are the body's there. (m.sig1, m.sig2): the step's
    white displacement per sqrt(s), as in the kinematic models. Returns
    (False, False) for a vehicle of another model, and always without
    dynamic vehicles (``dyn`` None).
    """
    dp = dyn[j]
    if not dp.dynamic:
        return False, False
    cfg = p.config
    x, y, d = r.pos_m[0], r.pos_m[1], r.depth_m
    inner = dp.inner_loop
    c1, c2 = m.c1, m.c2
    if r.damaged or pj.law == Law.none or not dp.steer:  # no steering: the fins rest at neutral
        c1 = c2 = 0.0
        inner = False
    saved = save_body(r)
    dx, dy, dz = integrate(dp, r, m.cu, m.cv, c1, c2, inner, avail, substeps_of(dp, avail))
    turn = turn_of(r.body_axis[0], r.body_axis[1], r.body_axis[2])  # the mesh turned with the body (step's end)
    bottom = cfg.depth_m - reach_below(dp, turn)  # where the reference stops on a flat floor
    h, touchdown = descend(floor, p.shapes, shape_of(p.shapes, j, r.legs_failed),
                           Path(x, y, d, dz / avail, dx / avail, dy / avail, m.sig1, m.sig2), avail, bottom,
                           turn)  # fmt: skip
    if touchdown and h < avail:
        restore_body(r, saved)
        dx = dy = dz = 0.0
        if h > 0.0:
            dx, dy, dz = integrate(dp, r, m.cu, m.cv, c1, c2, inner, h, substeps_of(dp, h))
        turn = turn_of(r.body_axis[0], r.body_axis[1], r.body_axis[2])  # as it is at the touchdown instant
        bottom = cfg.depth_m - reach_below(dp, turn)
    root = sqdt if h == cfg.dt_s else math.sqrt(h)
    x += dx + m.sig1 * root
    y += dy + m.sig2 * root
    r.pos_m[0] = x
    r.pos_m[1] = y
    ux, uy, uz = r.body_vel_mps[0], r.body_vel_mps[1], r.body_vel_mps[2]
    r.vel_mps[0] = ux - m.cu
    r.vel_mps[1] = uy - m.cv
    r.dive_mps = uz
    half_way(r, cfg, start, h, d, dz)
    if not touchdown:
        r.depth_m = d + dz
        return True, False
    land(p, floor, j, r, pj, (x, y), (uz, ux * ux + uy * uy), start + h, turn, bottom)
    return True, True


@compiled(inline=True)
def half_way(r, cfg, start, h, d, dz):
    """Note when and where the reference passes half the nominal depth (for the steady dive rate)."""
    half = 0.5 * cfg.depth_m
    if d < half <= d + dz and math.isnan(r.half_time_s):
        r.half_time_s = start + h * (half - d) / dz
        r.half_depth_m = half


@compiled(inline=True)
def take_fixes(p, s, streams, i, end_t, dropped):
    """At the step's end, every vehicle of trial i still falling takes or receives its fix.

    The law acts on it from the next step, so a controller that reads the
    state between steps knows what the built-in law will know.
    """
    veh = s.vehicles
    for j in range(dropped):
        if veh[i, j].status == Status.FALLING:
            deliver_fix(s.channel, p, s, streams, i, j, end_t, False)
            see_fix(s.channel, veh[i, j])


def _thesis_fix(chan, p, s, streams, i, j, when, at_start):
    """The study's sample-and-hold: the angle from the ship, plus bearing noise, when due (and not lost to a
    fault: then the vehicle holds its fix until the next is due), held as measured: the ship from the
    vehicle's target, the angle and the depth (the vehicle's true depth: the idealisation of thesis_hold),
    whose offset :func:`fleet.engine.state.held_fix` gives; the ship at (sx, sy), at the step's start or
    end (``at_start``). The law's angle is the measurement seen from above the target
    (:func:`fleet.physics.acoustics.usbl.seen_from_target`), computed here once per fix. With systematic
    errors (``p.nav``) the angle is that of the direction the ship measures (fleet.physics.acoustics.errors)."""
    r = s.vehicles[i, j]
    if when >= r.next_fix_s:
        sh = s.ship[i]
        sx, sy = (sh.prev_m[0], sh.prev_m[1]) if at_start else (sh.pos_m[0], sh.pos_m[1])
        cfg = p.config
        pj = p.vehicles[j]
        d = r.depth_m
        g_meas = streams.measurement
        ux, uy, uz = from_transducer(p.nav, r.pos_m[0] - sx, r.pos_m[1] - sy, d)
        ux, uy, uz, _ = measured(p.nav, sh, ux, uy, uz, streams.navigation)
        mx = true_angle(ux, uz) + cfg.bearing_sigma_rad * normal(g_meas)
        my = true_angle(uy, uz) + cfg.bearing_sigma_rad * normal(g_meas)
        r.next_fix_s = thesis_next_fix(when, d, cfg.sound_speed_mps)
        if fix_lost(p.faults, r):
            return
        bx, by = sx - pj.target_m[0], sy - pj.target_m[1]  # the ship from the target
        r.fix_base_m[0] = bx  # the held fix as measured: its offset is fix_base_m + d tan(fix_rad) (held_fix)
        r.fix_base_m[1] = by
        r.fix_rad[0] = mx
        r.fix_rad[1] = my
        r.fix_depth_m = d
        count_fix(r, when, when)
        # the law's angle: the measurement seen from above the target, held to the next fix (see_fix: nothing)
        r.held_rad[0] = seen_from_target(mx, bx, d)
        r.held_rad[1] = seen_from_target(my, by, d)


@optional(_thesis_fix)
def deliver_fix(chan, p, s, streams, i, j, when, at_start):
    """Vehicle j of trial i takes the fix due by ``when``: one that reached it over the channel (unless a
    fault loses it: :func:`fleet.physics.faults.fix_lost`).

    Without a channel (``chan`` None: thesis_hold timing) the fix is the
    study's sample-and-hold of the angle from the ship instead.
    """
    r = s.vehicles[i, j]
    got, ox, oy, valid, arrived = pickup(chan.vehicle[i, j], when)
    if got and not fix_lost(p.faults, r):
        r.fix_base_m[0] = ox  # the offset itself (fix_rad and fix_depth_m stay 0: state.held_fix)
        r.fix_base_m[1] = oy
        count_fix(r, arrived, valid)


def _held(chan, r):
    return


@optional(_held)
def see_fix(chan, r):
    """The angle the law acts on next (vehicle record r's ``held_rad``, :func:`fleet.guidance.control.hold_angle`):
    on the channel, the held fix seen at the vehicle's depth now, after every step and a fix at the drop.

    Without a channel (thesis_hold) the angle measured at the fix is held: :func:`_thesis_fix` sets it.
    """
    hold_angle(r, r.depth_m)


def _forget(previous, r):
    return


@optional(_forget)
def remember(previous, r):
    """Keep where vehicle record r starts the step (the channel and the broad phase interpolate in it), and
    its body's axis (the narrow phase turns a dynamic body's mesh with it)."""
    r.prev_pos_m[0] = r.pos_m[0]
    r.prev_pos_m[1] = r.pos_m[1]
    r.prev_depth_m = r.depth_m
    r.prev_axis[0] = r.body_axis[0]
    r.prev_axis[1] = r.body_axis[1]
    r.prev_axis[2] = r.body_axis[2]


@compiled
def _age_integral(since, until, valid):
    """Integral of a held fix's age (t - valid) from ``since`` to ``until`` (s^2)."""
    a0 = since - valid
    a1 = until - valid
    return 0.5 * (a1 * a1 - a0 * a0)


@compiled
def count_fix(r, arrived, valid):
    """Bookkeeping of a fix arriving at vehicle record r: count, gaps, the age of the fix it replaces."""
    nf = r.fixes
    if nf == 0:
        r.first_fix_s = arrived
    else:
        last = r.last_fix_s
        r.max_gap_s = max(r.max_gap_s, arrived - last)
        r.age_sum_s += _age_integral(last, arrived, r.fix_valid_s)
        r.held_s += arrived - last
    r.last_fix_s = arrived
    r.fix_valid_s = valid
    r.fixes = nf + 1


@compiled
def land(p, floor, j, r, pj, at, hit, when, turn, flat_rest):
    """Touchdown at ``at`` (x, y): the body comes to rest or tips, its legs level it, its impact
    (docs/engine.md; fleet.physics.landing.rest_pose), once per touchdown.

    ``floor``: the seafloor under the trial's row (:func:`fleet.physics.ocean.seafloor.site_floor`; None: flat).
    ``hit``: (dive rate, lateral speed squared) at touchdown; ``turn``: the
    body's :class:`fleet.physics.landing.Turn` at touchdown (a dynamic body's; the pose it settles from);
    ``flat_rest``: where the reference rests on a flat floor. The body's axis at rest goes to ``body_axis``.
    """
    zdot, lateral2 = hit
    failed = r.legs_failed  # its legs stay folded (a body without legs: the same shape either way)
    pose = rest_pose(p.shapes, floor, j, turn, Landing(at[0], at[1], flat_rest, p.config.depth_m,
                                                         0.0 if failed else pj.leg_travel_m, failed))  # fmt: skip
    r.pos_m[0] = pose.x
    r.pos_m[1] = pose.y
    r.depth_m = pose.depth_m
    r.floor_depth_m = pose.ground_m
    r.slope_deg = pose.slope_deg
    r.tilt_deg = pose.tilt_deg
    r.stable = pose.stable
    r.body_axis[0] = pose.ex
    r.body_axis[1] = pose.ey
    r.body_axis[2] = pose.ez
    r.status = Status.LANDED
    r.landing_time_s = when
    if when > r.half_time_s:  # the mean rate over the second half of the descent (NaN if it never got there)
        r.steady_dive_mps = (pose.depth_m - r.half_depth_m) / (when - r.half_time_s)
    speed, energy = impact(pj.mass_kg, pj.added_axial_kg, pj.added_lateral_kg, zdot, lateral2)
    r.impact_speed_mps = speed
    r.impact_energy_j = energy
    if r.fixes > 0:  # the last fix's age, held until touchdown
        r.age_sum_s += _age_integral(r.last_fix_s, when, r.fix_valid_s)
        r.held_s += when - r.last_fix_s
