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
    policy=None,
) -> Results:
    """Run a scenario's Monte Carlo trials; return :class:`Results`.

    ``trials`` and ``seed`` default to the scenario's. ``workers`` threads share
    the fixed blocks of trials; the result is bit-identical for any value.
    ``log_trials`` lists trials to record step by step (``Results.log_trajectories``
    and ``Results.log_events``, for MCAP logs and plots); they are the same trials,
    bit for bit, as in the run. ``policy`` (a factory ``(spec, trials) ->
    policy``, :mod:`fleet.guidance.policies`) drives the groups whose law is
    ``external``.
    """
    seed = scenario.seed if seed is None else int(seed)
    recorder = None
    if log_trials:
        from fleet.io.record import Recorder

        layout = engine.build_params(scenario)
        recorder = Recorder(layout.group_names, layout.group_index, layout.target_m, layout.kernel.channel is None)
    params, state = engine.run(
        scenario, trials=trials, seed=seed, workers=workers, progress=progress,
        sink=recorder, log_trials=log_trials, policy=policy,
    )  # fmt: skip
    res = Results(scenario=scenario, params=params, state=state, seed=seed)
    if recorder is not None:
        res.log_trajectories, res.log_events = recorder.frames()
    return res


def evaluate(policy: str, scenario: Scenario, controlled_groups: list[str] | None = None, trials: int | None = None,
             seed: int | None = None, workers: int | None = None,
             progress: Callable[[int, int], None] | None = None) -> Results:  # fmt: skip
    """Run ``scenario`` with ``policy`` (a built-in name or ``module:callable``) driving its steerable groups.

    The same :class:`Results` as :func:`simulate` (its summary names the policy);
    the controlled groups (default: every group that can steer) get the law
    ``external`` and the policy's commands, the others keep their own laws.
    """
    from fleet.env.core import controlled
    from fleet.guidance.policies import resolve_policy

    factory = resolve_policy(policy)
    sc = controlled(scenario, controlled_groups)
    res = simulate(sc, trials=trials, seed=seed, workers=workers, progress=progress, policy=factory)
    res.summary["policy"] = policy
    return res
