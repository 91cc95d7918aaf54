"""Invariants of every shipped scenario, checked on what a run records.

Every runnable scenario under scenarios/ (the listing of tests/test_scenarios_meta.py: scenarios/**.yaml
without sweeps/, trade/ and the fragments that have no vehicles) runs ``TRIALS`` trials with seed ``SEED``,
unchanged (no overrides), with every trial logged step by step (``fleet.io.record.Recorder``, the sink
``fleet run --mcap`` uses; the same draws and results as ``fleet.simulate``). On the recorded outputs
(``log_trajectories``, ``log_events``, ``landings``, ``summary``, and, for the shared channel, the
channel's records after every step):

1. no NaN or infinity in any recorded float, except where a column is documented as undefined (a fix
   age before the first fix, an interval with fewer than two fixes, an estimate without tracking);
2. no vehicle below the seafloor: the reference point (the body's lowest point) is never deeper than the
   seafloor at its own (x, y) by more than ``FLOOR_TOL_M``, no vertex of its landing body is under the
   terrain, and every landed vehicle rests on the floor (its body touches it: the rest depth is the
   deepest the body can go at its landing point, and the seafloor depth recorded there is the terrain's);
3. received replies never overlap at the ship's receiver: a reply occupies the receiver over
   [arrival, arrival + pulse) (``_resolve`` in fleet/physics/acoustics/channel.py garbles one when another reply
   arrives within a pulse of it, beyond the receiver's ``codes``, or when it overlaps the ship's own
   transmission); sorted by arrival, each received reply starts at or after the previous one's end, and
   none overlaps one of the ship's pings;
4. speed and energy bounds derived from the scenario's parameters (``Bounds``): between recorded samples a
   vehicle sinks no faster than its dive-rate bound and never rises (every model only sinks), moves
   sideways no further than its lateral-speed bound allows plus the white current's and sway's diffusion
   (``Z_SIGMA`` standard deviations), and lands with an impact speed no more than the bound's and an
   impact energy between 1/2 (m + m_a,min) v^2 and 1/2 (m + m_a,max) v^2 of its own impact speed v.

The checkers are plain functions of the records. The last tests feed them deliberately corrupted
records (a point pushed under the floor, a body hovering above it, overlapping replies, a NaN, a jump, a
rise, too much energy, a received reply the records do not show) to show that each would fail; run a
schedule whose replies do collide (no shipped one does in these trials) to show that the receiver's
check sees garbling at work; and run 1,000 legged landings on rough ground, where a reference point rests below the seafloor
between the legs of a body that straddles a crest (allowed: the body itself is never in the ground).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pandas as pd
import pytest

import fleet
from fleet import engine
from fleet.engine.constants import EXTENDED_A, EXTENDED_B, EXTENDED_C
from fleet.engine.state import LANDED
from fleet.io.record import Recorder
from fleet.metrics.results import Results
from fleet.physics.acoustics.channel import IN_FLIGHT, TO_SEND
from fleet.physics.vehicles.bodies import body_mesh
from fleet.physics.vehicles.dynamic_setup import body_model
from tests.conftest import SCENARIOS
from tests.test_scenarios_meta import ALL

TRIALS = 3
SEED = 1

#: How far a reference point may be below the seafloor (m). At touchdown the engine sets a vehicle's
#: depth to the rest depth computed at its final (x, y) (fleet/physics/landing.py ``land`` -> ``settle`` ->
#: ``rest_depth``: the bilinear seafloor under each vertex, as ``deepest_rest`` here; on a flat floor the
#: nominal depth itself, exactly), so the two agree to the rounding of one evaluation order against
#: another, a few ulps of 4000 m (ulp = 4.5e-13 m). In the descent a step that does not touch ends at the
#: point whose clearance ``descend`` found positive, x0 + u h + s sqrt(h), which the move adds up in
#: another order (x0 + u h, then + s sqrt(h)): a few ulps of a coordinate (<= 1.1e-13 m under 1000 m)
#: times the terrain's steepest gradient (0.80 on the trade's site). 1e-9 m is a thousand times both and
#: far below any physical length; the largest gap measured on these runs is 0.
FLOOR_TOL_M = 1e-9
#: Standard deviations of a Gaussian draw the bounds allow (white current, sway, ballast spread, bearing
#: noise). P(|N(0,1)| > 9) = 2e-19 per draw, and P(chi2_2 > 81) = 2.6e-18 for a 2-D step: over the ~10^7
#: draws of this file a false alarm has a probability below 1e-10 (and the seed is fixed).
Z_SIGMA = 9.0
#: Relative rounding allowed where a recorded figure is compared with the formula it comes from.
RTOL = 1e-12


# ----------------------------------------------------------------------------------------------------------
# running a shipped scenario with its records


class ChannelTap:
    """A sink (fleet.engine.Sink) that passes each step on to the Recorder and keeps the channel's records.

    After every step it copies, for every trial: each vehicle's counters (replies received ``lat_n``,
    garbled, lost), each reply slot's (arrival ``rx_s``, validity ``valid_s``, request ``req_s``, stage)
    and the ship's interrogations (``pings``, its last two transmissions).
    """

    def __init__(self, recorder: Recorder):
        self.recorder = recorder
        self.times: list[float] = []
        self.snaps: list[dict[str, np.ndarray]] = []

    def record(self, time_s, trials, state, rows) -> None:
        self.recorder.record(time_s, trials, state, rows)
        ch = state.channel
        cv, rep, tr = ch.vehicle[rows], ch.reply[rows], ch.trial[rows]
        self.times.append(float(time_s))
        self.snaps.append({
            "lat_n": cv["lat_n"].copy(), "garbled": cv["garbled"].copy(), "lost": cv["lost"].copy(),
            "rx_s": rep["rx_s"].copy(), "valid_s": rep["valid_s"].copy(), "req_s": rep["req_s"].copy(),
            "stage": rep["stage"].copy(), "pings": tr["pings"].copy(),
            "tx_start_s": tr["tx_start_s"].copy(), "tx_end_s": tr["tx_end_s"].copy(),
        })  # fmt: skip


@dataclass
class Receptions:
    """Every reply the ship received (arrival times), and its own transmissions, per trial."""

    rx_s: list[np.ndarray]  # per trial: arrival at the ship of each received reply
    pings: list[np.ndarray]  # per trial: (k, 2) start and end of each of the ship's transmissions
    received: int  # replies received in all (the channel's own count, lat_n)
    ambiguous: int  # received in a step where the same vehicle also lost or garbled one (not placed)
    pings_total: int  # the ship's own count of interrogations
    interrogations: int = 0  # the interrogations the records show (the pings less the downlink broadcasts)


def receptions(tap: ChannelTap, pulse_s: float, two_way: bool) -> Receptions:
    """The received replies, reconstructed from the channel's records after each step.

    A reply is a slot of its vehicle's queue (``REPLY``): queued (``_push``: its request time ``req_s``,
    stage TO_SEND), transmitted (``_transmit``: its arrival at the ship ``rx_s`` and validity ``valid_s``
    set, stage IN_FLIGHT), then finished at the ship at rx + pulse (``_resolve``: the slot emptied, rx and
    validity left in it until the slot's next transmission, and one more ``lat_n`` for its vehicle if it
    was received, not garbled). Between two snapshots a reply finished if it was in flight before and is
    no longer (its slot emptied or queued again), or if its slot holds an (arrival, validity) it did not
    hold before and is not in flight (sent and finished within the step, the slot perhaps queued again).
    Where the vehicle lost or garbled none in the step (the ship's give-up empties in-flight slots
    too) every finished reply was received: their number must equal the step's increase of ``lat_n``,
    which is asserted, so no received reply is missed. The ship's transmissions are its last two after
    each step (``tx_start_s``, ``tx_end_s``) and, two-way, the request times of its replies (the pings,
    a pulse long).
    """
    s0 = tap.snaps[0]
    n = s0["rx_s"].shape[0]
    rx: list[list[float]] = [[] for _ in range(n)]
    pings: list[dict[float, float]] = [{} for _ in range(n)]
    asks: list[set[float]] = [set() for _ in range(n)]
    ambiguous = 0
    for step in range(1, len(tap.snaps)):
        a, b = tap.snaps[step - 1], tap.snaps[step]
        t0, t1 = tap.times[step - 1], tap.times[step]
        changed = (b["rx_s"] != a["rx_s"]) | (b["valid_s"] != a["valid_s"])  # transmitted in the step
        ended = (a["stage"] == IN_FLIGHT) & (changed | (b["stage"] != IN_FLIGHT))  # was in flight, is not
        came_and_went = changed & (b["stage"] != IN_FLIGHT)  # empty, or queued again (rx left from the last)
        got = b["lat_n"] - a["lat_n"]
        clean = (b["lost"] == a["lost"]) & (b["garbled"] == a["garbled"])
        count = ended.sum(axis=2) + came_and_went.sum(axis=2)
        bad = clean & (count != got)
        assert not bad.any(), (
            f"step ending {t1} s: replies finished {count[bad]} but received {got[bad]} "
            f"(trial, vehicle) {np.argwhere(bad)[:5].tolist()}"
        )
        ambiguous += int(got[~clean].sum())
        for mask, snap in ((ended, a), (came_and_went, b)):
            for i, j, q in np.argwhere(mask & clean[..., None]):
                arrival = float(snap["rx_s"][i, j, q])
                assert t0 - 1e-9 <= arrival + pulse_s <= t1 + 1e-9, (i, j, arrival, t0, t1)  # finished now
                rx[i].append(arrival)
        # the ship's pings: requests of the replies queued, or sent with their slot not queued again, in
        # the step, and its last two transmissions
        if two_way:
            asked = (b["req_s"] != a["req_s"]) | (changed & (b["stage"] != TO_SEND))
            for i, j, q in np.argwhere(asked):
                pings[i][float(b["req_s"][i, j, q])] = float(b["req_s"][i, j, q]) + pulse_s
                asks[i].add(float(b["req_s"][i, j, q]))
        for i in range(n):
            for w in range(2):
                if np.isfinite(b["tx_start_s"][i, w]):
                    pings[i][float(b["tx_start_s"][i, w])] = float(b["tx_end_s"][i, w])
    last = tap.snaps[-1]
    ping_arrays = [np.array(sorted(ps.items()), dtype=float).reshape(-1, 2) for ps in pings]
    return Receptions(
        rx_s=[np.asarray(r) for r in rx], pings=ping_arrays,
        received=int(last["lat_n"].sum()), ambiguous=ambiguous, pings_total=int(last["pings"].sum()),
        interrogations=sum(len(a) for a in asks),
    )  # fmt: skip


@dataclass
class Run:
    path: object
    scenario: object
    params: object
    results: Results
    tap: ChannelTap | None

    @cached_property
    def bounds(self) -> Bounds:
        return Bounds.of(self.scenario, self.params)

    @cached_property
    def receptions(self) -> Receptions | None:
        if self.tap is None:
            return None
        nav = self.scenario.navigation
        return receptions(self.tap, nav.pulse_s, nav.timing == "two_way")


def run_scenario(path) -> Run:
    """``fleet.simulate(sc, TRIALS, SEED, log_trials=all)``, with the channel's records kept as well."""
    sc = fleet.load_scenario(path)
    layout = engine.build_params(sc, SEED)
    recorder = Recorder(layout.group_names, layout.group_index, layout.target_m)
    tap = ChannelTap(recorder) if layout.kernel.channel is not None else None
    params, state = engine.run(sc, trials=TRIALS, seed=SEED, workers=1, sink=tap or recorder,
                               log_trials=list(range(TRIALS)))  # fmt: skip
    res = Results(scenario=sc, params=params, state=state, seed=SEED)
    res.log_trajectories, res.log_events = recorder.frames()
    return Run(path, sc, params, res, tap)


