"""The shared USBL channel, in continuous time: schedulers, travel times, collisions.

One ship transducer serves every vehicle of a trial. For each trial, the
events that fall inside a step [t, t + dt) are processed in time order:

* ship actions: an interrogation (round robin: one vehicle; staggered: all,
  each told its reply delay), a downlink broadcast (one-way slots with
  ``downlink: channel``), or giving up on replies at the timeout;
* a vehicle transmitting (the reply after the turnaround, or its one-way slot
  on its own clock): the USBL measurement is made of its position then, and
  the reply's arrival time at the ship follows from the travel time;
* a reply finishing at the ship (arrival + one pulse): lost if it overlaps at
  the receiver, within a pulse, with more other replies than the receiver has
  codes, or with the ship's own transmission (half duplex); otherwise it is a
  fix, sent to the vehicle at once (``downlink: instant``) or by broadcast.

Vehicle positions inside the step are interpolated linearly between the step's
start and end. Codes: SCHED_* for the scheduler, stage codes for in-flight
replies. Every array is indexed [trial, vehicle, ...]; ``fl`` holds up to
``K = fl.shape[2]`` replies in flight per vehicle (sized by
:func:`inflight_capacity`) with columns FL_*.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

SCHED_ROUND_ROBIN = 0
SCHED_STAGGERED = 1
SCHED_SLOTS = 2
SCHED_CODES = {"round_robin": SCHED_ROUND_ROBIN, "staggered": SCHED_STAGGERED, "slots": SCHED_SLOTS}



def inflight_capacity(one_way_travel_s: float, cycle_s: float) -> int:
    """Replies one vehicle can have in flight: the travel time over the shortest cycle, plus two."""
    return int(math.ceil(one_way_travel_s / cycle_s)) + 2
# columns of fl (floats)
FL_TX, FL_RX, FL_VALID, FL_EX, FL_EY, FL_REQ, FL_RANGE = range(7)
N_FL = 7
# fl_stage values
EMPTY, TO_SEND, IN_FLIGHT = 0, 1, 2
# ch_f columns: next ship action, busy time, the last two ship transmissions (start, end)
CH_NEXT, CH_BUSY, CH_TX0S, CH_TX0E, CH_TX1S, CH_TX1E = range(6)
N_CHF = 6
# ch_i columns: round-robin pointer, replies outstanding, interrogations
CI_RR, CI_OUT, CI_PINGS = range(3)
N_CHI = 3

# channel constants tuple `cc` (floats), in this order
(CC_C, CC_C_ASSUMED, CC_PULSE, CC_TURN, CC_GUARD, CC_TIMEOUT, CC_SLOT, CC_CODES, CC_DL,
 CC_DL_S, CC_SCHED, CC_SA, CC_RS0, CC_RSF, CC_MAXR, CC_CONE, CC_POUT, CC_OUTSIG, CC_PLOSS,
 CC_GPS) = range(20)  # fmt: skip


@njit(inline="always", cache=True)
def _interp(a0, a1, frac):
    return a0 + (a1 - a0) * frac


@njit(cache=True)
def _ship_transmit(chf, i, start, end):
    """Record a ship transmission (the receiver is deaf meanwhile: half duplex)."""
    chf[i, CH_TX1S] = chf[i, CH_TX0S]
    chf[i, CH_TX1E] = chf[i, CH_TX0E]
    chf[i, CH_TX0S] = start
    chf[i, CH_TX0E] = end
    chf[i, CH_BUSY] += end - start


@njit(cache=True)
def _push(fl, stage, count, head, i, j, tx, req):
    """Queue a reply of vehicle j to be transmitted at tx; False if the queue is full."""
    K = stage.shape[2]
    if count[i, j] >= K:
        return False
    slot = (head[i, j] + count[i, j]) % K
    fl[i, j, slot, FL_TX] = tx
    fl[i, j, slot, FL_REQ] = req
    stage[i, j, slot] = TO_SEND
    count[i, j] += 1
    return True


@njit(cache=True)
def _drop_head(stage, count, head, i, j):
    stage[i, j, head[i, j]] = EMPTY
    head[i, j] = (head[i, j] + 1) % stage.shape[2]
    count[i, j] -= 1


@njit(cache=True)
def channel_step(
    t, dt, cc, target, clock_off, clock_drift,
    pos0, pos1, depth0, depth1, ship0, ship1, status,
    fl, stage, collided_flag, count, head, chf, chi, slot_next,
    pend_s, pend, awaiting, lost, collided, lat_sum, lat_n, g_chan,
):  # fmt: skip
    """Process the channel events of every trial inside [t, t + dt)."""
    n, v = status.shape
    end_t = t + dt
    pulse = cc[CC_PULSE]
    sched = int(cc[CC_SCHED])
    for i in range(n):
        for _guard in range(100_000):  # events of this trial in this step, in time order
            te = math.inf
            kind = -1
            jj = -1
            kk = -1
            if chf[i, CH_NEXT] < end_t:
                te = chf[i, CH_NEXT]
                kind = 0
            for j in range(v):
                if sched == SCHED_SLOTS and status[i, j] == 0:
                    true_tx = slot_next[i, j] - (clock_off[i, j] + clock_drift[i, j] * slot_next[i, j])
                    if true_tx < te:
                        te, kind, jj = true_tx, 1, j
                for q in range(count[i, j]):
                    slot = (head[i, j] + q) % stage.shape[2]
                    if stage[i, j, slot] == EMPTY:
                        continue
                    if stage[i, j, slot] == TO_SEND:
                        when = fl[i, j, slot, FL_TX]
                        k2 = 2
                    else:
                        when = fl[i, j, slot, FL_RX] + pulse
                        k2 = 3
                    if when < te:
                        te, kind, jj, kk = when, k2, j, slot
            if kind < 0 or te >= end_t:
                break
            if te < t:
                te = t  # an event left over from rounding: handle it now
            frac = (te - t) / dt
            sx = _interp(ship0[i, 0], ship1[i, 0], frac)
            sy = _interp(ship0[i, 1], ship1[i, 1], frac)
            if kind == 0:
                _ship_action(i, te, t, dt, cc, sched, pos0, pos1, depth0, depth1, sx, sy, status,
                             fl, stage, count, head, chf, chi, pend_s, awaiting, lost)  # fmt: skip
            elif kind == 1:
                # a one-way slot: the vehicle transmits now on its clock's schedule
                sched_t = slot_next[i, jj]
                slot_next[i, jj] += cc[CC_SLOT] * v + (cc[CC_DL_S] if cc[CC_DL] > 0 else 0.0)
                if _push(fl, stage, count, head, i, jj, te, sched_t):
                    q = (head[i, jj] + count[i, jj] - 1) % stage.shape[2]
                    _transmit(i, jj, q, te, frac, cc, target, pos0, pos1, depth0, depth1, sx, sy,
                              fl, stage, count, head, lost, g_chan, True, sched_t)  # fmt: skip
            elif kind == 2:
                _transmit(i, jj, kk, te, frac, cc, target, pos0, pos1, depth0, depth1, sx, sy,
                          fl, stage, count, head, lost, g_chan, False, 0.0)  # fmt: skip
                if stage[i, jj, kk] == EMPTY and sched != SCHED_SLOTS:
                    chi[i, CI_OUT] -= 1  # lost on the way: the ship will time out
            else:
                _resolve(i, jj, kk, te, cc, sched, v, fl, stage, collided_flag, count, head, chf, chi,
                         pend_s, pend, awaiting, collided, lat_sum, lat_n, depth1, pos1, sx, sy)  # fmt: skip


@njit(cache=True)
def _ship_action(i, te, t, dt, cc, sched, pos0, pos1, depth0, depth1, sx, sy, status,
                 fl, stage, count, head, chf, chi, pend_s, awaiting, lost):  # fmt: skip
    n, v = status.shape
    c = cc[CC_C]
    pulse = cc[CC_PULSE]
    frac = (te - t) / dt
    if sched == SCHED_SLOTS:
        # downlink broadcast at the start of each cycle
        cycle = cc[CC_SLOT] * v + cc[CC_DL_S]
        _broadcast(i, te, cc, v, pos1, depth1, sx, sy, chf, pend_s, awaiting)
        chf[i, CH_NEXT] = te + cycle
        return
    # replies still outstanding at the deadline are lost
    if chi[i, CI_OUT] > 0:
        for j in range(v):
            while count[i, j] > 0:
                _drop_head(stage, count, head, i, j)
                lost[i, j] += 1
        chi[i, CI_OUT] = 0
    active = 0
    for j in range(v):
        if status[i, j] == 0:
            active += 1
    if active == 0:
        chf[i, CH_NEXT] = te + dt  # nobody in the water yet: look again next step
        return
    _ship_transmit(chf, i, te, te + pulse)
    chi[i, CI_PINGS] += 1
    if sched == SCHED_ROUND_ROBIN:
        j = chi[i, CI_RR] % v
        while status[i, j] != 0:
            j = (j + 1) % v
        chi[i, CI_RR] = j + 1
        r = _slant(i, j, frac, pos0, pos1, depth0, depth1, sx, sy)
        if _push(fl, stage, count, head, i, j, te + r / c + cc[CC_TURN], te):
            chi[i, CI_OUT] = 1
        chf[i, CH_NEXT] = te + cc[CC_TIMEOUT]
    else:
        # staggered: one interrogation; delays from each vehicle's predicted round trip
        longest = 0.0
        for j in range(v):
            if status[i, j] == 0:
                r = _slant(i, j, frac, pos0, pos1, depth0, depth1, sx, sy)
                longest = max(longest, 2.0 * r / c)
        k = 0
        for j in range(v):
            if status[i, j] == 0:
                r = _slant(i, j, frac, pos0, pos1, depth0, depth1, sx, sy)
                delay = longest - 2.0 * r / c + k * (pulse + cc[CC_GUARD])
                if _push(fl, stage, count, head, i, j, te + r / c + cc[CC_TURN] + delay, te):
                    chi[i, CI_OUT] += 1
                k += 1
        chf[i, CH_NEXT] = te + cc[CC_TIMEOUT] + k * (pulse + cc[CC_GUARD])


@njit(inline="always", cache=True)
def _slant(i, j, frac, pos0, pos1, depth0, depth1, sx, sy):
    dx = _interp(pos0[i, j, 0], pos1[i, j, 0], frac) - sx
    dy = _interp(pos0[i, j, 1], pos1[i, j, 1], frac) - sy
    dz = _interp(depth0[i, j], depth1[i, j], frac)
    return math.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True)
def _transmit(i, j, q, te, frac, cc, target, pos0, pos1, depth0, depth1, sx, sy,
              fl, stage, count, head, lost, g, one_way, sched_t):  # fmt: skip
    """Vehicle j transmits reply q at te: measure its position, find the arrival time."""
    c = cc[CC_C]
    px = _interp(pos0[i, j, 0], pos1[i, j, 0], frac)
    py = _interp(pos0[i, j, 1], pos1[i, j, 1], frac)
    pz = _interp(depth0[i, j], depth1[i, j], frac)
    dx, dy = px - sx, py - sy
    r = math.sqrt(dx * dx + dy * dy + pz * pz)
    # draws, always the same number per reply (common random numbers)
    n_ax, n_ay, n_r = g.standard_normal(), g.standard_normal(), g.standard_normal()
    u_loss, u_out = g.random(), g.random()
    o_x, o_y = g.standard_normal(), g.standard_normal()
    gps_x, gps_y = g.standard_normal(), g.standard_normal()
    off_vertical = math.atan2(math.sqrt(dx * dx + dy * dy), pz)
    p_loss = cc[CC_PLOSS] * (r / cc[CC_MAXR]) ** 2 if math.isfinite(cc[CC_MAXR]) else 0.0
    if r > cc[CC_MAXR] or off_vertical > cc[CC_CONE] or u_loss < p_loss:
        stage[i, j, q] = EMPTY
        _remove(stage, count, head, i, j)
        lost[i, j] += 1
        return
    # range: the ship's assumed sound speed; one-way adds the clock error (arrival - schedule)
    rx = te + r / c
    if one_way:  # travel time = arrival - the scheduled (clock) transmit time
        r_meas = cc[CC_C_ASSUMED] * (rx - sched_t)
    else:  # half the round trip; the interrogation's leg is taken equal to the reply's
        r_meas = r * cc[CC_C_ASSUMED] / c
    r_meas += (cc[CC_RS0] + cc[CC_RSF] * r) * n_r
    ax = math.atan2(dx, pz) + cc[CC_SA] * n_ax
    ay = math.atan2(dy, pz) + cc[CC_SA] * n_ay
    tx_, ty_ = math.tan(ax), math.tan(ay)
    norm = math.sqrt(tx_ * tx_ + ty_ * ty_ + 1.0)
    ex = sx + cc[CC_GPS] * gps_x + r_meas * tx_ / norm
    ey = sy + cc[CC_GPS] * gps_y + r_meas * ty_ / norm
    if u_out < cc[CC_POUT]:
        ex += cc[CC_OUTSIG] * o_x
        ey += cc[CC_OUTSIG] * o_y
    fl[i, j, q, FL_RX] = rx
    fl[i, j, q, FL_VALID] = te
    fl[i, j, q, FL_EX] = ex - target[j, 0]
    fl[i, j, q, FL_EY] = ey - target[j, 1]
    fl[i, j, q, FL_RANGE] = r
    stage[i, j, q] = IN_FLIGHT


@njit(cache=True)
def _remove(stage, count, head, i, j):
    """Advance vehicle j's queue head past finished (EMPTY) entries.

    An entry finished behind the head stays as a hole, skipped by every scan,
    until the head reaches it.
    """
    while count[i, j] > 0 and stage[i, j, head[i, j]] == EMPTY:
        head[i, j] = (head[i, j] + 1) % stage.shape[2]
        count[i, j] -= 1


@njit(cache=True)
def _resolve(i, j, q, te, cc, sched, v, fl, stage, collided_flag, count, head, chf, chi,
             pend_s, pend, awaiting, collided, lat_sum, lat_n, depth1, pos1, sx, sy):  # fmt: skip
    """Reply q of vehicle j has finished arriving (te = arrival + pulse)."""
    pulse = cc[CC_PULSE]
    rx = fl[i, j, q, FL_RX]
    # overlap with other replies at the receiver, and with the ship's own transmissions
    overlapping = 0
    for j2 in range(v):
        for q2 in range(count[i, j2]):
            s2 = (head[i, j2] + q2) % stage.shape[2]
            if (j2 != j or s2 != q) and stage[i, j2, s2] == IN_FLIGHT:
                if abs(fl[i, j2, s2, FL_RX] - rx) < pulse:
                    overlapping += 1
    garbled = collided_flag[i, j, q] != 0
    if overlapping + 1 > cc[CC_CODES]:
        garbled = True
        for j2 in range(v):
            for q2 in range(count[i, j2]):
                s2 = (head[i, j2] + q2) % stage.shape[2]
                if stage[i, j2, s2] == IN_FLIGHT and abs(fl[i, j2, s2, FL_RX] - rx) < pulse:
                    collided_flag[i, j2, s2] = 1
    for a, b in ((chf[i, CH_TX0S], chf[i, CH_TX0E]), (chf[i, CH_TX1S], chf[i, CH_TX1E])):
        if rx < b and rx + pulse > a:
            garbled = True
    if garbled:
        collided[i, j] += 1
    else:
        chf[i, CH_BUSY] += pulse
        pend[i, j, 0] = fl[i, j, q, FL_EX]
        pend[i, j, 1] = fl[i, j, q, FL_EY]
        pend[i, j, 2] = fl[i, j, q, FL_VALID]
        lat_sum[i, j] += rx - fl[i, j, q, FL_REQ]
        lat_n[i, j] += 1
        if cc[CC_DL] > 0:
            awaiting[i, j] = 1
        else:
            pend_s[i, j] = rx
    collided_flag[i, j, q] = 0
    stage[i, j, q] = EMPTY
    _remove(stage, count, head, i, j)
    if sched == SCHED_SLOTS:
        return
    chi[i, CI_OUT] -= 1
    if chi[i, CI_OUT] <= 0:
        chi[i, CI_OUT] = 0
        nxt = te + cc[CC_GUARD]
        if cc[CC_DL] > 0:
            _broadcast(i, te, cc, v, pos1, depth1, sx, sy, chf, pend_s, awaiting)
            nxt += cc[CC_DL_S]
        chf[i, CH_NEXT] = min(chf[i, CH_NEXT], nxt)


@njit(cache=True)
def _broadcast(i, te, cc, v, pos1, depth1, sx, sy, chf, pend_s, awaiting):
    """One downlink broadcast carries every fix waiting to go down."""
    any_waiting = False
    for j in range(v):
        if awaiting[i, j]:
            any_waiting = True
    if not any_waiting:
        return
    end = te + cc[CC_DL_S]
    _ship_transmit(chf, i, te, end)
    for j in range(v):
        if awaiting[i, j]:
            dx, dy = pos1[i, j, 0] - sx, pos1[i, j, 1] - sy
            r = math.sqrt(dx * dx + dy * dy + depth1[i, j] ** 2)
            pend_s[i, j] = end + r / cc[CC_C]
            awaiting[i, j] = 0


def channel_constants(scenario, usbl, timeout_s: float) -> np.ndarray:
    nav = scenario.navigation
    sched = nav.effective_scheduler
    cc = np.zeros(20)
    cc[CC_C] = scenario.ocean.sound_speed_mps
    cc[CC_C_ASSUMED] = scenario.ocean.sound_speed_mps + nav.sound_speed_error_mps
    cc[CC_PULSE] = nav.pulse_s
    cc[CC_TURN] = nav.turnaround_s
    cc[CC_GUARD] = nav.guard_s
    cc[CC_TIMEOUT] = timeout_s
    cc[CC_SLOT] = nav.slot_s
    cc[CC_CODES] = nav.codes
    cc[CC_DL] = 1.0 if nav.downlink == "channel" else 0.0
    cc[CC_DL_S] = nav.downlink_s
    cc[CC_SCHED] = SCHED_CODES.get(sched, 0) if sched else 0
    cc[CC_SA] = usbl.bearing_sigma_rad
    cc[CC_RS0] = usbl.range_sigma_m
    cc[CC_RSF] = usbl.range_sigma_fraction
    cc[CC_MAXR] = usbl.max_range_m
    cc[CC_CONE] = usbl.cone_half_angle_rad
    cc[CC_POUT] = nav.outlier_probability
    cc[CC_OUTSIG] = nav.outlier_sigma_m
    cc[CC_PLOSS] = nav.loss_probability_at_max_range
    cc[CC_GPS] = scenario.ship.gps_sigma_m
    return cc
