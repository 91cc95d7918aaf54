"""The engine's contracts: one implementation per law, commands with a kind, records down the call tree."""

from __future__ import annotations

import inspect
import math
import pkgutil
from importlib import import_module

import numpy as np
import pytest

import fleet
from fleet import engine
from fleet.api import evaluate, simulate
from fleet.engine.commands import Commands
from fleet.engine.state import FALLING
from fleet.guidance.control import SOURCES, Law, command
from fleet.guidance.observation import ANGLE_EAST, ANGLE_NORTH, observe
from tests.conftest import SCENARIOS

#: the study's glider under a ship steaming east at 1 m/s over a row of targets, with a spread of dive rates
#: (the built-in law and the policy must agree whatever each body's own dive rate is)
MOVING = {
    "ocean.depth_m": 1200.0,
    "fleet.glider.count": 3,
    "fleet.glider.dive_rate_sigma_mps": 0.05,
    "fleet.glider.max_lateral_speed_mps": 0.5,
    "fleet.glider.control.gain": 2.0,
    "fleet.glider.control.filter_tau_s": 30.0,
    "deployment.drop_interval_s": 60.0,
    "deployment.release": "ship",
    "deployment.targets": {"layout": "line", "spacing_m": 60.0, "heading_deg": 90.0},
    "ship.mode": "track",
    "ship.waypoints_m": [[0.0, 0.0], [4000.0, 0.0]],
    "ship.speed_mps": 1.0,
}


@pytest.mark.parametrize("timing", ["thesis_hold", "two_way"])
def test_the_proportional_angle_policy_is_the_built_in_law_under_a_moving_ship(timing):
    over = {**MOVING, "navigation.timing": timing}
    if timing == "two_way":
        over.update({"navigation.scheduler": "round_robin", "navigation.preset": "hipap_500",
                     "navigation.bearing_sigma_deg": None})  # fmt: skip
    built_in = fleet.load_scenario(SCENARIOS / "thesis" / "basic_kinematic.yaml", overrides=over)
    driven = fleet.load_scenario(SCENARIOS / "thesis" / "basic_kinematic.yaml",
                                 overrides={**over, "fleet.glider.control.law": "external"})  # fmt: skip
    a = simulate(built_in, trials=20, seed=5).landings
    b = evaluate("proportional_angle", driven, trials=20, seed=5).landings
    moved = np.hypot(a.x_m - a.target_x_m, a.y_m - a.target_y_m)
    assert moved.max() > 1.0  # the law steers against a real offset (the ship's track moves the release)
    assert np.abs(a.x_m - b.x_m).max() < 1e-9 and np.abs(a.y_m - b.y_m).max() < 1e-9
    assert (a.fixes == b.fixes).all()


def _atan(x, d):
    return np.vectorize(lambda a, b: math.atan(a / b) if b > 0 else math.atan2(a, b), otypes=[float])(x, d)


@pytest.mark.parametrize("timing", ["thesis_hold", "two_way"])
def test_the_law_acts_on_the_held_measurement_or_the_held_offset(timing):
    """Under thesis_hold the law's angle is the measurement, held from fix to fix at the fix's depth (the
    study's sample-and-hold: constant while the vehicle sinks); on the channel it is the held offset seen at
    the vehicle's depth now. The observation shows the angle the law acts on next."""
    over = {**MOVING, "navigation.timing": timing, "ship.mode": "station", "deployment.drop_interval_s": 20.0,
            "ocean.depth_m": 2000.0 if timing == "thesis_hold" else 400.0}  # thesis_hold: a fix every step above 750 m
    if timing == "two_way":
        over.update({"navigation.scheduler": "round_robin", "navigation.preset": "hipap_500",
                     "navigation.bearing_sigma_deg": None})  # fmt: skip
    sc = fleet.load_scenario(SCENARIOS / "thesis" / "basic_kinematic.yaml", overrides=over)
    state, params, streams = engine.start(sc, trials=4, seed=2)
    held_between = changed = fixes_seen = 0
    while not engine.done(state):
        prev_angle, prev_fixes = state.vehicles.held_rad.copy(), state.vehicles.fixes.copy()
        state, _ = engine.step(state, params, streams)
        v = state.vehicles
        falling = v.status == FALLING
        angle = v.held_rad
        np.testing.assert_array_equal(observe(state, params)[..., [ANGLE_EAST, ANGLE_NORTH]], angle)
        has = falling & (v.fixes > 0)
        off = engine.held_fix(state, params)
        if timing == "thesis_hold":
            same = has & (v.fixes == prev_fixes)  # no new fix this step: the angle is held as it was
            np.testing.assert_array_equal(angle[same], prev_angle[same])
            held_between += int(same.sum())
            new = has & (v.fixes > prev_fixes)  # a new fix: its offset seen at the fix's depth
            want = _atan(off[new], np.broadcast_to(v.fix_depth_m[..., None], off.shape)[new])
            np.testing.assert_allclose(angle[new], want, rtol=0, atol=1e-12)
            fixes_seen += int(new.sum())
        else:
            want = _atan(off[has], np.broadcast_to(v.depth_m[..., None], off.shape)[has])
            np.testing.assert_array_equal(angle[has], want)
            changed += int((has & (v.fixes == prev_fixes) & np.any(angle != prev_angle, axis=-1)).sum())
            fixes_seen += int(has.sum())
    assert fixes_seen > 100
    assert held_between > 100 if timing == "thesis_hold" else changed > 100  # seen sinking, between fixes


