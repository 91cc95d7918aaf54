"""The engine: a pure step over the batch state, and rollouts of blocks of trials.

Read ``_advance`` as the table of contents of one step: for every falling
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
from fleet.acoustics.channel import (
    CC_DL,
    CC_DL_S,
    CC_SLOT,
    CH_NEXT,
    CH_TX0E,
    CH_TX0S,
    CH_TX1E,
    CH_TX1S,
    N_CHF,
    N_CHI,
    N_FL,
    channel_constants,
    channel_step,
    inflight_capacity,
)
from fleet.acoustics.presets import clock_drift_ppm, resolve_usbl
from fleet.acoustics.usbl import thesis_next_fix, true_angle
from fleet.collisions import (
    CAND_A,
    CAND_A0,
    CAND_A1,
    CAND_B,
    CAND_B0,
    CAND_B1,
    CAND_LANDED_A,
    CAND_LANDED_B,
    CAND_STEP,
    CAND_TAU,
    CAND_TRIAL,
    N_CAND,
    NarrowPhase,
    broad_phase,
    obstacle_phase,
)
from fleet.deployment import build_plan
from fleet.guidance import LAW_CODES
from fleet.guidance.control import command, filter_coefficient, low_pass, saturate
from fleet.ocean.currents import field_velocity, init_field, profile_velocity
from fleet.ocean.seafloor import build_heightfield, floor_depth
from fleet.rng import blocks, stream
from fleet.scenario.schema import Scenario
from fleet.state import FALLING, LANDED, PENDING, TIMED_OUT, FleetState
from fleet.vehicles import MODEL_CODES
from fleet.vehicles.bodies import body_mesh, bounding_radius, obstacle_mesh_of
from fleet.vehicles.kinematic import dive_rate, step_to_bottom


class Params(NamedTuple):
    """Numbers the kernel needs, derived from a Scenario (shapes: (v,) per vehicle)."""

    dt_s: float
    bottom_m: float
    sound_speed_mps: float
    bearing_sigma_rad: float
    first_fix_s: float
    max_steps: int
    timing: int  # TIMING_* code
    model: np.ndarray  # (v,) int64 motion-model code
    law: np.ndarray  # (v,) int64 control-law code
    nominal_dive_mps: np.ndarray  # (v,) float
    gain: np.ndarray  # (v,) float, 1/rad
    kf: np.ndarray  # (v,) float, filter coefficient
    vmax_mps: np.ndarray  # (v,) float, inf when unsaturated
    noise_mps: np.ndarray  # (v,) float, combined current + sway strength
    group_index: np.ndarray  # (v,) int64, index into group_names
    group_names: tuple[str, ...]
    target_m: np.ndarray  # (v, 2)
    release_m: np.ndarray  # (v, 2)
    drop_s: np.ndarray  # (v,)
    track_m: np.ndarray  # (w, 2) ship waypoints
    track_s: np.ndarray  # (w,) times at the waypoints
    ship: np.ndarray  # (3,) wander sigma (m), wander tau (s), unused
    clock: np.ndarray  # (3,) drift (1/s, fraction), random sign (0/1), sync offset sigma (s)
    cc: np.ndarray  # channel constants (fleet.acoustics.channel.CC_*)
    inflight: int  # replies one vehicle can have in flight
    floor_grid: np.ndarray  # (ny, nx) seafloor depth (m); (1, 1) when flat
    floor_geo: np.ndarray  # (3,) x0, y0, dx of the grid; dx = 0 when flat
    legs: np.ndarray  # (v,) bool, body with legs
    legs_max_slope_deg: np.ndarray  # (v,)
    leg_failure_p: np.ndarray  # (v,)
    mass_kg: np.ndarray  # (v,)
    collide: bool  # check contacts
    radius_m: np.ndarray  # (v,) bounding radius of each body
    meshes: tuple  # distinct body meshes (trimesh), folded then deployed per group
    mesh_folded: np.ndarray  # (v,) index into meshes in the water
    mesh_deployed: np.ndarray  # (v,) index into meshes on the bottom
    damage: np.ndarray  # (2,) damage on (0/1), damage speed (m/s)
    obstacles: np.ndarray  # (o, 7) bounding-sphere centre, radius, mesh origin (z up)
    obstacle_mesh: np.ndarray  # (o,) index into meshes
    mesh_lowest_m: np.ndarray  # (meshes,) z of each mesh's lowest point (the vehicle's reference)
    dive_sigma_mps: np.ndarray  # (v,) spread of the nominal dive rate
    ou: np.ndarray  # (4,) shared field on (0/1), sigma (m/s), tau (s), correlation length (m)
    ou_modes: int
    profile: np.ndarray  # (3, P) depths, east, north; P = 0 when off


TIMING_THESIS, TIMING_TWO_WAY, TIMING_ONE_WAY = 0, 1, 2
TIMING_CODES = {"thesis_hold": TIMING_THESIS, "two_way": TIMING_TWO_WAY, "one_way": TIMING_ONE_WAY}


def build_params(scenario: Scenario) -> Params:
    """Flatten a scenario's groups into per-vehicle arrays; add the drop plan and channel."""
    dt = scenario.time.dt_s
    cols: dict[str, list] = {k: [] for k in ("model", "law", "zdot", "gain", "kf", "vmax", "noise", "group")}
    current = scenario.ocean.current
    sigma_w = current.sigma_mps if "white" in current.kinds else 0.0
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
    nav = scenario.navigation
    usbl = resolve_usbl(nav)
    plan = build_plan(scenario)
    reach = float(np.max(np.hypot(*(plan.release_m - plan.track_m[0]).T))) + scenario.ocean.depth_m
    far = usbl.max_range_m if math.isfinite(usbl.max_range_m) else 1.5 * reach
    timeout = nav.timeout_s or 2 * far / scenario.ocean.sound_speed_mps + nav.turnaround_s + nav.pulse_s
    clock = nav.clock
    floor = build_heightfield(scenario.ocean.seafloor, scenario.ocean.depth_m)
    bodies = [g.body for g in scenario.fleet.values() for _ in range(g.count)]
    meshes, folded, deployed = [], [], []
    for g in scenario.fleet.values():
        mf, md = body_mesh(g.body, deployed=False), body_mesh(g.body, deployed=True)
        meshes += [mf, md]
        folded += [len(meshes) - 2] * g.count
        deployed += [len(meshes) - 1] * g.count
    # a vehicle's position is its body's lowest point (where it first touches the seafloor)
    lowest = [float(m.vertices[:, 2].min()) for m in meshes]
    radius = [max(bounding_radius(meshes[a], (0.0, 0.0, lowest[a])), bounding_radius(meshes[b], (0.0, 0.0, lowest[b])))
              for a, b in zip(folded, deployed, strict=True)]  # fmt: skip
    obstacles, obstacle_mesh = [], []
    for ob in scenario.ocean.seafloor.obstacles:
        mesh = obstacle_mesh_of(ob)
        ox, oy = ob.position_m
        ground = float(floor.depth_at(ox, oy)) if floor is not None else scenario.ocean.depth_m
        origin = np.array([ox, oy, -ground])
        centre = origin + mesh.bounds.mean(axis=0)
        r = float(np.max(np.linalg.norm(mesh.vertices - mesh.bounds.mean(axis=0), axis=1)))
        obstacles.append([*centre, r, *origin])
        lowest.append(0.0)  # an obstacle's origin is already its base
        meshes.append(mesh)
        obstacle_mesh.append(len(meshes) - 1)
    return Params(
        dt_s=dt,
        bottom_m=scenario.ocean.depth_m,
        sound_speed_mps=scenario.ocean.sound_speed_mps,
        bearing_sigma_rad=usbl.bearing_sigma_rad,
        first_fix_s=nav.first_fix_s,
        max_steps=scenario.max_steps,
        timing=TIMING_CODES[nav.timing],
        model=np.asarray(cols["model"], dtype=np.int64),
        law=np.asarray(cols["law"], dtype=np.int64),
        nominal_dive_mps=np.asarray(cols["zdot"], dtype=np.float64),
        gain=np.asarray(cols["gain"], dtype=np.float64),
        kf=np.asarray(cols["kf"], dtype=np.float64),
        vmax_mps=np.asarray(cols["vmax"], dtype=np.float64),
        noise_mps=np.asarray(cols["noise"], dtype=np.float64),
        group_index=np.asarray(cols["group"], dtype=np.int64),
        group_names=tuple(scenario.fleet),
        target_m=plan.target_m,
        release_m=plan.release_m,
        drop_s=plan.drop_s,
        track_m=plan.track_m,
        track_s=plan.track_s,
        ship=np.array([scenario.ship.wander_sigma_m, scenario.ship.wander_tau_s, 0.0]),
        clock=np.array([
            clock_drift_ppm(clock) * 1e-6,
            1.0 if clock.drift_sign == "random" else 0.0,
            clock.sync_offset_sigma_s,
        ]),  # fmt: skip
        cc=channel_constants(scenario, usbl, timeout),
        floor_grid=np.full((1, 1), scenario.ocean.depth_m) if floor is None else floor.depth_m,
        floor_geo=np.zeros(3) if floor is None else np.array([floor.x0, floor.y0, floor.dx]),
        legs=np.array([b.kind == "lander_legs" for b in bodies]),
        legs_max_slope_deg=np.array([b.legs_max_slope_deg for b in bodies]),
        leg_failure_p=np.array([b.leg_failure_probability for b in bodies]),
        mass_kg=np.array([b.mass_kg for b in bodies]),
        collide=bool(scenario.collisions.enabled and (len(bodies) > 1 or obstacles)),
        obstacles=np.asarray(obstacles, dtype=float).reshape(-1, 7),
        obstacle_mesh=np.asarray(obstacle_mesh, dtype=np.int64),
        mesh_lowest_m=np.asarray(lowest, dtype=float),
        ou=np.array([1.0 if "ou" in current.kinds else 0.0, current.ou.sigma_mps, current.ou.tau_s,
                     current.ou.correlation_length_m]),  # fmt: skip
        ou_modes=current.ou.modes if "ou" in current.kinds else 1,
        profile=(np.array([current.profile.depths_m, current.profile.east_mps, current.profile.north_mps], dtype=float)
                 if "profile" in current.kinds else np.zeros((3, 0))),  # fmt: skip
        dive_sigma_mps=np.array([g.dive_rate_sigma_mps for g in scenario.fleet.values() for _ in range(g.count)]),
        radius_m=np.asarray(radius, dtype=float),
        meshes=tuple(meshes),
        mesh_folded=np.asarray(folded),
        mesh_deployed=np.asarray(deployed),
        damage=np.array([1.0 if scenario.collisions.outcome == "damage" else 0.0,
                         scenario.collisions.damage_speed_mps]),  # fmt: skip
        inflight=inflight_capacity(far / scenario.ocean.sound_speed_mps, _shortest_cycle(scenario)),
    )