def _has_channel(path) -> bool:
    return fleet.load_scenario(path).navigation.timing != "thesis_hold"


def _id(path) -> str:
    return str(path.relative_to(SCENARIOS))


def cases(applies=lambda path: True, why: str = ""):
    """Every shipped runnable scenario; skipped (with ``why``) where the check does not apply."""
    return [pytest.param(p, id=_id(p), marks=[] if applies(p) else [pytest.mark.skip(reason=why)]) for p in ALL]


@pytest.fixture(scope="module")
def run(request) -> Run:
    """One run per scenario, shared by the checks (pytest groups the tests by scenario)."""
    return run_scenario(request.param)


# ----------------------------------------------------------------------------------------------------------
# 1. finite


def _landings_defined(land: pd.DataFrame, tracking: bool) -> dict[str, np.ndarray]:
    """The landings columns that may be NaN, and the rows where they are defined (must be finite)."""
    two = land["fixes"].to_numpy() >= 2
    return {
        "mean_fix_interval_s": two,  # (last - first) / (fixes - 1)
        "max_fix_interval_s": two,
        "mean_fix_age_s": two,  # the held fix's age integrated over a held time > 0
        "estimate_x_m": np.full(len(land), tracking),  # the ship's estimate of where it landed
        "estimate_y_m": np.full(len(land), tracking),
        "knowledge_error_m": np.full(len(land), tracking),
    }


