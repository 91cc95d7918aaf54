"""The Python API behind every front end."""

from __future__ import annotations

from collections.abc import Callable
from importlib.resources import files
from pathlib import Path

from fleet import engine
from fleet.results import Results
from fleet.scenario import Scenario


def default_scenario_path() -> Path:
    """The built-in default scenario (the thesis basic model, sigma_w 0.1, sigma_alpha 0.4)."""
    return Path(str(files("fleet") / "data" / "default.yaml"))


def simulate(
    scenario: Scenario,
    trials: int | None = None,
    seed: int | None = None,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    log_trials: list[int] | None = None,
) -> Results:
    """Run a scenario's Monte Carlo trials; return :class:`Results`.

    ``trials`` and ``seed`` default to the scenario's. ``workers`` threads share
    the fixed blocks of trials; the result is bit-identical for any value.
    ``log_trials`` lists trials to record step by step (``Results.log_trajectories``
    and ``Results.log_events``, for MCAP logs and plots); they are the same trials,
    bit for bit, as in the run.
    """
    seed = scenario.seed if seed is None else int(seed)
    recorder = None
    if log_trials:
        from fleet.io.record import Recorder

        layout = engine.build_params(scenario)
        recorder = Recorder(layout.group_names, layout.group_index, layout.target_m, layout.kernel.channel is None)
    params, state = engine.run(
        scenario, trials=trials, seed=seed, workers=workers, progress=progress,
        sink=recorder, log_trials=log_trials,
    )  # fmt: skip
    res = Results(scenario=scenario, params=params, state=state, seed=seed)
    if recorder is not None:
        res.log_trajectories, res.log_events = recorder.frames()
    return res