def _shortest_cycle(scenario: Scenario) -> float:
    """The shortest time between two transmissions of one vehicle (s)."""
    nav = scenario.navigation
    if nav.timing == "one_way":
        return nav.slot_s * scenario.vehicles_per_trial
    return 2.0 * scenario.ocean.depth_m / scenario.ocean.sound_speed_mps + nav.turnaround_s


@njit(inline="always", cache=True)
def _track_at(track_m, track_s, t, axis):
    """The ship track's position at time t (holds at the ends)."""
    w = track_s.shape[0]
    if w == 1 or t <= track_s[0]:
        return track_m[0, axis]
    for s in range(1, w):
        if t <= track_s[s]:
            f = (t - track_s[s - 1]) / (track_s[s] - track_s[s - 1])
            return track_m[s - 1, axis] + f * (track_m[s, axis] - track_m[s - 1, axis])
    return track_m[w - 1, axis]


@njit(inline="always", cache=True)
def _age_integral(since, until, valid):
    """Integral of a held fix's age (t - valid) from ``since`` to ``until`` (s^2)."""
    a0 = since - valid
    a1 = until - valid
    return 0.5 * (a1 * a1 - a0 * a0)


@njit(nogil=True, cache=True)
def _advance(
    k0, k_end, dt, bottom, c, sa, timing, model, law, gain, kf, vmax, noise, target, drop,
    track_m, track_s, ship_p, cc, floor_grid, floor_geo, collide, damage_on, radius, obstacles, ou_p, profile,
    pos, depth, prev_pos, prev_depth, meas, filt, vel, dive, next_fix, fix_off, fix_valid,
    pend_s, pend, awaiting, fixes, first_fix, last_fix, max_gap, age_sum, held, lat_sum,
    lat_n, lost, collided, clock_off, clock_drift, slot_next, fl, fl_stage, fl_col, fl_count,
    fl_head, status, landing_time, impact_speed, ship, prev_ship, wander,
    ch_f, ch_i, damaged, nominal, order, cur_k, cur_phase, cur_amp, cand, cand_n, g_process, g_meas, g_ship, g_chan, g_cur,
):  # fmt: skip
    """Advance every vehicle from step ``k0`` until all are down or step ``k_end``, in place.

    One step is the table of contents of the engine: move_ship, then for each
    vehicle deliver_fix, estimate, control, move_vehicles (with landing), then
    the channel's events. Returns the step reached. The time loop sits inside
    the compiled function, so a rollout costs one call and ``step`` is
    ``k_end = k0 + 1``.
    """
    k = k0
    while k < k_end:
        t = k * dt
        end_t = t + dt
        n, v = depth.shape
        sqdt = math.sqrt(dt)
        # move_ship: along its track, with Ornstein-Uhlenbeck station-keeping wander
        # (no draws when the ship holds station exactly: its stream is its own)
        a = math.exp(-dt / ship_p[1])
        b = ship_p[0] * math.sqrt(1.0 - a * a)
        moving = b > 0.0 or track_s.shape[0] > 1
        if moving:
            for i in range(n):
                for ax in range(2):
                    prev_ship[i, ax] = ship[i, ax]
                    if b > 0.0:
                        wander[i, ax] = a * wander[i, ax] + b * g_ship.standard_normal()
                    ship[i, ax] = _track_at(track_m, track_s, end_t, ax) + wander[i, ax]
        # move_water: the shared current's modes evolve (Ornstein-Uhlenbeck, exact in dt)
        shared = ou_p[0] > 0.0
        if shared:
            ea = math.exp(-dt / ou_p[2])
            eb = ou_p[1] * math.sqrt(1.0 - ea * ea)
            for i in range(n):
                for q in range(cur_amp.shape[1]):
                    cur_amp[i, q, 0] = ea * cur_amp[i, q, 0] + eb * g_cur.standard_normal()
                    cur_amp[i, q, 1] = ea * cur_amp[i, q, 1] + eb * g_cur.standard_normal()
        drift_on = shared or profile.shape[1] > 0
        channel = timing != 0
        track_prev = channel or collide  # keep the step's start positions
        terrain = floor_geo[2] > 0.0
        not_down = 0
        for i in range(n):
            for j in range(v):
                st = status[i, j]
                if st == PENDING:
                    if drop[j] >= end_t:
                        not_down += 1
                        continue
                    status[i, j] = FALLING
                    start = max(t, drop[j])
                elif st != FALLING:
                    if track_prev:
                        prev_pos[i, j, 0] = pos[i, j, 0]
                        prev_pos[i, j, 1] = pos[i, j, 1]
                        prev_depth[i, j] = depth[i, j]
                    continue
                else:
                    start = t
                d = depth[i, j]
                x = pos[i, j, 0]
                y = pos[i, j, 1]
                if track_prev:
                    prev_pos[i, j, 0] = x
                    prev_pos[i, j, 1] = y
                    prev_depth[i, j] = d
                # deliver_fix
                got = False
                valid = 0.0
                arrived = start
                if timing == 0:
                    # thesis sample-and-hold: the true angle from the ship, plus bearing noise
                    mx = meas[i, j, 0]
                    my = meas[i, j, 1]
                    if start >= next_fix[i, j]:
                        mx = true_angle(x - prev_ship[i, 0], d) + sa * g_meas.standard_normal()
                        my = true_angle(y - prev_ship[i, 1], d) + sa * g_meas.standard_normal()
                        meas[i, j, 0] = mx
                        meas[i, j, 1] = my
                        next_fix[i, j] = thesis_next_fix(start, d, c)
                        valid = start
                        got = True
                    # the angle seen from above the target (the same angle when the ship is there)
                    ax_ = mx if prev_ship[i, 0] == target[j, 0] else true_angle(
                        prev_ship[i, 0] - target[j, 0] + d * math.tan(mx), d)
                    ay_ = my if prev_ship[i, 1] == target[j, 1] else true_angle(
                        prev_ship[i, 1] - target[j, 1] + d * math.tan(my), d)
                else:
                    if pend_s[i, j] <= start:  # used from this step; counted at its arrival
                        fix_off[i, j, 0] = pend[i, j, 0]
                        fix_off[i, j, 1] = pend[i, j, 1]
                        arrived = pend_s[i, j]
                        pend_s[i, j] = math.inf
                        valid = pend[i, j, 2]
                        got = True
                    ax_ = ay_ = 0.0
                    if fixes[i, j] > 0:
                        ax_ = true_angle(fix_off[i, j, 0], d)
                        ay_ = true_angle(fix_off[i, j, 1], d)
                if got:  # bookkeeping: count, gaps, the age of the fix being replaced
                    nf = fixes[i, j]
                    if nf == 0:
                        first_fix[i, j] = arrived
                    else:
                        last = last_fix[i, j]
                        max_gap[i, j] = max(max_gap[i, j], arrived - last)
                        age_sum[i, j] += _age_integral(last, arrived, fix_valid[i, j])
                        held[i, j] += arrived - last
                    last_fix[i, j] = arrived
                    fix_valid[i, j] = valid
                    fixes[i, j] = nf + 1
                # estimate: low-pass filter on the held angle
                fx = low_pass(filt[i, j, 0], ax_, kf[j])
                fy = low_pass(filt[i, j, 1], ay_, kf[j])
                filt[i, j, 0] = fx
                filt[i, j, 1] = fy
                # control: proportional on the angle, saturated, dive rate follows
                ref = nominal[i, j]
                lj = 0 if damaged[i, j] else law[j]  # a damaged glider no longer steers
                vx, vy, speed2 = saturate(
                    command(lj, gain[j], fx, ref), command(lj, gain[j], fy, ref), vmax[j]
                )
                zdot = dive_rate(model[j], speed2, ref)
                # move_vehicles, stopping exactly at the bottom
                avail = end_t - start
                here = floor_depth(floor_grid, floor_geo, x, y) if terrain else bottom
                h, touchdown = step_to_bottom(d, here, zdot, avail)
                s = noise[j] * (sqdt if h == dt else math.sqrt(h))
                if drift_on:  # the water's own motion where the vehicle is
                    cu, cv = 0.0, 0.0
                    if shared:
                        cu, cv = field_velocity(cur_k, cur_phase, cur_amp, i, x, y, d)
                    if profile.shape[1] > 0:
                        pu, pv = profile_velocity(profile[0], profile[1], profile[2], d)
                        cu += pu
                        cv += pv
                    x += cu * h
                    y += cv * h
                x += vx * h + s * g_process.standard_normal()
                y += vy * h + s * g_process.standard_normal()
                pos[i, j, 0] = x
                pos[i, j, 1] = y
                vel[i, j, 0] = vx
                vel[i, j, 1] = vy
                dive[i, j] = zdot
                if touchdown:
                    # detect_landings: on the seafloor where the body touches it
                    depth[i, j] = floor_depth(floor_grid, floor_geo, x, y) if terrain else bottom
                    status[i, j] = LANDED
                    landing_time[i, j] = start + h
                    impact_speed[i, j] = math.sqrt(zdot * zdot + speed2)
                    if fixes[i, j] > 0:  # the last fix's age, held until touchdown
                        age_sum[i, j] += _age_integral(last_fix[i, j], start + h, fix_valid[i, j])
                        held[i, j] += start + h - last_fix[i, j]
                else:
                    depth[i, j] = d + zdot * h
                    not_down += 1
        if channel:
            # deliver_fixes: the shared channel's events inside this step
            channel_step(
                t, dt, cc, target, clock_off, clock_drift, prev_pos, pos, prev_depth, depth,
                prev_ship, ship, status, fl, fl_stage, fl_col, fl_count, fl_head, ch_f, ch_i,
                slot_next, pend_s, pend, awaiting, lost, collided, lat_sum, lat_n, g_chan,
            )  # fmt: skip
        k += 1
        if collide:  # detect_collisions: candidates are kept for Python's narrow phase
            before = cand_n[0]
            cand_n[0] = broad_phase(prev_pos, pos, prev_depth, depth, radius, status, landing_time,
                                    t, k - 1, order, cand, before)  # fmt: skip
            if obstacles.shape[0] > 0:
                cand_n[0] = obstacle_phase(prev_pos, pos, prev_depth, depth, radius, status, obstacles,
                                           k - 1, cand, cand_n[0])  # fmt: skip
            # back to Python at once when contacts act on the dynamics (damage), else when
            # the buffer may not hold another step
            if cand_n[0] > before and (damage_on or cand_n[0] > cand.shape[0] // 2):
                break
        if not_down == 0:
            break
    return k


_STATE_ARGS = (
    "pos_m", "depth_m", "prev_pos_m", "prev_depth_m", "meas_rad", "filt_rad", "vel_mps",
    "dive_mps", "next_fix_s", "fix_off_m", "fix_valid_s", "pend_s", "pend", "awaiting", "fixes",
    "first_fix_s", "last_fix_s", "max_gap_s", "age_sum_s", "held_s", "lat_sum_s", "lat_n", "lost",
    "collided", "clock_off_s", "clock_drift", "slot_next_s", "fl", "fl_stage", "fl_col",
    "fl_count", "fl_head", "status", "landing_time_s", "impact_speed_mps", "ship_m",
    "prev_ship_m", "wander_m", "ch_f", "ch_i", "damaged", "nominal_mps", "order", "cur_k", "cur_phase", "cur_amp", "cand", "cand_n",
)  # fmt: skip


def _kernel_args(params: Params, state: FleetState, streams: Streams) -> tuple:
    p = params
    return (
        p.dt_s, p.bottom_m, p.sound_speed_mps, p.bearing_sigma_rad, p.timing,
        p.model, p.law, p.gain, p.kf, p.vmax_mps, p.noise_mps,
        p.target_m, p.drop_s, p.track_m, p.track_s, p.ship, p.cc, p.floor_grid, p.floor_geo,
        p.collide, p.damage[0] > 0, p.radius_m, p.obstacles, p.ou, p.profile,
        *(getattr(state, name) for name in _STATE_ARGS),
        streams.process, streams.measurement, streams.ship, streams.channel, streams.current,
    )  # fmt: skip


@dataclass
class Streams:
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

    @classmethod
    def for_block(cls, seed: int, block: int, *prefix: int) -> Streams:
        return cls(
            process=stream(seed, block, C.STREAM_PROCESS, *prefix),
            measurement=stream(seed, block, C.STREAM_MEASUREMENT, *prefix),
            ship=stream(seed, block, C.STREAM_SHIP, *prefix),
            channel=stream(seed, block, C.STREAM_CHANNEL, *prefix),
            clock=stream(seed, block, C.STREAM_CLOCK, *prefix),
            landing=stream(seed, block, C.STREAM_LANDING, *prefix),
            collision=stream(seed, block, C.STREAM_COLLISION, *prefix),
            ballast=stream(seed, block, C.STREAM_BALLAST, *prefix),
            current=stream(seed, block, C.STREAM_CURRENT, *prefix),
        )


def initial_state(params: Params, trials: int, streams: Streams) -> FleetState:
    """Vehicles on deck at their release points; clocks and ship wander drawn."""
    p = params
    n, v = trials, len(p.model)
    nan = np.full((n, v), np.nan)
    zeros2 = np.zeros((n, v, 2))
    release = np.broadcast_to(p.release_m, (n, v, 2)).copy()
    g = streams.clock
    drift_rate, random_sign, offset_sigma = p.clock
    offsets = offset_sigma * g.standard_normal((n, v))
    signs = g.standard_normal((n, v)) if random_sign else np.ones((n, v))
    cc = p.cc
    dl = cc[CC_DL_S] if cc[CC_DL] > 0 else 0.0
    cycle = cc[CC_SLOT] * v + dl
    base = dl + cc[CC_SLOT] * np.arange(v)
    first_slot = base + np.maximum(0, np.ceil((p.drop_s - base) / cycle)) * cycle
    ch_f = np.zeros((n, N_CHF))
    ch_f[:, [CH_TX0S, CH_TX0E, CH_TX1S, CH_TX1E]] = -np.inf
    if p.timing == TIMING_ONE_WAY:
        ch_f[:, CH_NEXT] = 0.0 if cc[CC_DL] > 0 else np.inf
    wander = p.ship[0] * streams.ship.standard_normal((n, 2))
    ship = np.column_stack([np.full(n, p.track_m[0, 0]), np.full(n, p.track_m[0, 1])]) + wander
    return FleetState(
        step=0,
        pos_m=release,
        depth_m=np.zeros((n, v)),
        prev_pos_m=release.copy(),
        prev_depth_m=np.zeros((n, v)),
        meas_rad=zeros2.copy(),
        filt_rad=zeros2.copy(),
        vel_mps=zeros2.copy(),
        dive_mps=np.zeros((n, v)),
        next_fix_s=np.broadcast_to(p.drop_s + p.first_fix_s, (n, v)).copy(),
        fix_off_m=zeros2.copy(),
        fix_valid_s=nan.copy(),
        pend_s=np.full((n, v), np.inf),
        pend=np.zeros((n, v, 3)),
        awaiting=np.zeros((n, v), dtype=np.int8),
        fixes=np.zeros((n, v), dtype=np.int64),
        first_fix_s=nan.copy(),
        last_fix_s=nan.copy(),
        max_gap_s=np.zeros((n, v)),
        age_sum_s=np.zeros((n, v)),
        held_s=np.zeros((n, v)),
        lat_sum_s=np.zeros((n, v)),
        lat_n=np.zeros((n, v), dtype=np.int64),
        lost=np.zeros((n, v), dtype=np.int64),
        collided=np.zeros((n, v), dtype=np.int64),
        clock_off_s=offsets,
        clock_drift=drift_rate * signs,
        slot_next_s=np.broadcast_to(first_slot, (n, v)).copy(),
        fl=np.zeros((n, v, p.inflight, N_FL)),
        fl_stage=np.zeros((n, v, p.inflight), dtype=np.int8),
        fl_col=np.zeros((n, v, p.inflight), dtype=np.int8),
        fl_count=np.zeros((n, v), dtype=np.int64),
        fl_head=np.zeros((n, v), dtype=np.int64),
        status=np.full((n, v), PENDING, dtype=np.int8),
        landing_time_s=nan.copy(),
        impact_speed_mps=nan.copy(),
        ship_m=ship,
        prev_ship_m=ship.copy(),
        wander_m=wander,
        ch_f=ch_f,
        ch_i=np.zeros((n, N_CHI), dtype=np.int64),
        legs_failed=streams.landing.random((n, v)) < p.leg_failure_p,
        damaged=np.zeros((n, v), dtype=np.int8),
        nominal_mps=_nominal_dive(p, n, streams.ballast),
        order=np.tile(np.arange(v, dtype=np.int64), (n, 1)),
        **dict(zip(("cur_k", "cur_phase", "cur_amp"),
                   init_field(n, p.ou_modes, p.ou[1] * p.ou[0], p.ou[3], streams.current), strict=True)),  # fmt: skip
        cand=np.zeros((max(8192, 64 * v), N_CAND)),
        cand_n=np.zeros(1, dtype=np.int64),
    )


def _nominal_dive(p: Params, n: int, g: np.random.Generator) -> np.ndarray:
    """Each vehicle's own nominal dive rate (n, v): the group's, with its ballasting spread."""
    spread = p.dive_sigma_mps * g.standard_normal((n, len(p.model)))
    return np.maximum(p.nominal_dive_mps + spread, 0.05 * p.nominal_dive_mps)


def step(state: FleetState, params: Params, streams: Streams) -> tuple[FleetState, dict]:
    """Pure single step: return the next state and this step's events.

    ``state`` is not modified. Events: ``{"landed": (n, v) bool}`` for the
    vehicles that touched down during this step.
    """
    new = state.copy()
    _advance(state.step, state.step + 1, *_kernel_args(params, new, streams))
    landed = (new.status == LANDED) & (state.status != LANDED)
    return replace(new, step=state.step + 1), {"landed": landed}


def _all_down(status: np.ndarray) -> bool:
    return not np.any((status == FALLING) | (status == PENDING))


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
    state = initial_state(params, trials, streams)
    args = _kernel_args(params, state, streams)
    contacts = Contacts(params, first_trial, streams.collision) if params.collide else None
    if sink is not None:
        rows = np.asarray(rows, dtype=np.int64)
        ids = first_trial + rows
        sink.snapshot(0.0, ids, state.take(rows))
    k = 0
    while k < params.max_steps:
        # compiled until the end, or one step with a sink, or until the broad phase finds a pair
        k = _advance(k, k + 1 if sink is not None else params.max_steps, *args)
        if sink is not None:
            sink.snapshot(k * params.dt_s, ids, state.take(rows))
        down = _all_down(state.status)
        if state.cand_n[0] and (down or k >= params.max_steps or sink is not None or params.damage[0] > 0
                                or state.cand_n[0] > len(state.cand) // 2):  # fmt: skip
            contacts.narrow_phase(state)
        if down:
            break
    state.status[(state.status == FALLING) | (state.status == PENDING)] = TIMED_OUT
    return replace(state, step=int(k), collisions=tuple(contacts.events) if contacts else ())


class Contacts:
    """The narrow phase of one block: decides the broad phase's candidates, records contacts.

    A contact is one event from the step two bodies first touch until they part.
    """

    def __init__(self, params: Params, first_trial: int, rng: np.random.Generator):
        self.p = params
        self.first_trial = first_trial
        self.rng = rng
        self.narrow = NarrowPhase(list(params.meshes), params.mesh_folded)
        self.touching: dict[tuple[int, int, int], int] = {}  # pair -> last step in contact
        self.events: list[tuple] = []

    def narrow_phase(self, s: FleetState) -> None:
        """Decide the buffered candidates, in the order found; empty the buffer."""
        p = self.p
        found = int(s.cand_n[0])
        if found > len(s.cand):  # the last step overflowed: redo it with room for all
            last = int(s.cand[len(s.cand) - 1, CAND_STEP])
            keep = int(np.searchsorted(s.cand[:, CAND_STEP], last))  # rows of earlier steps
            rows = np.zeros((found, N_CAND))
            rows[:keep] = s.cand[:keep]
            total = broad_phase(s.prev_pos_m, s.pos_m, s.prev_depth_m, s.depth_m, p.radius_m, s.status,
                                s.landing_time_s, last * p.dt_s, last, s.order.copy(), rows, keep)  # fmt: skip
            cand = rows[:total]
        else:
            cand = s.cand[:found]
        s.cand_n[0] = 0
        cand = cand.copy()
        ia, ib = cand[:, CAND_A].astype(int), cand[:, CAND_B].astype(int)
        mesh_a = np.where(cand[:, CAND_LANDED_A] > 0, p.mesh_deployed[ia], p.mesh_folded[ia])
        vb = np.maximum(ib, 0)  # b < 0: obstacle -1 - b
        mesh_b = np.where(ib < 0, p.obstacle_mesh[np.maximum(-1 - ib, 0)] if len(p.obstacle_mesh) else 0,
                          np.where(cand[:, CAND_LANDED_B] > 0, p.mesh_deployed[vb], p.mesh_folded[vb]))  # fmt: skip
        for cols, mesh in ((slice(CAND_A0, CAND_A1 + 3), mesh_a), (slice(CAND_B0, CAND_B1 + 3), mesh_b)):
            cand[:, cols][:, 2::3] -= p.mesh_lowest_m[mesh][:, None]  # z of both ends to the mesh origin
        near = self.narrow.cylinder_prefilter(cand, mesh_a, mesh_b)
        for row, ma, mb in zip(cand[near], mesh_a[near], mesh_b[near], strict=True):
            i, a, b, k = int(row[CAND_TRIAL]), int(row[CAND_A]), int(row[CAND_B]), int(row[CAND_STEP])
            a0, a1 = row[CAND_A0:CAND_A0 + 3], row[CAND_A1:CAND_A1 + 3]  # mesh origins (shifted above)
            b0, b1 = row[CAND_B0:CAND_B0 + 3], row[CAND_B1:CAND_B1 + 3]
            tau = row[CAND_TAU]
            if not self.narrow.collide_swept(a, b, a0, a1, b0, b1, tau, ma, mb):
                continue
            key = (i, a, b)
            previous = self.touching.get(key)
            self.touching[key] = k
            if previous == k - 1:
                continue  # still the same contact
            speed = float(np.linalg.norm((b1 - b0) - (a1 - a0)) / p.dt_s)
            phase = "landing" if row[CAND_LANDED_A] or row[CAND_LANDED_B] else "water"
            hurt = 0
            if p.damage[0] > 0:
                chance = 1.0 - math.exp(-((speed / p.damage[1]) ** 2))
                for bit, j in ((1, a), (2, b)):
                    if j >= 0 and self.rng.random() < chance:
                        s.damaged[i, j] = 1
                        hurt |= bit
            obstacle = -1 - b if b < 0 else -1
            self.events.append((k * p.dt_s + tau * p.dt_s, self.first_trial + i, a, max(b, -1), speed, phase,
                                hurt, obstacle))  # fmt: skip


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
        return b, rollout(params, count, streams, first_trial=start)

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
        if isinstance(value, np.ndarray) and name not in FleetState.NOT_PER_TRIAL
    }
    events = tuple(e for s in states for e in s.collisions)
    return replace(first, step=max(s.step for s in states), collisions=events, **arrays)
