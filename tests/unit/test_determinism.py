"""Same scenario and seed: bit-identical results for any number of workers."""

from __future__ import annotations

import numpy as np
import pandas as pd
from typer.testing import CliRunner

import fleet
from fleet import engine
from fleet.cli import app


def test_landings_identical_for_1_and_2_workers(basic_path, tmp_path):
    runner = CliRunner()
    frames = []
    for w in (1, 2):
        out = tmp_path / f"w{w}"
        r = runner.invoke(app, ["run", str(basic_path), "--trials", "2500", "--workers", str(w), "--out", str(out), "-q"])
        assert r.exit_code == 0, r.output
        frames.append(pd.read_parquet(out / "landings.parquet"))
        assert (out / "summary.json").exists()
    assert (tmp_path / "w1" / "landings.parquet").read_bytes() == (tmp_path / "w2" / "landings.parquet").read_bytes()
    pd.testing.assert_frame_equal(frames[0], frames[1], check_exact=True)


def test_blocks_do_not_depend_on_trial_count(basic_path):
    """The first 1000 trials (block 0) are the same whether we run 1000 or 2500."""
    sc = fleet.load_scenario(basic_path)
    _, a = engine.run(sc, trials=1000, workers=1)
    _, b = engine.run(sc, trials=2500, workers=2)
    np.testing.assert_array_equal(a.pos_m, b.pos_m[:1000])


def test_seed_changes_results(basic_path):
    sc = fleet.load_scenario(basic_path)
    a = fleet.simulate(sc, trials=50, seed=1).landings
    b = fleet.simulate(sc, trials=50, seed=2).landings
    assert not np.array_equal(a["x_m"], b["x_m"])


def test_step_is_pure_and_rollout_equals_repeated_steps(basic_path):
    sc = fleet.load_scenario(basic_path, overrides={"ocean.depth_m": 60.0})
    params = engine.build_params(sc)
    streams = engine.Streams.for_block(9, 0)
    state = engine.initial_state(params, 5, streams)
    before = state.copy()
    landed_any = np.zeros((5, 1), bool)
    for _ in range(sc.max_steps):
        state, events = engine.step(state, params, streams)
        landed_any |= events["landed"]
        if (state.status == 1).all():
            break
    np.testing.assert_array_equal(before.pos_m, engine.initial_state(params, 5, streams).pos_m)
    assert landed_any.all()
    ref = engine.rollout(params, 5, engine.Streams.for_block(9, 0))
    np.testing.assert_array_equal(state.pos_m, ref.pos_m)
    np.testing.assert_array_equal(state.landing_time_s, ref.landing_time_s)
