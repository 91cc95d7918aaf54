"""``fleet sweep``, ``fleet trade`` and ``fleet reproduce``: many runs, cell by cell."""

from __future__ import annotations

import time
from pathlib import Path

import typer

from fleet.cli import common as c
from fleet.cli.app import app
from fleet.scenario import InputError

SCHEDULER_HELP = "Dask scheduler: tcp://HOST:PORT, or local-dask for a local cluster (default: local processes)."


def _overrides(set_: list[str], trials: int | None, seed: int | None) -> list[str]:
    """``--trials`` and ``--seed`` as the file's own fields (what ``--set trials=N`` would do)."""
    return [*set_, *([f"trials={trials}"] if trials else []), *([f"seed={seed}"] if seed is not None else [])]


def _prepare(path: Path, kind: str, load, build, cell_of, set_: list[str], workers: int | None):
    """Shared start of ``fleet sweep`` and ``fleet trade``: resolve and load the file, build (validate) every cell
    before running any. Returns (path, spec, cells, scenario cells, workers)."""
    path = c.require_kind(path, kind)
    try:
        spec = load(path, overrides=set_)
        cells = build(spec, path)
    except InputError as err:
        c.fail(err)
    return path, spec, cells, [cell_of(x) for x in cells], c.workers_or_all(workers)


def _run_cells(name: str, out: Path, planned, workers: int, scheduler: str | None, quiet: bool, run,
               one_pool: bool = True):  # fmt: skip
    """Shared run of ``fleet sweep`` and ``fleet trade``: ``run(update)`` under the compile notice, Ctrl-C (the
    finished cells are kept), the memory guard, the output folder's guard and the progress line (the time left
    as the pool's schedule when the cells run on ``one_pool`` of local processes, fleet.io.terminal.Chunks)."""
    from fleet.io.terminal import progress
    from fleet.studies.sweep import chunk_size

    est, left = planned
    _notice_if_compiling(est, quiet)
    try:
        with c.interruptible(f"the finished cells are kept in {out / 'cells'}; run the same command to resume",
                             c.memory_limit(est.budget.bytes, c.pool_processes(workers, len(left), scheduler))), \
                c.output_dir(out):  # fmt: skip
            with progress(name, quiet, unit="cells", estimate_s=est.cells_total_s, workers=workers,
                          costs=_costs(est, left), chunk=chunk_size(len(left), workers, scheduler),
                          overhead_s=est.overhead_s, tail_s=est.tail_s,
                          schedule=one_pool and scheduler is None) as update:  # fmt: skip
                return run(update)
    except InputError as err:
        c.fail(err)


def _plan(cells, out: Path, workers: int, dry_run: bool, quiet: bool, yes: bool, what: str, post_s: float = 0.0):
    """Say how many cells there are and how many a rerun reuses; estimate the rest (time and memory), refused or
    asked about as a long run is. Returns (estimate, the pending cells) or None after a dry run."""
    from fleet.engine.budget_cells import estimate_cells
    from fleet.studies.sweep import pending_cells

    left = pending_cells(cells, out / "cells")
    todo = len(left)
    est = estimate_cells([x.scenario for x in left], workers, post_s=post_s if todo else 0.0)
    if dry_run:
        typer.echo(f"cells: {len(cells)}")
        if todo < len(cells):
            typer.echo(f"finished already: {len(cells) - todo} (in {out / 'cells'}); to run: {todo}")
        typer.echo(_estimate_line(est, workers))
        return None
    c.check_budget(est.budget, trials_hint="--trials", yes=yes, what=what)
    if not quiet and todo < len(cells):
        typer.echo(f"reusing {len(cells) - todo} of {len(cells)} finished cells in {out / 'cells'}; running {todo}")
    if not quiet and todo:
        typer.echo(_estimate_line(est, workers))
    return est, left


def _estimate_line(est, workers: int) -> str:
    comp = ""
    if est.uncached:
        comp = (f", compiling {est.uncached} kind(s) of scenario included ({c.seconds_text(est.compile_s)})")
    elif est.kinds:
        comp = f", kernels cached for all {est.kinds} kind(s) of scenario"
    return (f"estimated time: {c.seconds_text(est.seconds)} on {workers} worker(s){comp}; memory: about "
            f"{c.gib(est.budget.bytes)}")  # fmt: skip


