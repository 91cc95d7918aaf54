"""MCAP logs (valid, indexed, schema-conformant, round trip) and plots."""

from __future__ import annotations

import json

import jsonschema
import numpy as np
import pandas as pd
import pytest
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader
from typer.testing import CliRunner

import fleet
from fleet.cli import app
from fleet.io import read_mcap
from fleet.io.mcap_log import foxglove_schema
from tests.conftest import SCENARIOS

runner = CliRunner()
BASE = SCENARIOS / "thesis" / "basic_kinematic.yaml"
OVERRIDES = ["--set", "fleet.glider.count=3", "--set", "ocean.depth_m=300.0"]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    r = runner.invoke(app, ["run", str(BASE), "-n", "1500", "--seed", "4", "--out", str(out), "-q",
                            "--mcap", "--plots", "--log-trials", "0,1200", *OVERRIDES])  # fmt: skip
    assert r.exit_code == 0, r.output
    return out


def _messages(path):
    with open(path, "rb") as f:
        yield from make_reader(f).iter_messages(log_time_order=False)


def test_every_message_validates_against_its_schema(run_dir):
    """foxglove.* against Foxglove's published schemas; fleet.* against the ones the file carries."""
    validators = {}
    seen = set()
    for schema, channel, message in _messages(run_dir / "run.mcap"):
        if schema.name not in validators:
            carried = json.loads(schema.data)
            if schema.name.startswith("foxglove."):  # the file carries the published text
                assert carried == foxglove_schema(schema.name.removeprefix("foxglove."))
            validators[schema.name] = jsonschema.validators.validator_for(carried)(carried)
        validators[schema.name].validate(json.loads(message.data))
        if schema.name.startswith("foxglove."):
            seen.add(channel.topic)
    assert seen == {"/tf", "/scene", "/acoustics", "/log"}
    assert {"fleet.VehicleStates", "fleet.Events"} <= set(validators)


def test_mcap_is_indexed_and_in_log_time_order(run_dir):
    path = run_dir / "run.mcap"
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.chunk_indexes and summary.statistics
    times = [m.log_time for _, _, m in _messages(path)]
    assert times == sorted(times) and len(times) == summary.statistics.message_count
    # a second, independent pass: the sequential record reader ignores the index
    with open(path, "rb") as f:
        streamed = sum(type(r).__name__ == "Message" for r in StreamReader(f).records)
    assert streamed == len(times)


def test_round_trip_equals_the_recorded_trials(run_dir):
    back = read_mcap(run_dir / "run.mcap")
    traj = pd.read_parquet(run_dir / "log_trajectories.parquet")
    pd.testing.assert_frame_equal(back["trajectories"][traj.columns], traj, check_dtype=False)
    ev = pd.read_parquet(run_dir / "log_events.parquet")
    pd.testing.assert_frame_equal(back["events"][ev.columns], ev, check_dtype=False)
    assert set(back["tf"]["frame"]) == {*(f"t{t}/ship" for t in (0, 1200)), *(f"t{t}/v{v}" for t in (0, 1200) for v in range(3))}
    assert len(back["log"]) == len(ev)


def test_logged_trials_are_the_runs_trials(run_dir):
    landings = pd.read_parquet(run_dir / "landings.parquet").set_index(["trial", "vehicle"])
    traj = pd.read_parquet(run_dir / "log_trajectories.parquet")
    last = traj.groupby(["trial", "vehicle"]).last()
    np.testing.assert_array_equal(last["x_m"], landings.loc[last.index, "x_m"])
    np.testing.assert_array_equal(last["time_s"], landings.loc[last.index, "landing_time_s"])
    fixes = pd.read_parquet(run_dir / "log_events.parquet").query("kind == 'fix'")
    counted = fixes.groupby(["trial", "vehicle"]).size()
    np.testing.assert_array_equal(counted, landings.loc[counted.index, "fixes"])


def test_plots_written_and_replotted(run_dir):
    names = {"landings.png", "error_histogram.png", "trajectories.png", "channel_timeline.png"}
    assert {p.name for p in (run_dir / "plots").iterdir()} == names
    for p in (run_dir / "plots").iterdir():
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000
        p.unlink()
    r = runner.invoke(app, ["plot", str(run_dir)])
    assert r.exit_code == 0 and {p.name for p in (run_dir / "plots").iterdir()} == names


def test_plot_of_a_non_run_directory_is_a_one_line_error(tmp_path):
    r = runner.invoke(app, ["plot", str(tmp_path)])
    assert r.exit_code == 2 and r.stderr.count("\n") == 1 and "landings.parquet" in r.stderr


@pytest.mark.parametrize("bad", ["x", "5000", "-1", ""])
def test_bad_log_trials(tmp_path, bad):
    r = runner.invoke(app, ["run", str(BASE), "-n", "10", "--mcap", "--log-trials", bad, "--out", str(tmp_path)])
    assert r.exit_code == 2 and r.stderr.startswith("--log-trials: log_trials:")
    assert not (tmp_path / "summary.json").exists()


def test_api_recording_matches_step_by_step_engine():
    sc = fleet.load_scenario(BASE, overrides={"ocean.depth_m": 120.0})
    res = fleet.simulate(sc, trials=30, seed=2, log_trials=[7])
    assert set(res.log_trajectories["trial"]) == {7}
    final = res.log_trajectories.iloc[-1]
    assert final["depth_m"] == 120.0 and final["x_m"] == res.landings.loc[7, "x_m"]


def test_logging_does_not_change_results():
    """Logged blocks are stepped from Python with a sink; the draws and results are the same."""
    sc = fleet.load_scenario(BASE, overrides={"ocean.depth_m": 200.0, "fleet.glider.count": 2})
    plain = fleet.simulate(sc, trials=2100, seed=3, workers=2)
    logged = fleet.simulate(sc, trials=2100, seed=3, workers=2, log_trials=[5, 1500, 2099])
    pd.testing.assert_frame_equal(plain.landings, logged.landings, check_exact=True)
    assert set(logged.log_trajectories["trial"]) == {5, 1500, 2099}