def non_finite(frame: pd.DataFrame, defined: dict[str, np.ndarray] | None = None) -> list[str]:
    """Float columns with a NaN or an infinity where they are defined (``defined``: where a column is)."""
    bad = []
    for col in frame.columns:
        x = frame[col]
        if not pd.api.types.is_float_dtype(x):
            continue
        x = x.to_numpy()
        if np.isinf(x).any():
            bad.append(f"{col}: {int(np.isinf(x).sum())} infinite")
        where = (defined or {}).get(col, np.ones(len(x), dtype=bool))
        if np.isnan(x[where]).any():
            bad.append(f"{col}: {int(np.isnan(x[where]).sum())} NaN")
    return bad


def nan_after_first_fix(traj: pd.DataFrame) -> int:
    """Rows whose fix age is NaN after the vehicle's first finite one (NaN only before the first fix)."""
    age = traj["fix_age_s"].to_numpy()
    key = traj["trial"].to_numpy() * 100_000 + traj["vehicle"].to_numpy()
    had = pd.Series(np.isfinite(age)).groupby(key).cummax().to_numpy()
    return int((had & np.isnan(age)).sum())


def summary_non_finite(summary: dict, allowed: set[str]) -> list[str]:
    """Paths of summary floats that are NaN or infinite, other than the ``allowed`` figures (by name, at any
    level: ``array.knowledge_rmse_m`` is the array's ``knowledge_rmse_m``)."""
    bad = []

    def walk(node, path):
        if isinstance(node, dict):
            for key, val in node.items():
                walk(val, f"{path}.{key}" if path else str(key))
        elif isinstance(node, (list, tuple)):
            for k, val in enumerate(node):
                walk(val, f"{path}[{k}]")
        elif isinstance(node, (float, np.floating)) and not math.isfinite(node):
            if path.split("[")[0].split(".")[-1] not in allowed:
                bad.append(f"{path}={node}")

    walk(summary, "")
    return bad


def summary_allowed_nan(run: Run) -> set[str]:
    """Summary figures that are undefined for this scenario (each says why)."""
    sc = run.scenario
    allowed = set()
    if run.tap is None:  # no shared channel: no latency at the ship, no channel time
        allowed |= {"mean_fix_latency_s", "channel_utilisation"}
    if not sc.deployment.tracking:  # no estimate of where a body landed
        allowed |= {"knowledge_rmse_m", "knowledge_rmse_ci95_m"}
    return allowed


@pytest.mark.parametrize("run", cases(), indirect=True)
def test_no_nan_or_inf_in_any_record(run):
    res = run.results
    traj, ev, land = res.log_trajectories, res.log_events, res.landings
    assert len(traj) and len(land) == TRIALS * run.scenario.vehicles_per_trial
    assert land["landed"].all(), "every vehicle of a shipped scenario lands within its time limit"
    assert non_finite(traj, {"fix_age_s": np.zeros(len(traj), dtype=bool)}) == []
    assert nan_after_first_fix(traj) == 0
    assert non_finite(ev) == []
    assert non_finite(land, _landings_defined(land, run.scenario.deployment.tracking)) == []
    assert non_finite(res.collisions) == []
    assert summary_non_finite(res.summary, summary_allowed_nan(run)) == []


# ----------------------------------------------------------------------------------------------------------
# 2. the seafloor


def floor_depth(run: Run, x, y, trial) -> np.ndarray:
    """The seafloor's depth at (x, y) of trial ``trial`` (broadcast with them): the nominal depth on a flat
    floor, else the heightfield (numpy) where that trial's row sits on the site (its ``row_offset_m``:
    deployment.targets.origin_spread_m)."""
    hf = run.params.heightfield
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if hf is None:
        return np.full(np.broadcast(x, y).shape, run.scenario.ocean.depth_m)
    off = run.results.state.ship.row_offset_m[np.asarray(trial, dtype=np.int64)]
    return hf.depth_at(x + off[..., 0], y + off[..., 1])


def landing_vertices(run: Run) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per vehicle: its body's vertices (k, 3) above its reference point (the lowest point), with its legs
    deployed and with them folded (the body a vehicle whose legs failed lands on)."""
    out = []
    for g in run.scenario.fleet.values():
        pair = []
        for deployed in (True, False):
            v = np.asarray(body_mesh(g.body, deployed=deployed).vertices, dtype=float)
            pair.append(v - np.array([0.0, 0.0, v[:, 2].min()]))
        out += [tuple(pair)] * g.count
    return out


def turned_vertices(v: np.ndarray, axis) -> np.ndarray:
    """A body's vertices (k, 3) above its reference point (z up), turned about it so that its nose (toward -z)
    points along ``axis`` (a unit vector, z down as the state keeps it): scipy's shortest-arc rotation."""
    from scipy.spatial.transform import Rotation

    e = np.array([axis[0], axis[1], -axis[2]], dtype=float)
    if np.linalg.norm(e - [0.0, 0.0, -1.0]) < 1e-12:
        return v
    rot, _ = Rotation.align_vectors([e], [[0.0, 0.0, -1.0]])
    return rot.apply(v)


