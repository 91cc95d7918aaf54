"""Same scenario and seed: bit-identical results for any number of workers."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

import fleet
from fleet import engine
from fleet.cli import app
from tests.conftest import SCENARIOS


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
    np.testing.assert_array_equal(a.vehicles.pos_m, b.vehicles.pos_m[:1000])


def test_seed_changes_results(basic_path):
    sc = fleet.load_scenario(basic_path)
    a = fleet.simulate(sc, trials=50, seed=1).landings
    b = fleet.simulate(sc, trials=50, seed=2).landings
    assert not np.array_equal(a["x_m"], b["x_m"])


def _arrays(state):
    """Every array of a state's records, by path (structured fields one by one)."""
    out = {}

    def walk(rec, path):
        if isinstance(rec, np.ndarray):
            if rec.dtype.names:
                for name in rec.dtype.names:
                    out[f"{path}.{name}"] = rec[name]
            else:
                out[path] = rec
        elif isinstance(rec, tuple):
            for name, item in zip(getattr(rec, "_fields", range(len(rec))), rec, strict=True):
                walk(item, f"{path}.{name}")

    walk(state.kernel, "kernel")
    return out


@pytest.mark.parametrize("name", ["thesis/basic_kinematic.yaml", "fleet/row_of_8_staggered.yaml"])
def test_step_leaves_its_input_untouched_and_advances_a_copy(name):
    """Every array of the given state, drawn ones included, is unchanged by step; the new one has moved."""
    sc = fleet.load_scenario(SCENARIOS / name, overrides={"ocean.depth_m": 80.0})
    state, params, streams = engine.start(sc, trials=4, seed=9)
    for _ in range(30):  # into the water, fixes taken or in flight, noise drawn
        state, _ = engine.step(state, params, streams)
    before = {k: v.copy() for k, v in _arrays(state).items()}
    after, _ = engine.step(state, params, streams)
    for key, value in _arrays(state).items():
        np.testing.assert_array_equal(value, before[key], err_msg=key)
    assert after.step == state.step + 1
    assert not np.array_equal(after.vehicles.pos_m, state.vehicles.pos_m)  # the noise moved them
    assert not np.shares_memory(after.kernel.vehicles, state.kernel.vehicles)
