"""The step contract: a Python loop of engine.step is fleet.simulate, bit for bit; commands steer.

start -> step until done -> results must give the same landings frame, contact
events and summary as fleet.simulate for the same scenario, trials and seed,
on every path through the step: collisions with damage (the narrow phase
decides every step), the shared two-way channel, and the shared current over
rough terrain with landing contacts.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

import fleet
from fleet import engine
from tests.conftest import SCENARIOS

CASES = {
    "row_drop_5s, damage": (SCENARIOS / "fleet" / "row_drop_5s.yaml",
                            {"collisions.outcome": "damage", "collisions.damage_speed_mps": 0.01,
                             "ocean.depth_m": 1500.0}, 12),
    "two-way round robin": (SCENARIOS / "fleet" / "row_of_8_round_robin.yaml", {"ocean.depth_m": 1500.0}, 10),
    "OU current, fractal floor": (SCENARIOS / "landing" / "fractal.yaml",
                                  {"ocean.current.kind": ["white", "ou"], "fleet.glider.count": 4,
                                   "deployment.drop_interval_s": 5.0, "ocean.depth_m": 1500.0}, 16),
}  # fmt: skip


def loop(scenario, trials, seed, controller=None):
    """The public loop; returns (results, every step's events)."""
    state, params, streams = engine.start(scenario, trials, seed)
    events = []
    while not engine.done(state):
        commands = controller(state, params) if controller else None
        state, ev = engine.step(state, params, streams, commands)
        events.append(ev)
    return engine.results(state, params), events


def _same_summary(a: dict, b: dict) -> None:
    assert json.dumps(a, sort_keys=True, default=str) == json.dumps(b, sort_keys=True, default=str)


@pytest.mark.parametrize("case", list(CASES))
def test_a_python_loop_of_step_is_simulate_bit_for_bit(case):
    path, over, trials = CASES[case]
    sc = fleet.load_scenario(path, overrides=over)
    ref = fleet.simulate(sc, trials=trials, seed=4, workers=1)
    got, events = loop(sc, trials, 4)
    pd.testing.assert_frame_equal(got.landings, ref.landings, check_exact=True)
    pd.testing.assert_frame_equal(got.collisions, ref.collisions, check_exact=True)
    _same_summary(got.summary, ref.summary)
    if case.startswith("row_drop"):  # the damage path was taken, and it acted on the descent
        assert (ref.collisions["damaged"] > 0).any() and ref.landings["damaged"].any()
    # the step's typed events add up to the run's records
    assert sum(len(e.fix_trial) for e in events) == got.landings["fixes"].sum()
    assert sum(len(e.landing_trial) for e in events) == got.landings["landed"].sum()
    assert sum(len(e.contacts) for e in events) == len(got.collisions)
    if case.startswith("two-way"):
        assert sum(int(e.lost.sum()) for e in events) == got.landings["replies_lost"].sum()


def test_start_runs_one_block_only():
    sc = fleet.load_scenario(SCENARIOS / "thesis" / "basic_kinematic.yaml")
    with pytest.raises(ValueError, match="one block"):
        engine.start(sc, trials=1001)


#: the study's glider on the shared channel (HiPAP 500, round robin) instead of its idealised fixes
CHANNEL = {"navigation.timing": "two_way", "navigation.scheduler": "round_robin", "navigation.preset": "hipap_500",
           "navigation.bearing_sigma_deg": None}  # fmt: skip


def _thesis(law: str, extra: dict | None = None):
    over = {"ocean.depth_m": 600.0, "fleet.glider.control.law": law, "fleet.glider.control.gain": 2.0,
            "fleet.glider.count": 3, "fleet.glider.dive_rate_sigma_mps": 0.01, **(extra or {})}  # fmt: skip
    return fleet.load_scenario(SCENARIOS / "thesis" / "basic_kinematic.yaml", overrides=over)


def proportional(state, params):
    """The study's law from outside (Eq. 3.6): -K alpha zdot_ref, alpha the angle of the held fix (its offset
    from the vehicle's target, ``engine.held_fix``) seen at the depth the fix was taken at under thesis_hold
    (the study holds the measurement), at the vehicle's depth now on the channel (where ``fix_depth_m`` stays
    0), zdot_ref its group's planned dive rate; no fix yet: no command. (The C library's atan, as the kernel's.)"""
    v = state.vehicles
    gain = 2.0
    off = engine.held_fix(state, params)
    depth = np.where(v.fix_depth_m > 0, v.fix_depth_m, v.depth_m)
    depth = np.broadcast_to(depth[..., None], off.shape)
    alpha = np.vectorize(lambda x, d: math.atan(x / d) if d > 0 else math.atan2(x, d))(off, depth)
    alpha = np.where(v.fixes[..., None] > 0, alpha, 0.0)
    return -gain * alpha * params.plan_dive_mps[None, :, None]


@pytest.mark.parametrize("timing", ["thesis_hold", "two_way"])
def test_commands_equal_to_the_built_in_law_reproduce_the_built_in_run(timing):
    extra = CHANNEL if timing == "two_way" else {}
    built_in = fleet.simulate(_thesis("proportional_angle", extra), trials=20, seed=7)
    external, _ = loop(_thesis("external", extra), 20, 7, proportional)
    if timing == "two_way":  # the held offset seen at the depth now: the built-in law's own operands
        pd.testing.assert_frame_equal(external.landings, built_in.landings, check_exact=True)
    else:  # to rounding: the built-in law holds the measured angle itself, atan(tan(alpha_m)) here
        pd.testing.assert_frame_equal(external.landings, built_in.landings, check_exact=False, rtol=0, atol=1e-9)
        assert (external.landings.fixes == built_in.landings.fixes).all()
    passive = fleet.simulate(_thesis("none", extra), trials=20, seed=7)
    assert passive.summary["sigma_e_m"] > 2 * built_in.summary["sigma_e_m"]  # the commands did steer


def test_commands_are_saturated_and_feed_the_extended_dive_rate():
    over = {"fleet.glider.control.law": "external", "ocean.depth_m": 300.0}
    sc = fleet.load_scenario(SCENARIOS / "thesis" / "extended_kinematic.yaml", overrides=over)
    state, params, streams = engine.start(sc, trials=2, seed=1)
    push = np.zeros((2, 1, 2))
    push[..., 0] = 3.0  # far beyond Xmax = 0.5 m/s
    for _ in range(20):
        state, _ = engine.step(state, params, streams, push)
    v = state.vehicles
    np.testing.assert_allclose(v.vel_mps[..., 0], 0.5)
    np.testing.assert_allclose(v.dive_mps, 0.55, atol=1e-3)  # the extended model's dive rate at 0.5 m/s


@pytest.mark.parametrize("bad, words", [
    (None, "external"), (np.zeros((2, 3, 3)), "shape"), (np.full((2, 3, 2), np.nan), "NaN"),
])  # fmt: skip
def test_bad_commands_are_refused(bad, words):
    state, params, streams = engine.start(_thesis("external"), trials=2, seed=1)
    with pytest.raises(ValueError, match=words):
        engine.step(state, params, streams, bad)


def test_simulate_refuses_a_scenario_that_needs_commands():
    with pytest.raises(ValueError, match="commands"):
        fleet.simulate(_thesis("external"), trials=2)


@pytest.mark.parametrize("ship", ["over the target", "steaming past a row"])
def test_the_held_fix_is_the_offset_the_fix_measured(ship):
    """No measurement noise: a thesis_hold fix holds the vehicle's offset where the fix was taken, whether the
    ship is over the target or away from it (on a track past a row of targets)."""
    over = {"navigation.bearing_sigma_deg": 0.0, "ocean.depth_m": 300.0}
    if ship != "over the target":
        over.update({"fleet.glider.count": 3, "deployment.drop_interval_s": 60.0, "deployment.release": "ship",
                     "deployment.targets": {"layout": "line", "spacing_m": 60.0, "heading_deg": 90.0},
                     "ship.mode": "track", "ship.waypoints_m": [[0.0, 0.0], [4000.0, 0.0]], "ship.speed_mps": 1.0})
    sc = fleet.load_scenario(SCENARIOS / "thesis" / "basic_kinematic.yaml", overrides=over)
    state, params, streams = engine.start(sc, trials=5, seed=3)
    checked = 0
    while not engine.done(state):
        state, ev = engine.step(state, params, streams)
        if len(ev.fix_trial):  # fixes are taken at the step's end, where the vehicles are now
            i, j = ev.fix_trial, ev.fix_vehicle
            held = engine.held_fix(state, params)[i, j]
            np.testing.assert_allclose(held, state.vehicles.pos_m[i, j] - params.target_m[j], atol=1e-9)
            np.testing.assert_array_equal(ev.fix_valid_s, state.time_s)
            np.testing.assert_allclose(ev.fix_offset_m, held)
            checked += len(i)
    assert checked > 100


def test_the_two_way_fix_is_the_position_at_its_time_of_validity():
    over = {"navigation.bearing_sigma_deg": 0.0, "navigation.range_sigma_fraction": 0.0, "navigation.range_sigma_m": 0.0,
            "ship.gps_sigma_m": 0.0, "ship.wander_sigma_m": 0.0, "ocean.depth_m": 600.0}  # fmt: skip
    sc = fleet.load_scenario(SCENARIOS / "fleet" / "row_of_8_round_robin.yaml", overrides=over)
    state, params, streams = engine.start(sc, trials=2, seed=3)
    path = []
    while not engine.done(state):
        path.append(state.vehicles.pos_m.copy())
        state, ev = engine.step(state, params, streams)
        for i, j, valid, off in zip(ev.fix_trial, ev.fix_vehicle, ev.fix_valid_s, ev.fix_offset_m, strict=True):
            k = int(math.floor(valid / params.dt_s))  # the step the reply was sent in: linear motion inside it
            frac = valid / params.dt_s - k
            at = path[k][i, j] + frac * ((path[k + 1] if k + 1 < len(path) else state.vehicles.pos_m)[i, j] - path[k][i, j])
            np.testing.assert_allclose(off, at - params.target_m[j], atol=1e-6)