def deepest_rest(run: Run, trial: np.ndarray, vehicle: np.ndarray, x: np.ndarray, y: np.ndarray,
                 at_rest: np.ndarray) -> np.ndarray:  # fmt: skip
    """The deepest each body's reference point can be at (x, y) with no vertex under the terrain (m).

    A vertex (xv, yv, zv) above the reference is at depth d - zv; it is above the terrain while
    d - zv <= floor(x + xv, y + yv), so the reference can go down to min over vertices of floor + zv.
    The body is the one its vehicle lands on (folded when its legs failed), upright in the water; at rest
    (``at_rest``) turned about its reference point by the smallest rotation to its recorded axis, as the
    narrow phase turns it (here by scipy's shortest-arc rotation, independent of the narrow phase).
    """
    verts = landing_vertices(run)
    failed = run.results.state.vehicles.legs_failed
    axes = run.results.state.vehicles.body_axis
    out = np.empty(len(x))
    for j in np.unique(vehicle):
        for legs_out in (True, False):
            v = verts[j][0 if legs_out else 1]
            sel = (vehicle == j) & (failed[trial, j] != legs_out) & ~at_rest
            ground = floor_depth(run, x[sel, None] + v[None, :, 0], y[sel, None] + v[None, :, 1], trial[sel, None])
            out[sel] = (ground + v[None, :, 2]).min(axis=1)
            for r in np.flatnonzero((vehicle == j) & (failed[trial, j] != legs_out) & at_rest):
                w = turned_vertices(v, axes[trial[r], j])
                ground = floor_depth(run, x[r] + w[:, 0], y[r] + w[:, 1], trial[r])
                out[r] = (ground + w[:, 2]).min()
    return out


def below_floor(run: Run, traj: pd.DataFrame, tol: float = FLOOR_TOL_M) -> pd.DataFrame:
    """Trajectory rows whose reference point is deeper than the seafloor at its own (x, y) by over ``tol``."""
    under = traj["depth_m"].to_numpy() - floor_depth(run, traj["x_m"], traj["y_m"], traj["trial"])
    return traj[under > tol].assign(below_m=under[under > tol])


def body_under_terrain(run: Run, traj: pd.DataFrame, tol: float = FLOOR_TOL_M) -> pd.DataFrame:
    """Rows where some vertex of the body is under the terrain by over ``tol``.

    Only rows that reach below the shallowest seafloor are evaluated (a vertex is never deeper than its
    reference point, so a point above every part of the floor cannot have one under it).
    """
    if run.params.heightfield is None:
        return below_floor(run, traj, tol)
    near = traj[traj["depth_m"] >= run.params.heightfield.depth_m.min()]
    i, j = near["trial"].to_numpy(), near["vehicle"].to_numpy()
    at_rest = near["time_s"].to_numpy() >= run.results.state.vehicles.landing_time_s[i, j]
    rest = deepest_rest(run, i, j, near["x_m"].to_numpy(), near["y_m"].to_numpy(), at_rest)
    under = near["depth_m"].to_numpy() - rest
    return near[under > tol].assign(below_m=under[under > tol])


def not_resting(run: Run, land: pd.DataFrame, tol: float = FLOOR_TOL_M) -> list[str]:
    """Landed vehicles that do not rest on the floor, or whose recorded floor is not the terrain's.

    A body rests where it touches: its rest depth is the deepest its mesh, in its pose at rest, can go
    there; a body standing on legs that extended to level it (``leg_travel_m``, legs deployed) stands
    higher than its mesh (legs at their shortest) by at most the travel, never lower."""
    x, y = land["x_m"].to_numpy(), land["y_m"].to_numpy()
    i, j = land["trial"].to_numpy(), land["vehicle"].to_numpy()
    rest = deepest_rest(run, i, j, x, y, np.ones(len(land), dtype=bool))
    travel = np.where(land["legs_deployed"].to_numpy(), run.params.kernel.vehicles["leg_travel_m"][j], 0.0)
    bad = []
    lift = rest - land["rest_depth_m"].to_numpy()  # how far above the mesh's own contact depth it stands
    if (lift < -tol).any() or (lift > travel + tol).any():
        worst = float(np.max(np.maximum(-lift, lift - travel)))
        bad.append(f"rest depth off the body's contact depth (less the legs' travel) by up to {worst:.3g} m")
    floor_gap = np.abs(land["seafloor_depth_m"].to_numpy() - floor_depth(run, x, y, i))
    if (floor_gap > tol).any():
        bad.append(f"seafloor_depth_m off the terrain under the point by up to {floor_gap.max():.3g} m")
    alt = land["altitude_at_landing_m"].to_numpy() - (land["seafloor_depth_m"] - land["rest_depth_m"]).to_numpy()
    if (np.abs(alt) > tol).any():
        bad.append("altitude_at_landing_m is not seafloor_depth_m - rest_depth_m")
    return bad


def last_rows(traj: pd.DataFrame) -> pd.DataFrame:
    return traj.groupby(["trial", "vehicle"], sort=True).tail(1).sort_values(["trial", "vehicle"])


def straddle_m(run: Run, traj: pd.DataFrame) -> np.ndarray:
    """Per row, how far below the ground at its own (x, y) the reference point may be: a body standing on its
    deployed legs' feet (at rest, legs out) has open water on its axis between them, where the ground may
    rise above the feet's level by at most the terrain's steepest slope times the feet's distance from the
    axis (test_a_legged_lander_may_straddle_a_crest_with_its_axis_below_the_ground); 0 otherwise."""
    shapes = run.params.kernel.shapes
    if shapes is None:
        return np.zeros(len(traj))
    i, j = traj["trial"].to_numpy(), traj["vehicle"].to_numpy()
    v = run.results.state.vehicles
    s = shapes.of_vehicle[j]
    feet = np.array([np.hypot(shapes.foot[k, : shapes.nfoot[k], 0], shapes.foot[k, : shapes.nfoot[k], 1]).max()
                     for k in range(len(shapes.nfoot))])  # fmt: skip
    legs_out = run.params.kernel.vehicles["legs"][j] & ~v.legs_failed[i, j]
    at_rest = traj["time_s"].to_numpy() >= v.landing_time_s[i, j]
    return np.where(legs_out & at_rest, shapes.gradient * feet[s], 0.0)