def _costs(est, pending) -> dict[str, float]:
    """Each pending cell's estimated time by its key: the progress weighs the cells that finished, in whatever
    order they do (a long cell early in the list finishes after the short ones behind it)."""
    return {cell.key: s for cell, s in zip(pending, est.cell_s, strict=True)}


def _notice_if_compiling(est, quiet: bool) -> None:
    """The compile notice for a study: its cells compile in worker processes, so it is said before they start."""
    if est.uncached:
        from fleet.engine.cache import cache_dir
        from fleet.io.terminal import COMPILE_NOTICE

        typer.echo(COMPILE_NOTICE.format(where=cache_dir()) + f": {est.uncached} kind(s) of scenario, about "
                   f"{c.seconds_text(est.compile_s)}", err=True)  # fmt: skip


@app.command()
def sweep(
    sweep_file: Path = typer.Argument(..., help="Sweep YAML file or a shipped name (e.g. sweeps/thesis_fig_3_16)."),
    trials: int | None = c.trials_option("cell"),
    seed: int | None = c.seed_option(),
    set_: list[str] = typer.Option([], "--set", help="Override a sweep field: dotted.path=value (an axis: "
                                   "grid.PATH=[...], zip.PATH=[...]; a fixed override: set.PATH=value)."),  # fmt: skip
    out: Path | None = c.out_option(),
    workers: int | None = c.workers_option(),
    scheduler: str | None = typer.Option(None, "--scheduler", help=SCHEDULER_HELP),
    quiet: bool = c.quiet_option(),
    yes: bool = c.yes_option(),
    dry_run: bool = c.dry_run_option(),
) -> None:
    """Run every cell of a sweep (resumable: a rerun skips finished cells); write DIR/results.parquet."""
    from fleet.studies.sweep import build_cells, load_sweep, run_sweep

    sweep_file, sw, cells, _, workers = _prepare(sweep_file, "sweep", load_sweep, build_cells, lambda x: x,
                                                 _overrides(set_, trials, seed), workers)  # fmt: skip
    out = c.default_out(out, sw.name)
    planned = _plan(cells, out, workers, dry_run, quiet, yes, "sweep", post_s=0.5)
    if planned is None:
        return
    start = time.perf_counter()
    path = _run_cells(sw.name, out, planned, workers, scheduler, quiet,
                      lambda update: run_sweep(sw, sweep_file, out, workers=workers, scheduler=scheduler,
                                               progress=update))  # fmt: skip
    if not quiet:
        typer.echo(f"wrote {path} ({time.perf_counter() - start:.1f} s)")


@app.command()
def trade(
    trade_file: Path = typer.Argument(..., help="Trade YAML file (concepts x seas) or a shipped name, e.g. "
                                      "trade/table_2_1."),
    trials: int | None = c.trials_option("cell"),
    seed: int | None = c.seed_option(),
    set_: list[str] = c.set_option("trade"),
    out: Path | None = c.out_option(),
    workers: int | None = c.workers_option(),
    scheduler: str | None = typer.Option(None, "--scheduler", help=SCHEDULER_HELP),
    quiet: bool = c.quiet_option(),
    yes: bool = c.yes_option(),
    worlds: int | None = typer.Option(None, "--worlds", min=0, help="Plausible worlds of the file's uncertain: "
                                      "assumptions (default: its worlds; 0: none): robustness.parquet, .md."),  # fmt: skip
    dry_run: bool = c.dry_run_option(),
) -> None:
    """Compare deployment concepts on the same seas and seeds; write DIR/trade.parquet, report.md and figures
    (with --worlds, how robust the recommendation is: DIR/robustness.parquet, robustness.md; docs/robustness.md)."""
    from fleet.studies.trade import load_trade
    from fleet.studies.worlds import describe, robust_cells, run_robust_trade, world_count

    trade_file, tr, cells, plain, workers = _prepare(trade_file, "trade", load_trade,
                                                     lambda spec, path: robust_cells(spec, path, worlds),
                                                     lambda x: x.cell, _overrides(set_, trials, seed), workers)  # fmt: skip
    out = c.default_out(out, tr.name)
    if dry_run or not quiet:
        typer.echo(describe(tr, worlds))
    planned = _plan(plain, out, workers, dry_run, quiet, yes, "trade", post_s=TRADE_POST_S)
    if planned is None:
        return
    start = time.perf_counter()
    paths = _run_cells(tr.name, out, planned, workers, scheduler, quiet,
                       lambda update: run_robust_trade(tr, trade_file, out, worlds, workers=workers,
                                                       scheduler=scheduler, progress=update),
                       one_pool=world_count(tr, worlds, trade_file) == 0)  # fmt: skip
    if not quiet:
        extra = f", {paths['robustness']}, {paths['robustness_report']}" if "robustness" in paths else ""
        typer.echo(f"wrote {paths['table']}, {paths['report']}{extra} and {sum(k.startswith('fig') for k in paths)} "
                   f"figures ({time.perf_counter() - start:.1f} s)")  # fmt: skip


