"""Meta-tests: every scenario in scenarios/ loads and runs; thesis files match the study."""

from __future__ import annotations

import pytest

import fleet
from fleet.reproduce import thesis_scenario
from tests.conftest import SCENARIOS

ALL = sorted(p for p in SCENARIOS.rglob("*.yaml") if "sweeps" not in p.parts)
SWEEPS = sorted((SCENARIOS / "sweeps").glob("*.yaml"))


def test_there_are_scenarios():
    assert len(ALL) >= 3


@pytest.mark.parametrize("path", ALL, ids=[str(p.relative_to(SCENARIOS)) for p in ALL])
def test_scenario_loads_and_runs(path):
    sc = fleet.load_scenario(path)
    res = fleet.simulate(sc, trials=3, workers=1)
    assert res.summary["landed"] == 3 * sc.vehicles_per_trial


@pytest.mark.parametrize("model", ["basic", "extended"])
def test_thesis_files_match_the_study_setting(model):
    sc = fleet.load_scenario(SCENARIOS / "thesis" / f"{model}_kinematic.yaml")
    ref = thesis_scenario(
        model, 1.0, sc.navigation.bearing_sigma_deg, sc.ocean.current.sigma_m_per_sqrt_s, sc.trials, sc.seed
    )
    assert sc.model_dump(exclude={"name", "description"}) == ref.model_dump(exclude={"name", "description"})


def test_default_scenario_is_valid():
    sc = fleet.load_scenario(fleet.default_scenario_path())
    assert sc.vehicles_per_trial == 1


@pytest.mark.parametrize("path", SWEEPS, ids=[p.name for p in SWEEPS])
def test_sweep_file_builds_every_cell(path):
    from fleet.sweep import build_cells, load_sweep

    sw = load_sweep(path)
    cells = build_cells(sw, path)
    assert len(cells) == len(sw.cells()) >= 400
    assert len({c.key for c in cells}) == len(cells)
