"""Shipped scenarios: listed by `fleet scenarios`, run by name from anywhere, installed with the package."""

from __future__ import annotations

import subprocess
import sys
import zipfile

from typer.testing import CliRunner

from fleet.api import resolve_scenario_path, shipped_scenarios, shipped_scenarios_dir
from fleet.cli import app
from tests.conftest import ROOT, SCENARIOS


def test_fleet_scenarios_lists_every_shipped_file_with_its_kind():
    rows = {name: kind for name, kind, _ in shipped_scenarios()}
    files = {p.relative_to(SCENARIOS).with_suffix("").as_posix() for p in SCENARIOS.rglob("*.yaml")}
    assert set(rows) == files
    assert rows["thesis/basic_kinematic"] == "scenario" and rows["seas/study"] == "fragment"
    assert rows["concepts/site"] == "fragment" and rows["trade/table_2_1"] == "trade"
    assert rows["sweeps/thesis_fig_3_16"] == "sweep"
    r = CliRunner().invoke(app, ["scenarios"])
    assert r.exit_code == 0 and "thesis/basic_kinematic" in r.output and "Basic kinematic" in r.output


def test_a_shipped_scenario_runs_by_name_from_any_folder(tmp_path):
    assert resolve_scenario_path("thesis/basic_kinematic") == shipped_scenarios_dir() / "thesis/basic_kinematic.yaml"
    assert resolve_scenario_path("thesis/basic_kinematic.yaml").is_file()
    r = subprocess.run([sys.executable, "-m", "fleet", "run", "thesis/basic_kinematic", "--trials", "3", "-q",
                        "--out", str(tmp_path / "o")], cwd=tmp_path, capture_output=True, text=True)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "o" / "summary.json").is_file()
    local = tmp_path / "thesis" / "basic_kinematic.yaml"  # a user's own file of that name wins
    local.parent.mkdir()
    local.write_text("not: a scenario\n")
    r = subprocess.run([sys.executable, "-m", "fleet", "validate", "thesis/basic_kinematic.yaml"], cwd=tmp_path,
                       capture_output=True, text=True)  # fmt: skip
    assert r.returncode == 2 and r.stderr.startswith("thesis/basic_kinematic.yaml"), r.stderr


def test_the_wheel_installs_the_scenarios_and_every_package(tmp_path):
    """pip install . carries scenarios/ as fleet.scenarios, and the explicit package list misses no package."""
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path), str(ROOT)],
                       capture_output=True, text=True)  # fmt: skip
    assert r.returncode == 0, r.stderr[-2000:]
    (wheel,) = tmp_path.glob("fleet-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for p in SCENARIOS.rglob("*.yaml"):
        assert f"fleet/scenarios/{p.relative_to(SCENARIOS).as_posix()}" in names
    for init in (ROOT / "fleet").rglob("__init__.py"):  # every package of the source tree is in the wheel
        assert init.relative_to(ROOT).as_posix() in names, init
    assert "fleet/data/default.yaml" in names and "fleet/io/schemas/foxglove.Log.json" in names