def test_every_law_names_its_source_and_every_kernel_law_steers():
    assert all(m.source in SOURCES for m in Law)
    assert set(Law.commanded()) == {int(m) for m in Law if m.source != "kernel"}
    for m in Law:
        if m.source == "kernel" and m is not Law.none:
            assert command(int(m), 1.0, 0.1, 1.0) == pytest.approx(-0.1)  # a kernel law without a branch would be 0
    assert command(int(Law.none), 1.0, 0.1, 1.0) == 0.0


def test_a_new_law_must_say_where_its_commands_come_from():
    with pytest.raises(ValueError, match="source"):  # the members' constructor, as a new member would run it
        Law._new_member_(Law, 99, "a law", "somewhere")


def _fin_glider():
    return fleet.load_scenario(SCENARIOS / "pool" / "prototype_drop.yaml",
                               overrides={"fleet.prototype.control.law": "external", "fleet.prototype.dynamic.inner_loop": False})  # fmt: skip


def test_step_refuses_commands_of_the_wrong_kind():
    sc = _fin_glider()
    state, params, streams = engine.start(sc, trials=2, seed=1)
    zeros = np.zeros((2, params.vehicles, 2))
    with pytest.raises(ValueError, match=r"group 'prototype' are fin deflections .*Commands\.fin_deflection"):
        engine.step(state, params, streams, zeros)  # a bare array is lateral velocity
    with pytest.raises(ValueError, match="fin deflections"):
        engine.step(state, params, streams, Commands.lateral_velocity(zeros))
    engine.step(state, params, streams, Commands.fin_deflection(zeros))
    kin = fleet.load_scenario(SCENARIOS / "thesis" / "basic_kinematic.yaml",
                              overrides={"fleet.glider.control.law": "external"})  # fmt: skip
    state, params, streams = engine.start(kin, trials=2, seed=1)
    with pytest.raises(ValueError, match=r"lateral velocitys? .*Commands\.lateral_velocity"):
        engine.step(state, params, streams, Commands.fin_deflection(np.zeros((2, 1, 2))))
    engine.step(state, params, streams, np.zeros((2, 1, 2)))


def test_a_policy_cannot_drive_a_body_that_takes_fin_deflections():
    with pytest.raises(ValueError, match="takes fin deflections"):
        evaluate("kalman", _fin_glider(), trials=2, seed=1)


def _dispatchers():
    """Every compiled function of the package: (qualified name, Python function)."""
    from numba.core.registry import CPUDispatcher

    seen = {}
    for mod in pkgutil.walk_packages(fleet.__path__, "fleet."):
        if mod.name == "fleet.__main__":
            continue
        try:
            m = import_module(mod.name)
        except ImportError:  # an optional extra (e.g. a cluster scheduler) that is not installed
            continue
        for value in vars(m).values():
            if isinstance(value, CPUDispatcher) and value.py_func.__module__ == m.__name__:
                seen[f"{m.__name__}.{value.py_func.__qualname__}"] = value.py_func
    return seen


def test_no_compiled_function_takes_more_than_ten_positional_parameters():
    found = _dispatchers()
    assert len(found) > 100  # the walk found the kernels
    many = {name: len(inspect.signature(f).parameters) for name, f in found.items()
            if len(inspect.signature(f).parameters) > 10}  # fmt: skip
    assert not many, many


def test_optional_variants_must_take_the_same_parameters():
    from fleet.engine.jit import optional

    def absent(a, b):
        return 0

    with pytest.raises(TypeError, match="different parameters"):

        @optional(absent)
        def present(a, b, c):
            return 1


