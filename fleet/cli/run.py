"""``fleet run`` and ``fleet evaluate``: one scenario's Monte Carlo trials, with its laws or a policy."""

from __future__ import annotations

import time
from pathlib import Path

import typer

from fleet.cli import common as c
from fleet.cli.app import app
from fleet.scenario import InputError


def _budget(sc, trials: int, workers: int, logged: int, yes: bool, plots: bool = False, mcap: bool = False):
    """The run's estimate, refused or asked about where it must be (:func:`fleet.cli.common.check_budget`)."""
    from fleet.engine.budget import estimate

    args = dict(trials=trials, workers=workers, logged=logged, plots=plots, mcap=mcap)
    c.check_budget(estimate(sc, cached=True, check_cache=False, **args), yes=yes, warn=False)  # at once
    return c.check_budget(estimate(sc, **args), yes=yes)  # with compiling, if the kernel is not cached


def _dry_run(budget, workers: int) -> None:
    typer.echo(f"trials: {budget.trials:,} x {budget.vehicles:,} vehicles ({budget.work.steps:,.0f} steps each)")
    typer.echo(plan_line(budget, workers))


def plan_line(budget, workers: int) -> str:
    """``estimated time: ... ; memory: ...`` of a run's budget, compiling said when it is included."""
    comp = (f", compiling {c.seconds_text(budget.compile_s)} included" if budget.compile_s else
            (", kernel cached" if budget.cached else ""))  # fmt: skip
    return (f"estimated time: {c.seconds_text(budget.seconds)} on {workers} worker(s){comp}; "
            f"memory: about {c.gib(budget.bytes)}")  # fmt: skip


@app.command()
def run(
    scenario: Path | None = typer.Argument(
        None, help="Scenario YAML file or a shipped name (fleet scenarios); default: the built-in default scenario."
    ),
    trials: int | None = c.trials_option(),
    seed: int | None = c.seed_option(),
    set_: list[str] = c.set_option(),
    out: Path | None = c.out_option(),
    workers: int | None = c.workers_option(),
    quiet: bool = c.quiet_option(),
    yes: bool = c.yes_option(),
    dry_run: bool = c.dry_run_option(),
    mcap: bool = typer.Option(False, "--mcap", help="Write DIR/run.mcap of the logged trials (Foxglove)."),
    log_trials: str | None = typer.Option(
        None, "--log-trials", help="Trials to log, e.g. 0,3,7 (default: 0; with --plots: the first 5)."
    ),
    plots: bool = typer.Option(False, "--plots", help="Write PNG plots to DIR/plots/ (logs the first 5 trials)."),
) -> None:
    """Run a scenario's Monte Carlo trials; write summary.json, landings.parquet and scenario.json."""
    from fleet.api import simulate

    path = c.require_kind(scenario, "scenario")
    try:
        sc = c.load(path, set_)
        if not dry_run:  # a compile helper's imports beside this setup, if it may help (fleet.engine.precompile)
            from fleet.engine.precompile import prepare

            prepare(sc)
        n = trials or sc.trials
        logged = _log_list(log_trials, n, mcap, plots)
    except InputError as err:
        c.fail(err)
    external = [name for name, g in sc.fleet.items() if g.control.law == "external"]
    if external:
        c.fail(InputError(str(path or "default"), None, f"fleet.{external[0]}.control.law",
                          "'external' needs a controller: drive it with fleet.engine.step(..., commands=...) "
                          "or the multi-agent environment, not fleet run"))  # fmt: skip
    workers = c.workers_or_all(workers)
    budget = _budget(sc, n, workers, len(logged or ()), yes or dry_run, plots, mcap)
    if dry_run:
        _dry_run(budget, workers)
        return
    out = c.default_out(out, sc.name)
    start = time.perf_counter()
    _import_writers_meanwhile()
    from fleet.io.terminal import print_summary, progress

    with c.interruptible(f"nothing written to {out} (the run had not finished)", _limit(budget)), c.output_dir(out):
        with progress(sc.name, quiet, estimate_s=budget.blocks_s, workers=workers, compile_s=budget.compile_s,
                      tail_s=budget.tail_s) as update:  # fmt: skip
            if update is not None:
                update(0, n)
            res = simulate(sc, trials=trials, seed=seed, workers=workers, progress=update, log_trials=logged)
        elapsed = time.perf_counter() - start
        paths = res.write(out)
        if mcap:
            from fleet.io.mcap_log import write_mcap

            paths["mcap"] = Path(out) / "run.mcap"
            write_mcap(paths["mcap"], sc, res.log_trajectories, res.log_events)
        if plots:
            from fleet.io.plots import plot_run

            paths["plots"] = plot_run(out, scenario=sc)
    if not quiet:
        print_summary(res.summary, elapsed, paths, sc)