#: the trade's table, report and four figures after its cells (s of one core's process time, divided by the load's
#: share of a core in the estimate: 4.6 s measured for trade/table_2_1's 60 finished cells, run_trade timed with
#: time.process_time, matplotlib imported in it as in the command)
TRADE_POST_S = 4.6


@app.command()
def reproduce(
    trials: int = typer.Option(10_000, "--trials", "-n", min=2, help="Trials per cell of the study's grid."),
    seed: int = typer.Option(1, "--seed", min=0, help="Seed of the random streams."),
    gains: str = typer.Option("1", "--gains", help="Comma-separated gains K (1/rad); K = 1, the published "
                              "tables', is always run."),  # fmt: skip
    out: Path | None = typer.Option(None, "--out", "-o", help="Output directory (default: fleet-out/reproduce)."),
    workers: int | None = c.workers_option(),
    quiet: bool = c.quiet_option(),
    yes: bool = c.yes_option(),
    dry_run: bool = c.dry_run_option(),
) -> None:
    """Reproduce the reference study's tables 3.5 and 3.6 (both kinematic models); write thesis_tables.csv and
    report.md."""
    from fleet.studies import reproduce as rep

    try:
        gain_list = [float(g) for g in gains.split(",") if g.strip()]
        if not gain_list or any(g < 0 for g in gain_list):
            raise ValueError
    except ValueError:
        c.fail(InputError("--gains", None, "gains", f"expected comma-separated non-negative numbers, got {gains!r}"))
    if 1.0 not in gain_list:
        gain_list = [1.0] + gain_list  # the published tables are K = 1
    workers = c.workers_or_all(workers)
    from fleet.engine.budget_cells import estimate_cells

    out = c.default_out(out, "reproduce")
    from fleet.studies.sweep import pending_cells

    cells = [cell for _, cell in rep.table_cells(trials, gain_list, seed)]
    left = pending_cells(cells, out / "cells")
    est = estimate_cells([x.scenario for x in left], workers)
    if dry_run:
        typer.echo(f"cells: {len(cells)} x {trials:,} trials")
        if len(left) < len(cells):
            typer.echo(f"finished already: {len(cells) - len(left)} (in {out / 'cells'}); to run: {len(left)}")
        typer.echo(_estimate_line(est, workers))
        return
    c.check_budget(est.budget, yes=yes, what="grid")
    from fleet.io.terminal import progress

    with c.interruptible(f"the finished cells are kept in {out / 'cells'}; run the same command to resume",
                         c.memory_limit(est.budget.bytes, c.pool_processes(workers, len(left), None))), \
            c.output_dir(out):  # fmt: skip
        with progress("thesis grid", quiet, unit="cells", estimate_s=est.cells_total_s, workers=1,
                      costs=_costs(est, left), compile_s=est.compile_s, overhead_s=est.overhead_s - est.compile_s,
                      tail_s=est.tail_s, schedule=False) as update:  # fmt: skip
            rows = rep.reproduce(trials=trials, gains=gain_list, seed=seed, workers=workers, progress=update,
                                 cell_dir=out / "cells")
        rep.write_csv(rows, out / "thesis_tables.csv")
        (out / "report.md").write_text(rep.report(rows, trials, seed))
    if not quiet:
        basic = [r for r in rows if r["model"] == "basic" and r["K"] == 1.0]
        inside = sum(bool(r["published_in_band"]) for r in basic)
        typer.echo(f"basic K=1: {inside} of {len(basic)} published cells inside our 100-trial band")
        typer.echo(f"wrote {out / 'thesis_tables.csv'} and {out / 'report.md'}")