@pytest.mark.parametrize("run", cases(), indirect=True)
def test_no_vehicle_below_the_seafloor_at_its_own_position(run):
    traj = run.results.log_trajectories
    bad = below_floor(run, traj)
    bad = bad[bad["below_m"].to_numpy() > straddle_m(run, bad)]
    assert bad.empty, f"{len(bad)} points below the floor, up to {bad['below_m'].max():.3g} m:\n{bad.head()}"


@pytest.mark.parametrize("run", cases(), indirect=True)
def test_no_body_under_the_terrain_and_landed_vehicles_rest_on_it(run):
    res = run.results
    traj, land = res.log_trajectories, res.landings
    bad = body_under_terrain(run, traj)
    assert bad.empty, f"{len(bad)} bodies under the terrain, up to {bad['below_m'].max():.3g} m:\n{bad.head()}"
    assert not_resting(run, land) == []
    # the recorded touchdown is where the landing says the vehicle rests
    end = last_rows(traj)
    lnd = land.sort_values(["trial", "vehicle"])
    assert np.array_equal(end["time_s"].to_numpy(), lnd["landing_time_s"].to_numpy())
    for a, b in (("x_m", "x_m"), ("y_m", "y_m"), ("depth_m", "rest_depth_m")):
        assert np.array_equal(end[a].to_numpy(), lnd[b].to_numpy()), a


# ----------------------------------------------------------------------------------------------------------
# 3. the ship's receiver


def overlapping(rx_s: np.ndarray, pulse_s: float, codes: int = 1) -> list[tuple[float, float]]:
    """Received replies that shared the receiver beyond its codes: (first, last) arrival of each crowd.

    A reply holds the receiver over [rx, rx + pulse). ``_resolve`` garbles the replies that arrive within
    a pulse of a reply (``abs(other - rx) < pulse``) when they are more than ``codes`` with it, so no
    more than ``codes`` received replies may be on the receiver at once: sorted by arrival,
    rx[k + codes] >= rx[k] + pulse (for one code, each starts at or after the previous one's end).
    """
    rx = np.sort(np.asarray(rx_s, dtype=float))
    crowd = np.flatnonzero(rx[codes:] - rx[:-codes] < pulse_s)
    return [(float(rx[k]), float(rx[k + codes])) for k in crowd]


def over_own_pings(rx_s: np.ndarray, pulse_s: float, pings: np.ndarray) -> list[tuple[float, float]]:
    """Received replies that overlap one of the ship's own transmissions (half duplex: it is deaf then)."""
    bad = []
    for r in np.asarray(rx_s, dtype=float):
        hit = (r < pings[:, 1]) & (r + pulse_s > pings[:, 0])
        if hit.any():
            bad.append((float(r), float(pings[hit][0, 0])))
    return bad


@pytest.mark.parametrize("run", cases(_has_channel, "thesis_hold timing: no shared channel, "
                                      "no replies (fixes are the study's instant sample-and-hold)"),
                         indirect=True)  # fmt: skip
def test_received_replies_never_overlap_at_the_ship(run):
    nav = run.scenario.navigation
    rec = run.receptions
    placed = sum(len(r) for r in rec.rx_s)
    assert rec.received > 0 and placed + rec.ambiguous == rec.received
    # the replies the check cannot place (their step also lost or garbled one of the same vehicle's) are rare,
    # so the overlap check below covers nearly every received reply
    assert rec.ambiguous <= 0.01 * rec.received, (rec.ambiguous, rec.received)
    for i in range(TRIALS):
        assert overlapping(rec.rx_s[i], nav.pulse_s, nav.codes) == [], f"trial {i}"
        assert over_own_pings(rec.rx_s[i], nav.pulse_s, rec.pings[i]) == [], f"trial {i}"
    if nav.timing == "two_way":
        assert rec.interrogations == rec.pings_total  # the broadcasts are in rec.pings too (the ship is deaf then)
    # the fixes the log records arrived at these times (instant downlink: at once, at the arrival)
    ev = run.results.log_events
    if nav.effective_downlink == "instant":
        for i in range(TRIALS):
            fix = ev[(ev["kind"] == "fix") & (ev["trial"] == i)]
            assert len(fix) and np.isin(fix["time_s"].to_numpy(), rec.rx_s[i]).all()


# ----------------------------------------------------------------------------------------------------------
# 4. speed and energy