def _limit(budget) -> int:
    """What the memory guard allows (:func:`fleet.cli.common.memory_limit`)."""
    return c.memory_limit(budget.bytes)


@app.command()
def evaluate(
    policy: str = typer.Argument(..., help="A built-in policy (none, proportional_angle, filtered, pursuit, kalman) "
                                 "or module:callable, a factory (spec, trials) -> policy."),
    scenario: Path | None = typer.Argument(None, help="Scenario YAML file or a shipped name (default: the built-in "
                                           "default)."),
    trials: int | None = c.trials_option(),
    seed: int | None = c.seed_option(),
    set_: list[str] = c.set_option(),
    groups: str | None = typer.Option(None, "--groups", help="Groups the policy drives, comma-separated "
                                      "(default: every group that can steer)."),
    out: Path | None = c.out_option(),
    workers: int | None = c.workers_option(),
    quiet: bool = c.quiet_option(),
    yes: bool = c.yes_option(),
    dry_run: bool = c.dry_run_option(),
) -> None:
    """Run a scenario with a policy driving its vehicles; write summary.json and landings.parquet as fleet run."""
    from fleet.api import evaluate as run_policy
    from fleet.guidance.policies import resolve_policy

    path = c.require_kind(scenario, "scenario")
    try:
        sc = c.load(path, set_)
        if not dry_run:
            from fleet.engine.precompile import prepare

            prepare(sc)
    except InputError as err:
        c.fail(err)
    try:
        resolve_policy(policy)
    except ValueError as err:
        c.fail(InputError("POLICY", None, "policy", str(err)))
    chosen = [g.strip() for g in groups.split(",") if g.strip()] if groups else None
    try:
        from fleet.env.core import controlled

        driven = controlled(sc, chosen)
    except InputError as err:  # the scenario with its groups handed to the policy: the user's file is the source
        c.fail(InputError(str(path or "default"), None, err.field, err.message))
    except ValueError as err:
        c.fail(InputError("--groups", None, "groups", str(err).removeprefix("controlled_groups: ")))
    n = trials or sc.trials
    workers = c.workers_or_all(workers)
    budget = _budget(_as_policy(driven, policy), n, workers, 0, yes or dry_run)
    if dry_run:
        _dry_run(budget, workers)
        return
    out = c.default_out(out, f"{sc.name}-{policy}")
    start = time.perf_counter()
    from fleet.io.terminal import print_summary, progress

    with c.interruptible(f"nothing written to {out} (the run had not finished)", _limit(budget)), c.output_dir(out):
        try:
            with progress(f"{sc.name} ({policy})", quiet, estimate_s=budget.blocks_s, workers=workers,
                          compile_s=budget.compile_s, tail_s=budget.tail_s) as update:
                if update is not None:
                    update(0, n)
                res = run_policy(policy, sc, chosen, trials=trials, seed=seed, workers=workers, progress=update)
        except ValueError as err:  # a bad group name, or a policy's bad output
            c.fail(InputError(str(path or "default"), None, "policy", str(err)))
        elapsed = time.perf_counter() - start
        paths = res.write(out)
    if not quiet:
        print_summary(res.summary, elapsed, paths, sc)


def _as_policy(driven, policy: str):
    """The driven scenario as the estimate should price it: its external groups stepped from Python like a
    built-in policy law (a user's module:callable is priced as kalman)."""
    law = policy if policy in ("pursuit", "kalman", "none", "proportional_angle", "filtered") else "kalman"
    if law in ("none", "proportional_angle", "filtered"):
        law = "pursuit"  # a policy object stepped from Python whatever it computes
    fleet = {name: g.model_copy(update={"control": g.control.model_copy(update={"law": law})})
             if g.control.law == "external" else g for name, g in driven.fleet.items()}  # fmt: skip
    return driven.model_copy(update={"fleet": fleet})


def _import_writers_meanwhile() -> None:
    """Import pandas and pyarrow (the results' writers) in a thread while the kernel runs (it releases the GIL)."""
    import threading

    def load() -> None:
        try:
            import pandas  # noqa: F401
            import pyarrow.parquet  # noqa: F401
        except ImportError:  # reported, if it matters, where they are used
            pass

    threading.Thread(target=load, name="fleet-import", daemon=True).start()


def _log_list(text: str | None, trials: int, mcap: bool, plots: bool) -> list[int] | None:
    """Parse --log-trials; None when nothing is to be logged."""
    if text is None:
        if not (mcap or plots):
            return None
        return list(range(min(trials, 5 if plots else 1)))
    try:
        out = sorted({int(p) for p in text.split(",") if p.strip()})
    except ValueError:
        out = []
    if not out or out[0] < 0 or out[-1] >= trials:
        raise InputError("--log-trials", None, "log_trials", f"expected trial numbers in 0..{trials - 1}, got {text!r}")
    return out
