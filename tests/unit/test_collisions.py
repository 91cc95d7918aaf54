"""Collisions: broad + narrow phase against brute-force fcl, swept motion, the row-drop scenarios."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fleet
from fleet import engine
from fleet.collisions import BodyParams, Candidates, Contacts, NarrowPhase, broad_phase
from fleet.scenario import validate_data
from fleet.scenario.schema import BodyConfig
from fleet.state import VEHICLE
from fleet.vehicles.bodies import body_mesh, bounding_radius
from tests.conftest import SCENARIOS

KINDS = ("glider", "lander", "lander_legs")
MESHES = [body_mesh(BodyConfig(kind=k)) for k in KINDS]
LOWEST = np.array([m.vertices[:, 2].min() for m in MESHES])


def ours(kinds, xyz0, xyz1):
    """Pairs the engine's own broad phase and narrow phase (Contacts.decide) find in one trial.

    ``xyz0``, ``xyz1`` (v, 3): the bodies' mesh origins at the step's start and
    end; the engine works with reference points (each body's lowest point).
    """
    v = len(kinds)
    veh = np.zeros((1, v), VEHICLE)
    low = np.column_stack([np.zeros(v), np.zeros(v), LOWEST[kinds]])
    ref0, ref1 = xyz0 + low, xyz1 + low
    veh["prev_pos_m"][0], veh["prev_depth_m"][0] = ref0[:, :2], -ref0[:, 2]
    veh["pos_m"][0], veh["depth_m"][0] = ref1[:, :2], -ref1[:, 2]
    radius = np.array([bounding_radius(MESHES[k], (0.0, 0.0, LOWEST[k])) for k in kinds])
    cand = Candidates.empty(1000, v)
    broad_phase(0, 0.0, BodyParams(radius, 2 * radius.max(), np.zeros((0, 7))), veh,
                np.arange(v)[None, :].copy(), cand)  # fmt: skip
    judge = Contacts(MESHES, np.asarray(kinds), np.asarray(kinds), [], LOWEST, 1.0, None)
    contacts = judge.decide(cand.rows(int(cand.count[0])), {}, np.zeros((1, v), np.int8), np.random.default_rng(0))
    return {(c.vehicle_a, c.vehicle_b) for c in contacts}


@settings(max_examples=60, deadline=None)
@given(v=st.integers(2, 8), seed=st.integers(0, 2**20))
def test_broad_and_narrow_phase_equal_brute_force_fcl(v, seed):
    rng = np.random.default_rng(seed)
    kinds = rng.integers(0, 3, v)
    xyz = rng.uniform(-1.5, 1.5, (v, 3))
    narrow = NarrowPhase(MESHES, kinds)
    brute = {(a, b) for a in range(v) for b in range(a + 1, v) if narrow.collide(a, b, xyz[a], xyz[b])}
    assert ours(kinds, xyz, xyz) == brute


def test_head_on_at_3_mps_with_a_1_s_step_is_caught():
    # two gliders 2 m apart at one depth close at 3 m/s: after the step they have passed
    # each other and are 1 m apart again; neither end of the step overlaps
    kinds = np.array([0, 0])
    xyz0 = np.array([[-1.0, 0.0, -100.0], [1.0, 0.0, -100.0]])
    xyz1 = np.array([[0.5, 0.0, -100.0], [-0.5, 0.0, -100.0]])
    narrow = NarrowPhase(MESHES, kinds)
    assert not narrow.collide(0, 1, xyz0[0], xyz0[1]) and not narrow.collide(0, 1, xyz1[0], xyz1[1])
    assert ours(kinds, xyz0, xyz1) == {(0, 1)}


def test_water_column_collisions_in_the_5_s_drop_and_none_in_the_120_s_drop():
    close = fleet.simulate(fleet.load_scenario(SCENARIOS / "fleet" / "row_drop_5s.yaml"), trials=40)
    apart = fleet.simulate(fleet.load_scenario(SCENARIOS / "fleet" / "row_drop_120s.yaml"), trials=40)
    assert close.summary["collisions_descent_per_trial"] > 1.0
    assert close.summary["p_trial_with_collision"] > 0.5
    assert apart.summary["collisions_descent_per_trial"] == 0.0
    assert apart.summary["collisions_landing_per_trial"] > 0.0  # they still land on one target
    ev = close.collisions
    assert set(ev["phase"]) == {"water", "landing"}
    assert close.summary["collisions_per_trial"] == len(ev) / 40
    # every vehicle named in an event is flagged in landings, and only those
    flagged = close.landings.loc[close.landings["collided"], ["trial", "vehicle"]]
    named = pd.concat([ev[["trial", "vehicle_a"]].set_axis(["trial", "vehicle"], axis=1),
                       ev[["trial", "vehicle_b"]].set_axis(["trial", "vehicle"], axis=1)]).drop_duplicates()  # fmt: skip
    assert set(map(tuple, flagged.to_numpy())) == set(map(tuple, named.to_numpy()))


def test_collisions_are_deterministic_across_workers():
    sc = fleet.load_scenario(SCENARIOS / "fleet" / "row_drop_5s.yaml")
    a = fleet.simulate(sc, trials=1100, workers=1).collisions
    b = fleet.simulate(sc, trials=1100, workers=2).collisions
    pd.testing.assert_frame_equal(a, b, check_exact=True)


def test_damage_outcome_stops_steering():
    sc = fleet.load_scenario(SCENARIOS / "fleet" / "row_drop_5s.yaml",
                             overrides={"collisions.outcome": "damage", "collisions.damage_speed_mps": 0.001})  # fmt: skip
    res = fleet.simulate(sc, trials=40)
    hurt = res.landings["damaged"]
    assert hurt.any() and not hurt.all()
    water = res.collisions[res.collisions["phase"] == "water"]
    assert (water["damaged"] > 0).all()  # at 1 mm/s scale every contact damages


def test_collision_checks_find_coinciding_bodies_and_cost_a_single_vehicle_nothing():
    # two gliders released together with no noise fall as one body: in contact from the start
    over = {"fleet.glider.count": 2, "ocean.current.sigma_m_per_sqrt_s": 0.0, "navigation.bearing_sigma_deg": 0.0,
            "ocean.depth_m": 100.0}  # fmt: skip
    sc = fleet.load_scenario(SCENARIOS / "thesis" / "basic_kinematic.yaml", overrides=over)
    on = fleet.simulate(sc, trials=3)
    off = fleet.simulate(sc.model_copy(update={"collisions": sc.collisions.model_copy(update={"enabled": False})}), trials=3)
    assert len(on.collisions) == 3 and set(on.collisions["phase"]) == {"water"} and on.landings["collided"].all()
    assert len(off.collisions) == 0 and not off.landings["collided"].any()
    # one vehicle: nothing to check, and the results are those of a run without checks
    one = fleet.load_scenario(SCENARIOS / "thesis" / "basic_kinematic.yaml")
    no = one.model_copy(update={"collisions": one.collisions.model_copy(update={"enabled": False})})
    pd.testing.assert_frame_equal(fleet.simulate(one, trials=50).landings, fleet.simulate(no, trials=50).landings,
                                  check_exact=True)  # fmt: skip


def test_events_parquet_written(tmp_path):
    from typer.testing import CliRunner

    from fleet.cli import app

    r = CliRunner().invoke(app, ["run", str(SCENARIOS / "fleet" / "row_drop_5s.yaml"), "-n", "10", "--out", str(tmp_path), "-q"])
    assert r.exit_code == 0, r.output
    ev = pd.read_parquet(tmp_path / "events.parquet")
    assert list(ev.columns) == ["time_s", "trial", "vehicle_a", "vehicle_b", "relative_speed_mps", "phase", "damaged", "obstacle"]
    assert len(ev) > 0 and (ev["vehicle_a"] < ev["vehicle_b"]).all()


def test_body_meshes_are_watertight_volumes():
    for m in MESHES + [body_mesh(BodyConfig(kind="lander_legs"), deployed=True)]:
        assert m.is_watertight
    glider = MESHES[0]
    extent = glider.bounds[1] - glider.bounds[0]
    assert extent[2] == pytest.approx(0.7772, abs=1e-6)
    assert extent[0] == pytest.approx(0.2985, abs=0.01)  # span at the fin tips


def test_scenario_validation_of_collisions():
    with pytest.raises(fleet.InputError):
        validate_data(fleet.Scenario, {"schema_version": 2, "name": "x", "fleet": {"g": {"model": "basic"}},
                                       "collisions": {"outcome": "explode"}}, "<t>")  # fmt: skip


def test_obstacles_are_hit_and_flagged():
    sc = fleet.load_scenario(SCENARIOS / "landing" / "fractal_obstacles.yaml")
    res = fleet.simulate(sc, trials=2000, workers=2)
    ev = res.collisions
    assert len(ev) > 0 and (ev["vehicle_b"] == -1).all() and set(ev["obstacle"]) <= {0, 1}
    hit = res.landings.loc[res.landings["collided"], "trial"]
    assert set(hit) == set(ev["trial"])
    # the landers that touched the wellhead landed (or first touched it) within its reach
    first = ev[ev["obstacle"] == 0].drop_duplicates("trial")
    at = res.landings.set_index("trial").loc[first["trial"], ["x_m", "y_m"]]
    assert (np.hypot(at["x_m"] - 15.0, at["y_m"]) < 6.0).all()


def test_obstacle_mesh_must_be_watertight(tmp_path):
    import trimesh
    from typer.testing import CliRunner

    from fleet.cli import app

    open_box = trimesh.creation.box(extents=[1, 1, 1])
    open_box.faces = open_box.faces[:-2]  # one side missing
    open_box.export(tmp_path / "open.stl")
    text = (SCENARIOS / "landing" / "fractal_obstacles.yaml").read_text().replace(
        "      - kind: box\n        position_m: [0.0, 10.0]\n        size_m: [1.5, 1.5, 1.0]\n",
        "      - kind: mesh\n        position_m: [0.0, 10.0]\n        file: open.stl\n")  # fmt: skip
    path = tmp_path / "s.yaml"
    path.write_text(text)
    r = CliRunner().invoke(app, ["validate", str(path)])
    assert r.exit_code == 2 and r.stderr.count("\n") == 1
    assert "ocean.seafloor.obstacles.1" in r.stderr and "not watertight" in r.stderr


@pytest.mark.parametrize("name, over", [("row_drop_5s.yaml", {"ocean.depth_m": 1200.0}),
                                        ("row_drop_120s.yaml", {"ocean.depth_m": 600.0})])  # fmt: skip
def test_skipping_steps_on_clearance_misses_no_contact(name, over):
    """The broad phase skips a trial while its clearance lasts; checking every step finds the same contacts."""
    sc = fleet.load_scenario(SCENARIOS / "fleet" / name, overrides=over)
    state, params, streams = engine.start(sc, 6, 3)
    skipped = 0
    while not engine.done(state):
        state, _ = engine.step(state, params, streams)
        skipped += int((state.kernel.broad.clear_m > 0).sum())  # trials whose next step may be skipped
        state.kernel.broad.clear_m[:] = 0.0  # force the full check every step
    forced = engine.results(state, params)
    ref = fleet.simulate(sc, trials=6, seed=3, workers=1)
    assert skipped > 0  # the skip was available, so the reference run took it
    pd.testing.assert_frame_equal(forced.collisions, ref.collisions, check_exact=True)
    pd.testing.assert_frame_equal(forced.landings, ref.landings, check_exact=True)
    if name == "row_drop_5s.yaml":
        assert len(ref.collisions) > 0