@dataclass(frozen=True)
class Bounds:
    """Per vehicle, from the scenario's parameters.

    dive_mps: the fastest sinking: the group's nominal dive rate plus ``Z_SIGMA`` of its ballasting
    spread (``dive_rate_sigma_mps``), times the extended model's rate at rest (Eq. 3.9 at |xdot| = 0,
    which is its maximum: the rate falls with lateral speed); every model's rate is positive (the
    extended one falls to 0.55 of nominal at most), so depth never decreases. The dynamic model: 1.05
    times its body's terminal velocity (released at rest, it approaches it from below), laterally too.
    lateral_mps: the fastest commanded lateral speed: ``max_lateral_speed_mps`` when set (the saturation);
    else 0 for the law ``none``, and for the proportional laws K zdot_ref alpha per axis, with
    |alpha| <= pi/2 (an atan of the held fix) plus ``Z_SIGMA`` bearing sigmas (thesis_hold adds its
    noise to the angle), on both axes.
    current_mps: the resolved water's speed (profile and field: its largest; tide: each constituent's
    |A| + |B| east and |C| + |D| north; OU: ``Z_SIGMA`` sigma on each of its
    modes' amplitudes, sqrt(2 / M) sum |a_m|); 0 for the white current, which has no finite velocity:
    its (and the sway's) displacement over t is sigma sqrt(t) N(0, 1) per axis, bounded by
    ``Z_SIGMA`` sigma sqrt(t) in the plane.
    settle_m: how far a body's reference point can move as it settles at touchdown (fleet.physics.landing):
    a turn about a contact moves it along an arc about that contact, by at most twice its distance from it,
    itself at most the body's reach (its farthest vertex, legs out or folded); the settling stops at the first
    part outside the base that touches, so a body turns over once at most. lift_m: levelling legs' travel.
    """

    dive_mps: np.ndarray
    lateral_mps: np.ndarray
    current_mps: float
    diffusion_m_per_sqrt_s: np.ndarray
    mass_kg: np.ndarray
    added_min_kg: np.ndarray
    added_max_kg: np.ndarray
    drop_s: np.ndarray
    settle_m: np.ndarray
    lift_m: np.ndarray

    @classmethod
    def of(cls, sc, params) -> Bounds:
        dive, lateral = [], []
        at_rest = (EXTENDED_B + math.sqrt(EXTENDED_B**2 - 4 * EXTENDED_A * EXTENDED_C)) / (-2 * EXTENDED_A)
        alpha = math.pi / 2
        if sc.navigation.timing == "thesis_hold":
            alpha += Z_SIGMA * math.radians(sc.navigation.bearing_sigma_deg or 0.0)
        for g in sc.fleet.values():
            z = g.dive_rate_mps + Z_SIGMA * g.dive_rate_sigma_mps
            z *= max(1.0, at_rest) if g.model == "extended" else 1.0
            if g.model == "dynamic":
                # a body released at rest never outruns its terminal velocity falling straight (5 % for the
                # swing of its nose), nor does it move sideways faster than it falls
                z = 1.05 * body_model(g, sc.ocean.density_kg_per_m3).terminal_mps
                dive += [z] * g.count
                lateral += [z] * g.count
                continue
            if g.max_lateral_speed_mps is not None:
                u = g.max_lateral_speed_mps
            elif g.control.law == "none":
                u = 0.0
            elif g.control.law in ("proportional_angle", "filtered"):
                u = math.sqrt(2.0) * g.control.gain * z * alpha
            else:
                raise AssertionError(f"no lateral speed bound for law {g.control.law!r} without a limit")
            dive += [z] * g.count
            lateral += [u] * g.count
        cur = sc.ocean.current
        current = 0.0
        if "profile" in cur.kinds:
            current += float(np.max(np.hypot(cur.profile.east_mps, cur.profile.north_mps)))
        if "ou" in cur.kinds:
            current += math.sqrt(2.0 / cur.ou.modes) * cur.ou.modes * Z_SIGMA * math.sqrt(2.0) * cur.ou.sigma_mps
        sea = params.kernel.sea  # a field's largest speed, and the tide's constituents at their largest
        if sea is not None:
            current += float(np.max(np.hypot(sea.u, sea.v)))
        if sea is not None and sea.tide.size:
            current += float(np.sum(np.hypot(np.abs(sea.tide[:, 2]) + np.abs(sea.tide[:, 3]),
                                         np.abs(sea.tide[:, 4]) + np.abs(sea.tide[:, 5]))))
        vp = params.kernel.vehicles
        shapes = params.kernel.shapes
        settle = np.zeros(len(vp))
        if shapes is not None:  # the farthest vertex of the body it lands on, legs out or folded
            settle = 2.0 * np.maximum(shapes.reach_m[shapes.of_vehicle], shapes.reach_m[shapes.folded_of])
        return cls(np.asarray(dive), np.asarray(lateral), current, vp["noise_m_per_sqrt_s"].copy(),
                   vp["mass_kg"].copy(), np.minimum(vp["added_axial_kg"], vp["added_lateral_kg"]),
                   np.maximum(vp["added_axial_kg"], vp["added_lateral_kg"]), vp["drop_s"].copy(), settle,
                   np.where(vp["legs"], vp["leg_travel_m"], 0.0))  # fmt: skip

    @property
    def impact_mps(self) -> np.ndarray:
        return np.hypot(self.dive_mps, self.lateral_mps + self.current_mps)


def motion_violations(traj: pd.DataFrame, b: Bounds, landing_s: np.ndarray | None = None,
                      tol_m: float = FLOOR_TOL_M) -> list[str]:  # fmt: skip
    """Steps between consecutive recorded samples of a vehicle that break the bounds.

    Over a gap of t in the water (from the later of the earlier sample and the drop): depth grows by
    between 0 and dive t; the horizontal displacement is at most (lateral + current) t + Z sigma sqrt(t);
    each sample's dive rate is in (0, dive] and its commanded speed at most lateral.
    The step into the landing (``landing_s`` (trials, vehicles): each one's landing time) also carries the
    body settling (fleet.physics.landing): turning about its contacts moves its reference point by at most
    twice its reach (``Bounds.settle_m``: a turn about a point within the reach of the reference, down, up
    and sideways), and levelling legs can lift it by at most their travel (``Bounds.lift_m``).
    """
    traj = traj.sort_values(["trial", "vehicle", "time_s"], kind="stable")
    j = traj["vehicle"].to_numpy()
    same = (np.diff(traj["trial"].to_numpy()) == 0) & (np.diff(j) == 0)
    t = traj["time_s"].to_numpy()
    jj = j[1:][same]
    wet = t[1:][same] - np.maximum(t[:-1][same], b.drop_s[jj])
    dz = np.diff(traj["depth_m"].to_numpy())[same]
    dxy = np.hypot(np.diff(traj["x_m"].to_numpy())[same], np.diff(traj["y_m"].to_numpy())[same])
    settle = lift = np.zeros(len(jj))
    if landing_s is not None:
        ii = traj["trial"].to_numpy()[1:][same]
        landed = landing_s[ii, jj]
        into = (t[:-1][same] < landed) & (t[1:][same] >= landed)  # the step that ends in the landing
        settle, lift = np.where(into, b.settle_m[jj], 0.0), np.where(into, b.lift_m[jj], 0.0)
    bad = []
    if (wet < 0).any():
        bad.append("time runs backwards between samples")
    rise = settle + lift  # settling can raise the reference point too (a glider falling onto its hull)
    if (dz < -rise - tol_m).any() or (dz < 0)[rise == 0.0].any():
        bad.append(f"{int((dz < -rise).sum())} rises, up to {-dz.min():.3g} m")
    over = dz - b.dive_mps[jj] * wet - settle
    if (over > tol_m).any():
        bad.append(f"{int((over > tol_m).sum())} descents faster than the bound, by up to {over.max():.3g} m")
    reach = (b.lateral_mps[jj] + b.current_mps) * wet + Z_SIGMA * b.diffusion_m_per_sqrt_s[jj] * np.sqrt(wet)
    reach = reach + settle
    if (dxy - reach > tol_m).any():
        bad.append(f"{int((dxy - reach > tol_m).sum())} lateral moves beyond the bound, up to "
                   f"{(dxy - reach).max():.3g} m too far")  # fmt: skip
    wet_rows = traj["time_s"].to_numpy() > b.drop_s[j]
    dive = traj["dive_rate_mps"].to_numpy()[wet_rows]
    if not ((dive > 0) & (dive <= b.dive_mps[j[wet_rows]] * (1 + RTOL))).all():
        bad.append("a recorded dive rate outside (0, bound]")
    cmd = np.hypot(traj["cmd_vx_mps"].to_numpy(), traj["cmd_vy_mps"].to_numpy())
    if (cmd > b.lateral_mps[j] * (1 + RTOL) + 1e-15).any():
        bad.append(f"a commanded lateral speed {cmd.max():.3g} m/s above the bound")
    return bad


