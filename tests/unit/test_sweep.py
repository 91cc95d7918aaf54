"""Sweeps: expansion, validation, determinism across backends, and resume after kill -9."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from fleet.cli import app
from fleet.studies.sweep import build_cells, load_sweep, run_sweep
from tests.conftest import SCENARIOS

BASE = SCENARIOS / "thesis" / "basic_kinematic.yaml"


def _sweep_file(tmp_path: Path, trials: int, gains: str, sigmas: str, extra: str = "") -> Path:
    p = tmp_path / "sweep.yaml"
    p.write_text(
        f"schema_version: 2\nname: t\nbase: {os.path.relpath(BASE, tmp_path)}\n"
        f"trials: {trials}\nseed: 4\nset: {{ocean.depth_m: 1000.0}}\n"
        f"grid:\n  fleet.glider.control.gain: {gains}\n  ocean.current.sigma_m_per_sqrt_s: {sigmas}\n{extra}"
    )
    return p


def test_grid_zip_and_ranges(tmp_path):
    p = _sweep_file(
        tmp_path, 10, "[1, 2]", "{linspace: [0.0, 0.2, 3]}",
        "zip:\n  navigation.bearing_sigma_deg: [0.1, 0.2]\n  time.dt_s: {logspace: [0, -1, 2]}\n",
    )  # fmt: skip
    sw = load_sweep(p)
    cells = sw.cells()
    assert len(cells) == 2 * 3 * 2
    assert cells[0] == {
        "fleet.glider.control.gain": 1, "ocean.current.sigma_m_per_sqrt_s": 0.0,
        "navigation.bearing_sigma_deg": 0.1, "time.dt_s": 1.0,
    }  # fmt: skip
    assert cells[-1]["time.dt_s"] == pytest.approx(0.1)
    built = build_cells(sw, p)
    assert built[3].scenario.ocean.depth_m == 1000.0 and built[3].scenario.trials == 10


@pytest.mark.parametrize(
    "edit, words",
    [
        ("trials: 10", "trials: many"),
        ("grid:\n", "grid:\n  fleet.glider.colour: [1]\n"),
        ("  ocean.current.sigma_m_per_sqrt_s: [0.1]", "  ocean.current.sigma_m_per_sqrt_s: [-0.1]"),
    ],
)
def test_bad_sweep_is_one_line_error(tmp_path, edit, words):
    p = _sweep_file(tmp_path, 10, "[1]", "[0.1]")
    p.write_text(p.read_text().replace(edit, words))
    r = CliRunner().invoke(app, ["sweep", str(p), "--out", str(tmp_path / "o"), "-q"])
    assert r.exit_code == 2, r.output
    assert r.stderr.count("\n") == 1 and r.stderr.startswith(str(p)), r.stderr


def test_set_overrides_sweep_fields(tmp_path):
    p = _sweep_file(tmp_path, 10, "[1]", "[0.1]")
    r = CliRunner().invoke(app, ["sweep", str(p), "--out", str(tmp_path / "o"), "-q", "--set", "trials=20"])
    assert r.exit_code == 0, r.output
    assert pd.read_parquet(tmp_path / "o" / "results.parquet")["trials"].tolist() == [20]


def test_same_results_on_1_and_2_workers_and_dask(tmp_path):
    p = _sweep_file(tmp_path, 50, "[1, 4]", "[0.05, 0.1, 0.2]")
    sw = load_sweep(p)
    counts, calls = [], []
    one = pd.read_parquet(run_sweep(sw, p, tmp_path / "w1", workers=1,
                                    progress=lambda done, total: counts.append((done, total))))  # fmt: skip
    two = pd.read_parquet(run_sweep(sw, p, tmp_path / "w2", workers=2,
                                    progress=lambda done, total, keys: calls.append((done, total, keys))))  # fmt: skip
    pd.testing.assert_frame_equal(one, two, check_exact=True)
    # a callback of (done, total) is given those; one of three also the keys of the cells each report finished
    # (6 cells on 2 workers: chunks of 1), every cell's once, whatever order they finish in
    assert counts == [(k, 6) for k in range(7)]
    assert [(d, t) for d, t, _ in calls] == [(k, 6) for k in range(7)] and calls[0][2] == ()
    keys = [k for _, _, ks in calls for k in ks]
    assert all(len(ks) == 1 for _, _, ks in calls[1:])
    assert sorted(keys) == sorted(c.key for c in build_cells(sw, p))
    assert one["sigma_x_m"].nunique() == len(one)  # cells really differ
    pytest.importorskip("dask.distributed")
    dask = pd.read_parquet(run_sweep(sw, p, tmp_path / "dask", workers=2, scheduler="local-dask"))
    pd.testing.assert_frame_equal(one, dask, check_exact=True)


def test_changing_the_sweep_recomputes_only_changed_cells(tmp_path):
    p = _sweep_file(tmp_path, 20, "[1, 2]", "[0.1]")
    out = tmp_path / "o"
    run_sweep(load_sweep(p), p, out)
    before = {f.name: f.stat().st_mtime_ns for f in (out / "cells").iterdir()}
    p.write_text(p.read_text().replace("[1, 2]", "[1, 2, 3]"))
    table = pd.read_parquet(run_sweep(load_sweep(p), p, out))
    after = {f.name: f.stat().st_mtime_ns for f in (out / "cells").iterdir()}
    assert len(after) == 3 and all(after[k] == v for k, v in before.items())
    assert table["fleet.glider.control.gain"].tolist() == [1, 2, 3]


def test_resume_after_kill_9_equals_uninterrupted_run(tmp_path):
    p = _sweep_file(tmp_path, 1000, "[0.5, 1, 2, 4, 8]", "{linspace: [0.02, 0.24, 12]}")
    killed, clean = tmp_path / "killed", tmp_path / "clean"
    cmd = [sys.executable, "-m", "fleet", "sweep", str(p), "--workers", "1", "-q", "--out"]
    proc = subprocess.Popen(cmd + [str(killed)], start_new_session=True)
    cells = killed / "cells"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if cells.exists() and len(list(cells.glob("*.json"))) >= 5:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    finished = {f.name: (f.stat().st_mtime_ns, f.read_bytes()) for f in cells.glob("*.json")}
    assert 5 <= len(finished) < 60, len(finished)
    assert not (killed / "results.parquet").exists()
    subprocess.run(cmd + [str(killed)], check=True)
    for name, (mtime, data) in finished.items():  # no finished cell was recomputed
        f = cells / name
        assert f.stat().st_mtime_ns == mtime and f.read_bytes() == data
    subprocess.run(cmd + [str(clean)], check=True)
    pd.testing.assert_frame_equal(
        pd.read_parquet(killed / "results.parquet"), pd.read_parquet(clean / "results.parquet"), check_exact=True
    )


def test_dotted_set_into_the_grid_sets_an_axis(tmp_path):
    p = _sweep_file(tmp_path, 10, "[1]", "[0.1]")
    sw = load_sweep(p, overrides=["grid.fleet.glider.control.gain=[1, 2, 4]", "zip.time.dt_s=[1.0]"])
    assert [c["fleet.glider.control.gain"] for c in sw.cells()] == [1, 2, 4]
    assert all(c["time.dt_s"] == 1.0 for c in sw.cells())
    r = CliRunner().invoke(app, ["validate", str(p), "--set", "grid.fleet.glider.control.gain=3"])
    assert r.exit_code == 2 and r.stderr.count("\n") == 1, r.stderr
    assert "grid.fleet.glider.control.gain: expected a list of values" in r.stderr and "union" not in r.stderr


def test_dry_run_counts_cells_and_runs_nothing_and_resume_says_what_it_reused(tmp_path):
    p = _sweep_file(tmp_path, 10, "[1, 2]", "[0.1, 0.2]")
    out = tmp_path / "o"
    r = CliRunner().invoke(app, ["sweep", str(p), "--out", str(out), "--dry-run", "-w", "1"])
    assert r.exit_code == 0, r.output
    assert "cells: 4" in r.output.splitlines() and "estimated time:" in r.output
    assert not out.exists()
    assert CliRunner().invoke(app, ["sweep", str(p), "--out", str(out), "-q", "-w", "1"]).exit_code == 0
    edited = tmp_path / "edited.yaml"
    edited.write_text(p.read_text().replace("[0.1, 0.2]", "[0.1, 0.2, 0.3]"))
    r = CliRunner().invoke(app, ["sweep", str(edited), "--out", str(out), "-w", "1"])
    assert r.exit_code == 0 and "reusing 4 of 6 finished cells" in r.output, r.output