def test_one_gravity():
    from fleet.engine import constants
    from fleet.physics.vehicles import dynamic_setup as dynamic
    from fleet.physics.vehicles import hydrostatics

    assert inspect.signature(hydrostatics.terminal_velocity).parameters["g"].default == constants.GRAVITY_MPS2
    assert "GRAVITY_MPS2" not in vars(dynamic) or dynamic.GRAVITY_MPS2 is constants.GRAVITY_MPS2
    assert constants.GRAVITY_MPS2 == 9.80665 and math.isfinite(constants.GRAVITY_MPS2)


def test_the_weak_fins_warning_names_the_group(monkeypatch):
    from fleet.physics.vehicles import dynamic_setup as dynamic

    monkeypatch.setattr(dynamic, "MIN_TRIM_GAIN", 1e9)  # every body's fins are "too weak" now
    sc = fleet.load_scenario(SCENARIOS / "thesis" / "dynamic_glider.yaml")
    with pytest.warns(UserWarning, match=r"^fleet\.glider: its fins barely move it"):
        dynamic.dynamic_record(sc)


#: issue 22 item 7: a module longer than this is split by responsibility (re-exporting the moved names)
MAX_MODULE_LINES = 600


def test_no_module_over_600_lines():
    """Every fleet/**/*.py is at most MAX_MODULE_LINES lines (as ``wc -l`` counts them)."""
    from pathlib import Path

    root = Path(fleet.__file__).resolve().parent
    sizes = {}
    for p in root.rglob("*.py"):
        lines = p.read_text(encoding="utf-8").splitlines()
        sizes[p.relative_to(root.parent).as_posix()] = len(lines)
    assert len(sizes) > 50 and "fleet/engine/budget.py" in sizes  # the walk found the package
    over = {name: n for name, n in sorted(sizes.items()) if n > MAX_MODULE_LINES}
    assert not over, f"modules over {MAX_MODULE_LINES} lines (split them by responsibility): {over}"


def test_joined_episodes_keep_the_records_layout():
    """Episodes with streams of their own are joined into one state; its records keep the padded dtype the
    kernel was compiled for (numpy's concatenate packs it, 448 to 408 bytes, and numba compiled a second
    kernel for the environments)."""
    from fleet.engine.loop import initial_episodes
    from fleet.engine.params import build_params
    from fleet.engine.state import SHIP, VEHICLE

    params = build_params(fleet.load_scenario(SCENARIOS / "fleet" / "row_of_8_staggered.yaml"))
    state, _ = initial_episodes(params, [1, 2, 3])
    assert state.kernel.vehicles.dtype == VEHICLE and state.kernel.vehicles.dtype.itemsize == VEHICLE.itemsize
    assert state.kernel.ship.dtype == SHIP and state.kernel.vehicles.shape == (3, params.vehicles)
    assert state.kernel.vehicles.ctypes.data % 64 == 0  # on a cache line, as every state the loop makes


@pytest.mark.parametrize("concept, over", [("08_glider_kalman_legs", {}), ("01_tracking", {"deployment.release": "adaptive"}),
                                           ("02_owtt", {"deployment.calibration.kind": "first_lander"})])  # fmt: skip
def test_a_retrys_wait_is_taken_in_one_call_with_the_same_results(concept, over, monkeypatch):
    """A stepped rollout (a policy law, the ship's tracking or adaptive release) takes the steps with no body
    in the water (a retry's wait for its drop) in one kernel call: the same steps and draws as one at a time."""
    from fleet.engine import loop

    sc = fleet.load_scenario(SCENARIOS / "concepts" / f"{concept}.yaml", {"trials": 3, **over})
    calls = []
    real = loop._advance
    monkeypatch.setattr(loop, "_advance", lambda k0, k_end, *a: calls.append(k_end - k0) or real(k0, k_end, *a))
    fast = simulate(sc)
    waits = [n for n in calls if n > 1]
    fast_calls = len(calls)
    calls.clear()
    monkeypatch.setattr(loop, "_idle_until", lambda veh, params, k: k)  # every step from Python
    slow = simulate(sc)
    assert waits and max(calls) == 1 and len(calls) == fast_calls - len(waits) + sum(waits)  # as many steps
    assert fast.landings.equals(slow.landings)
    assert fast.collisions.equals(slow.collisions)
    assert fast.summary["operations"] == slow.summary["operations"]