def impact_violations(land: pd.DataFrame, end: pd.DataFrame, b: Bounds) -> list[str]:
    """Landings whose impact speed or energy break the bounds, or disagree with the touchdown's record."""
    j = land["vehicle"].to_numpy()
    v = land["impact_speed_mps"].to_numpy()
    e = land["impact_energy_j"].to_numpy()
    bad = []
    if not ((v >= 0) & (v <= b.impact_mps[j] * (1 + RTOL))).all():
        bad.append(f"impact speed outside [0, {b.impact_mps.max():.3g}] m/s: {v.min():.3g}..{v.max():.3g}")
    cap = 0.5 * (b.mass_kg[j] + b.added_max_kg[j]) * b.impact_mps[j] ** 2
    if not ((e >= 0) & (e <= cap * (1 + RTOL))).all():
        bad.append(f"impact energy outside [0, 1/2 (m + m_a) v_max^2]: {e.min():.3g}..{e.max():.3g} J")
    lo = 0.5 * (b.mass_kg[j] + b.added_min_kg[j]) * v**2
    hi = 0.5 * (b.mass_kg[j] + b.added_max_kg[j]) * v**2
    if not ((e >= lo * (1 - RTOL)) & (e <= hi * (1 + RTOL))).all():
        bad.append("impact energy not within 1/2 (m + m_a) v^2 of its own impact speed")
    # the impact speed is the touchdown step's dive rate with its lateral speed (no resolved current here)
    if b.current_mps == 0.0:
        swept = np.sqrt(end["dive_rate_mps"].to_numpy() ** 2 + end["cmd_vx_mps"].to_numpy() ** 2
                        + end["cmd_vy_mps"].to_numpy() ** 2)  # fmt: skip
        if not np.allclose(v, swept, rtol=1e-9, atol=0.0):
            bad.append("impact speed is not the touchdown step's speed")
    return bad


@pytest.mark.parametrize("run", cases(), indirect=True)
def test_speed_and_depth_between_samples_within_the_models_limits(run):
    landing = run.results.state.vehicles.landing_time_s
    assert motion_violations(run.results.log_trajectories, run.bounds, landing) == []


@pytest.mark.parametrize("run", cases(), indirect=True)
def test_impact_speed_and_energy_within_bounds(run):
    res = run.results
    land = res.landings.sort_values(["trial", "vehicle"])
    assert (res.state.vehicles.status == LANDED).all()
    assert impact_violations(land, last_rows(res.log_trajectories), run.bounds) == []


# ----------------------------------------------------------------------------------------------------------
# the checkers catch what they are meant to


@pytest.fixture(scope="module")
def fractal_run() -> Run:
    return run_scenario(SCENARIOS / "landing" / "fractal.yaml")


@pytest.fixture(scope="module")
def channel_run() -> Run:
    return run_scenario(SCENARIOS / "fleet" / "row_of_8_round_robin.yaml")


def test_checkers_flag_a_point_under_the_floor(fractal_run):
    traj = fractal_run.results.log_trajectories.copy()
    assert below_floor(fractal_run, traj).empty and body_under_terrain(fractal_run, traj).empty
    k = traj.index[len(traj) // 2]
    traj.loc[k, "depth_m"] = float(floor_depth(fractal_run, traj.loc[k, "x_m"], traj.loc[k, "y_m"], traj.loc[k, "trial"])) + 1e-6
    assert list(below_floor(fractal_run, traj).index) == [k]
    assert list(body_under_terrain(fractal_run, traj).index) == [k]
    land = fractal_run.results.landings.copy()
    assert not_resting(fractal_run, land) == []
    travel = float(fractal_run.params.kernel.vehicles["leg_travel_m"][0])  # its legs level it: up to 0.4 m
    for shift in (1e-6, -(travel + 1e-6)):  # into the floor; hovering above it by more than the legs reach
        bad = land.copy()
        bad.loc[0, "rest_depth_m"] += shift
        assert not_resting(fractal_run, bad)


def test_checkers_flag_overlapping_replies(channel_run):
    rec = channel_run.receptions
    pulse = channel_run.scenario.navigation.pulse_s
    rx = rec.rx_s[0]
    assert len(rx) > 100 and overlapping(rx, pulse) == []
    assert overlapping(np.append(rx, rx[50] + 0.999 * pulse), pulse)
    assert overlapping(np.append(rx, rx[50] - 0.999 * pulse), pulse)
    assert overlapping(np.append(rx, rx[50] + 0.5 * pulse), pulse, codes=2) == []  # two codes: two at once
    assert overlapping(np.append(rx, [rx[50] + 0.3 * pulse, rx[50] + 0.6 * pulse]), pulse, codes=2)
    p = 2.0**-7  # exact in binary: touching, [1, 1 + p) then [1 + p, 1 + 2p), is not overlapping
    assert overlapping(np.array([1.0 + p, 1.0, 1.0 + 2 * p]), p) == []
    assert overlapping(np.array([1.0 + p, 1.0, 1.0 + 2 * p - 2.0**-40]), p) == [(1.0 + p, 1.0 + 2 * p - 2.0**-40)]
    assert over_own_pings(rx, pulse, rec.pings[0]) == []
    assert over_own_pings(np.append(rx, rec.pings[0][3, 0] + 0.5 * pulse), pulse, rec.pings[0])


def test_checkers_flag_nan_speed_rise_and_energy(fractal_run):
    res, b = fractal_run.results, fractal_run.bounds
    traj = res.log_trajectories.copy()
    assert non_finite(traj, {"fix_age_s": np.zeros(len(traj), dtype=bool)}) == []
    nan = traj.copy()
    nan.loc[nan.index[7], "x_m"] = np.nan
    assert non_finite(nan, {"fix_age_s": np.zeros(len(nan), dtype=bool)})
    assert summary_non_finite({"a": {"b": [1.0, math.inf]}}, set()) == ["a.b[1]=inf"]
    landing = res.state.vehicles.landing_time_s
    assert motion_violations(traj, b, landing) == []
    k = traj.index[len(traj) // 2]
    jump = traj.copy()
    jump.loc[k, "x_m"] += 2.0 * (b.lateral_mps.max() + Z_SIGMA * b.diffusion_m_per_sqrt_s.max()) + 1.0
    assert motion_violations(jump, b, landing)
    rise = traj.copy()
    rise.loc[k, "depth_m"] = traj.loc[traj.index[len(traj) // 2 - 1], "depth_m"] - 1e-3
    assert any("rises" in m for m in motion_violations(rise, b, landing))
    fast = traj.copy()
    fast.loc[k:, "depth_m"] += 0.01  # one step 1 cm deeper than its dive rate allows (1 m/s, 1 s)
    assert motion_violations(fast, b, landing)
    land = res.landings.sort_values(["trial", "vehicle"]).copy()
    end = last_rows(traj)
    assert impact_violations(land, end, b) == []
    hot = land.copy()
    hot["impact_energy_j"] *= 1.01
    assert impact_violations(hot, end, b)


@pytest.mark.parametrize("codes", [1, 2])
def test_replies_that_collide_are_garbled_and_the_received_ones_never_share_the_receiver(codes):
    """No shipped scenario's replies collide in these trials (each schedule keeps them apart): here the
    staggered schedule without its guard time (replies a pulse apart, jittered by the vehicles' motion)
    makes them collide, at 1000 m to keep it cheap. With one code the colliding replies are garbled;
    with two they may overlap in pairs, never three at once."""
    over = {"navigation.guard_s": 0.0, "navigation.codes": codes, "ocean.depth_m": 1000.0}
    path = SCENARIOS / "fleet" / "row_of_8_staggered.yaml"
    sc = fleet.load_scenario(path, overrides=over)
    layout = engine.build_params(sc, SEED)
    tap = ChannelTap(Recorder(layout.group_names, layout.group_index, layout.target_m))
    _, state = engine.run(sc, trials=TRIALS, seed=SEED, workers=1, sink=tap, log_trials=list(range(TRIALS)))
    rec = receptions(tap, sc.navigation.pulse_s, True)
    assert sum(len(r) for r in rec.rx_s) + rec.ambiguous == rec.received > 1000
    garbled = int(state.channel.vehicle["garbled"].sum())
    pairs = sum(len(overlapping(r, sc.navigation.pulse_s, 1)) for r in rec.rx_s)
    if codes == 1:
        assert garbled > 100 and pairs == 0
    else:
        assert pairs > 100  # two at once are separated
    assert all(overlapping(r, sc.navigation.pulse_s, codes) == [] for r in rec.rx_s)


def test_the_reconstruction_misses_no_received_reply(channel_run):
    """A reply the channel counts as received but the records do not show fails the reconstruction."""
    tap = channel_run.tap
    assert channel_run.receptions.ambiguous == 0
    step = len(tap.snaps) // 2
    bumped = ChannelTap(tap.recorder)
    bumped.times = tap.times
    bumped.snaps = [dict(s) for s in tap.snaps]
    for k in range(step, len(tap.snaps)):
        bumped.snaps[k]["lat_n"] = tap.snaps[k]["lat_n"] + 1  # one more received in the step ending at step
    with pytest.raises(AssertionError, match="replies finished"):
        receptions(bumped, channel_run.scenario.navigation.pulse_s, True)


# ----------------------------------------------------------------------------------------------------------
# a legged lander on a crest (found with this file)


@pytest.fixture(scope="module")
def crest_block() -> Results:
    """Block 11 (trials 11000-11999) of landing/fractal_obstacles.yaml at its own seed: 1,000 legged
    landings on rough ground (the whole block: a block's draws depend on its size)."""
    sc = fleet.load_scenario(SCENARIOS / "landing" / "fractal_obstacles.yaml")
    params = engine.build_params(sc, sc.seed)
    state = engine.rollout(params, 1000, engine.Streams.for_block(params.seed, 11))
    return Results(scenario=sc, params=params, state=state, seed=params.seed)


def test_legged_landers_on_rough_ground_never_sink_their_body_into_it(crest_block):
    res = crest_block
    run = Run(SCENARIOS / "landing" / "fractal_obstacles.yaml", res.scenario, res.params, res, None)
    land = res.landings
    assert land["landed"].all() and land["legs_deployed"].any()
    assert not_resting(run, land) == []  # every body touches the terrain, none of its vertices under it


def test_a_legged_lander_may_straddle_a_crest_with_its_axis_below_the_ground(crest_block):
    """The deployed lander_legs body stands on its three feet (1.116 m out from its axis); its reference
    point, at the feet's level on the axis, is open water between the legs. On a crest the ground under the
    axis is higher than under every foot, so the reference point is below the seafloor at its own (x, y) and
    altitude_at_landing_m is negative, by millimetres (docs/engine.md), while no vertex of the body is in the
    terrain (the test above). Only legged bodies with their legs out do this, and only by less than the
    terrain can rise from a foot to the axis (its steepest slope times the feet's radius: straddle_m)."""
    res = crest_block
    land = res.landings
    low = land[land["altitude_at_landing_m"] < -FLOOR_TOL_M]
    assert not low.empty  # 507 of the block's 1,000, down to -12 mm
    assert low["legs_deployed"].all()
    run = Run(SCENARIOS / "landing" / "fractal_obstacles.yaml", res.scenario, res.params, res, None)
    rows = low.assign(time_s=low["landing_time_s"])
    assert (-low["altitude_at_landing_m"].to_numpy() <= straddle_m(run, rows)).all()
    assert low["altitude_at_landing_m"].min() > -0.02  # centimetres at most: -12 mm in this block
