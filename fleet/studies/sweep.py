"""Sweeps: grids of runs, deterministic and resumable, on a local pool or Dask.

Each cell is a scenario (the base plus the cell's overrides) run for the
sweep's trials. Its random streams are keyed by (sweep seed, block,
subsystem) as any run's, not by the cell: every cell draws the same numbers
for the same noise source, so neighbouring cells share common random numbers
and differences between cells are the differences their parameters make
(docs/decisions/0002). A cell's id is a digest of everything that determines
its result: the validated scenario's content (each file it names by its
bytes, not its path), trials, seed, and the package's source digest. A
finished cell is written atomically to ``DIR/cells/<id>.json``; a rerun skips
cells whose file exists, so a sweep killed at any point resumes, editing the
sweep file recomputes only the cells it changes, and a new version of fleet
recomputes them all.

Backends share one code path, the ``concurrent.futures.Executor`` interface:
a local ``ProcessPoolExecutor`` by default, or Dask distributed's
``client.get_executor()`` (``--scheduler tcp://HOST:PORT`` or ``local-dask``).
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fleet.engine.cache import source_digest
from fleet.scenario import Scenario, SchemaMigrationWarning, scenario_content, validate_data
from fleet.scenario.compose import named_file, read_composed
from fleet.scenario.migrate import migrate_path
from fleet.scenario.sweep_schema import Sweep
from fleet.scenario.yamlio import InputError, apply_overrides, read_yaml

#: Bump when a change alters results in a way the source digest cannot see (it sees every module).
RESULTS_CONTRACT = 3


@dataclass(frozen=True)
class Cell:
    index: int
    values: dict[str, Any]
    scenario: Scenario
    key: str  # the cell's id: a digest of its content (see the module docstring)


def load_sweep(path: str | Path, overrides: list[str] | dict[str, Any] | None = None) -> Sweep:
    """Read, override and validate a sweep file (``--set trials=20`` etc.); version 1 is migrated."""
    source = str(path)
    data, lines = read_yaml(path)
    data = migrate_sweep(data, source)
    data, touched = apply_overrides(data, overrides, source, flat=SECTIONS)  # grid.PATH=[...]: the axis PATH
    try:
        return validate_data(Sweep, data, source, lines, touched)
    except InputError as err:
        parts = err.field.split(".")
        if parts[0] in ("grid", "zip") and len(parts) > 1 and "more error" in err.message:  # a bad axis
            raise InputError(err.source, err.line, err.field, "expected a list of values, {linspace: [start, stop, "
                             "num]} or {logspace: [start, stop, num]}" + (" (from --set)" if "(from --set)" in
                                                                         err.message else "")) from None  # fmt: skip
        raise


def pending_cells(cells: list[Cell], cell_dir: Path) -> list[Cell]:
    """The ``cells`` with no finished file in ``cell_dir`` yet (a rerun reuses the others)."""
    return [c for c in cells if not (cell_dir / f"{c.key}.json").exists()]


def estimate_seconds(cells: list[Cell], workers: int, probe_trials: int = 10) -> float:
    """Wall time the cells would take on ``workers`` processes. Cells that run the same code (:func:`code_path`)
    are timed together: their largest cell run at 1 and at ``probe_trials`` trials (after a warm-up for
    compiling) gives a cost per cell and one per vehicle-step, scaled by each cell's trials x vehicles x steps.
    An estimate."""
    if not cells:
        return 0.0
    groups: dict[tuple, list[Cell]] = {}
    for c in cells:
        groups.setdefault(code_path(c.scenario), []).append(c)
    total = 0.0
    for members in groups.values():
        probe = max(members, key=lambda c: c.scenario.vehicles_per_trial * c.scenario.max_steps)
        fixed, per = _probe(probe.scenario, probe_trials)
        total += sum(fixed + per * c.scenario.trials * c.scenario.vehicles_per_trial * c.scenario.max_steps
                     for c in members)  # fmt: skip
    return total / max(1, min(workers, len(cells)))


def code_path(sc: Scenario) -> tuple:
    """What sets a run's cost per vehicle-step besides its size: each group's model, law and body, the fix
    timing, tracking, the release, bodies per target and contacts (a policy stepped from Python costs far more
    than a compiled law)."""
    groups = tuple(sorted((g.model, g.control.law, g.body.kind) for g in sc.fleet.values()))
    d = sc.deployment
    return groups, sc.navigation.timing, d.tracking, d.release, d.per_target, sc.collisions.enabled


def _probe(sc: Scenario, trials: int) -> tuple[float, float]:
    """(seconds per cell, seconds per vehicle-step) of ``sc``, from runs of 1 and ``trials`` trials."""
    import time

    n = max(2, trials)
    data = sc.model_dump(mode="json")

    def timed(k: int) -> float:
        start = time.perf_counter()
        _run_chunk([("probe", {**data, "trials": k}, 0)])
        return time.perf_counter() - start

    timed(1)  # compile (or load the cache) outside the timing
    one, many = timed(1), timed(n)
    steps = sc.vehicles_per_trial * sc.max_steps
    per = max(many - one, 0.0) / ((n - 1) * steps)
    return max(one - per * steps, 0.0), per


#: Sweep sections whose keys are dotted scenario paths (``--set grid.PATH=[...]`` sets the axis PATH).
SECTIONS = ("grid", "zip", "set")


def migrate_sweep(data: Any, source: str) -> Any:
    """A version-1 sweep's field paths in version-2 names, with a warning naming them."""
    import warnings

    if not isinstance(data, dict) or data.get("schema_version") != 1:
        return data
    out, moved = {**data, "schema_version": 2}, []
    for part in SECTIONS:
        if isinstance(data.get(part), dict):
            out[part] = {migrate_path(k): v for k, v in data[part].items()}
            moved += [f"{k} -> {migrate_path(k)}" for k in data[part] if migrate_path(k) != k]
    warnings.warn(f"{source}: sweep schema_version 1 read as 2 (rename: {', '.join(moved) or 'no paths'}; "
                  "then set schema_version: 2)", SchemaMigrationWarning, stacklevel=3)  # fmt: skip
    return out


def cell_key(scenario: Scenario, trials: int, seed: int) -> str:
    """A cell's id: the digest of its scenario's content, trials, seed and the package's source."""
    blob = json.dumps({"scenario": scenario_content(scenario), "trials": trials, "seed": seed,
                       "source": source_digest(), "contract": RESULTS_CONTRACT}, sort_keys=True)  # fmt: skip
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


def build_cells(sweep: Sweep, sweep_path: str | Path) -> list[Cell]:
    """Every cell's validated scenario. Errors name the sweep file and the cell.

    The base scenario may have its own ``base`` chain (:func:`read_composed`).
    An error in a field the sweep does not set also names the file of the
    chain that defined it, and its line: ``(defined at FILE:LINE)``.
    """
    base_path = named_file(Path(sweep_path).parent, sweep.base, str(sweep_path), None, "base")
    composed = read_composed(base_path)
    base_data, fixed = apply_overrides(composed.data, dict(sweep.set), str(base_path))
    cells = []
    for i, values in enumerate(sweep.cells()):
        data, touched = apply_overrides(base_data, values, str(base_path))
        data["trials"] = sweep.trials
        data["seed"] = sweep.seed
        try:
            sc = validate_data(Scenario, data, str(base_path), composed.lines, touched,
                               base_dir=base_path.parent, files=composed.files)  # fmt: skip
        except InputError as err:
            swept = {*fixed, *touched, ("trials",), ("seed",)}
            loc = tuple(err.field.split("."))
            where = ""
            if err.line is not None and not any(loc[: len(p)] == p for p in swept):
                where = f" (defined at {err.source}:{err.line})"
            raise InputError(
                str(sweep_path), None, err.field, f"{err.message} in cell {i} {values}{where}"
            ) from None
        cells.append(Cell(i, values, sc, cell_key(sc, sweep.trials, sweep.seed)))
    return cells


def _run_chunk(items: list[tuple[str, dict, int]], helper: bool = False) -> list[tuple[str, dict]]:
    """Worker entry point: run cells given as (key, scenario data, landings to sample).

    With a sample, the summary gains ``landing_sample_m``: the landing errors
    (east, north) of the first kept landings in trial order, for plots.
    ``helper``: a first run of a kind may have a compile helper (fleet.engine.precompile): when the cells run
    one after another in this process, not in a pool whose other workers have the other cores.
    """
    from contextlib import nullcontext

    from fleet import engine
    from fleet.engine import precompile
    from fleet.metrics.results import Results

    out = []
    with nullcontext() if helper else precompile.off():
        for key, data, sample in items:
            sc = Scenario.model_validate(data)
            params, state = engine.run(sc, workers=1)
            res = Results(sc, params, state, sc.seed)
            summary = dict(res.summary)
            if sample:
                land = res.landings
                land = land[land["landed"] & land["kept"]].head(sample)
                summary["landing_sample_m"] = land[["error_x_m", "error_y_m"]].to_numpy().round(3).tolist()
            out.append((key, summary))
    return out


def _ignore_interrupts() -> None:
    """A worker's initializer: Ctrl-C reaches the whole process group; the parent stops the workers itself
    (and it says what is compiled: a forked worker does not repeat its compile notice)."""
    import signal

    from fleet.engine.compiling import silence

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    silence()


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    """End a process pool now: its queued chunks cancelled, its workers (each mid-cell) killed; the finished
    cells are already on disk, a killed cell's file was never begun (each is written atomically)."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        try:
            proc.kill()
        except (OSError, AttributeError):
            pass
    for proc in processes:
        proc.join(timeout=1.0)


@contextmanager
def executor_for(scheduler: str | None, workers: int):
    """A concurrent.futures Executor: process pool, or Dask (local or remote). An exception (Ctrl-C) inside
    the block stops a process pool at once, without waiting for its running cells."""
    if scheduler is None:
        if workers <= 1:
            yield None
            return
        pool = ProcessPoolExecutor(max_workers=workers, initializer=_ignore_interrupts)
        try:
            yield pool
        except BaseException:
            _stop_pool(pool)
            raise
        pool.shutdown(wait=True)
        return
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise InputError(
            "--scheduler", None, "scheduler", "Dask is not installed: pip install 'fleet[cluster]'"
        ) from None
    if scheduler == "local-dask":
        cluster = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
        client = Client(cluster)
    else:
        cluster = None
        client = Client(scheduler, timeout="20s")
    try:
        yield client.get_executor()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_sweep(
    sweep: Sweep,
    sweep_path: str | Path,
    out_dir: str | Path,
    workers: int = 1,
    scheduler: str | None = None,
    progress: CellProgress | None = None,
) -> Path:
    """Run (or resume) every cell; write ``out_dir/results.parquet``; return its path."""
    out = Path(out_dir)
    cells = build_cells(sweep, sweep_path)
    summaries = run_cells(cells, out / "cells", workers, scheduler, progress)
    return _write_table(sweep, cells, summaries, out / "results.parquet")


def chunk_size(pending: int, workers: int, scheduler: str | None = None) -> int:
    """The cells :func:`run_cells` runs and reports at a time (the progress's schedule cuts them the same way):
    one when they run in this process (one worker, no scheduler: :func:`executor_for`), else a pool's chunk,
    about 8 per worker and at most 32 cells."""
    if workers <= 1 and scheduler is None:
        return 1
    return max(1, min(32, pending // (max(workers, 1) * 8)))


#: a study's progress callback: ``(done, total)`` or ``(done, total, keys)`` (the cells just finished)
CellProgress = Callable[..., None]


def with_keys(progress: CellProgress) -> Callable[[int, int, tuple], None]:
    """``progress`` called as ``(done, total, keys)``: a callback of ``(done, total)`` alone is given those two."""
    import inspect

    try:
        inspect.signature(progress).bind(0, 0, ())
    except TypeError:
        return lambda done, total, keys: progress(done, total)
    except ValueError:  # no signature to read (a builtin): as documented
        pass
    return progress


def run_cells(cells: list[Cell], cell_dir: Path, workers: int = 1, scheduler: str | None = None,
              progress: CellProgress | None = None, sample: int = 0) -> list[dict]:  # fmt: skip
    """Run the cells whose ``cell_dir/<id>.json`` is missing (each written atomically as it finishes);
    return every cell's summary, in order. Shared by sweeps and trades.

    ``progress(done, total, keys)`` is called once before any cell runs (the cells finished already, no keys)
    and then once per chunk a worker finishes, with the keys of the chunk's cells: cells finish out of order
    and a chunk's cells at once, so an estimate that weighs cells by their cost (fleet.io.terminal.Remaining)
    needs which, not only how many."""
    from fleet.metrics.results import write_json

    progress = None if progress is None else with_keys(progress)
    cell_dir.mkdir(parents=True, exist_ok=True)
    pending = pending_cells(cells, cell_dir)
    done = len(cells) - len(pending)
    if progress is not None:
        progress(done, len(cells), ())

    def save(results: list[tuple[str, dict]]) -> None:
        nonlocal done
        for key, summary in results:
            write_json(cell_dir / f"{key}.json", summary)
            done += 1
        if progress is not None:
            progress(done, len(cells), tuple(key for key, _ in results))

    items = [(c.key, c.scenario.model_dump(mode="json"), sample) for c in pending]
    if pending:
        with executor_for(scheduler, workers) as pool:
            if pool is None:
                for item in items:
                    save(_run_chunk([item], helper=True))
            else:
                size = chunk_size(len(items), workers, scheduler)
                chunks = [items[i : i + size] for i in range(0, len(items), size)]
                futures = [pool.submit(_run_chunk, ch) for ch in chunks]
                try:
                    for fut in as_completed(futures):
                        save(fut.result())
                except BaseException:  # Ctrl-C: what is queued does not start (Dask's futures as the pool's)
                    for fut in futures:
                        fut.cancel()
                    raise
    return [json.loads((cell_dir / f"{c.key}.json").read_text()) for c in cells]


def flat_summary(summary: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """A summary as one table row: nested sections as ``section.key``; a 2-list interval ``k`` as
    ``<stem>_low_m`` and ``<stem>_high_m`` (``_low``/``_high`` for keys not in metres); longer lists dropped
    (per-drop and per-attempt figures stay in the cell's JSON)."""
    row: dict[str, Any] = {}
    for k, v in summary.items():
        key = prefix + k
        if isinstance(v, dict):
            row.update(flat_summary(v, key + "."))
        elif isinstance(v, list) and len(v) == 2 and all(not isinstance(x, list) for x in v):
            metres = key.endswith("_m")
            stem = key[:-2] if metres else key
            row[f"{stem}_low{'_m' if metres else ''}"], row[f"{stem}_high{'_m' if metres else ''}"] = v
        elif not isinstance(v, list):
            row[key] = v
    return row


def _write_table(sweep: Sweep, cells: list[Cell], summaries: list[dict], path: Path) -> Path:
    import pandas as pd

    rows = []
    for c, summary in zip(cells, summaries, strict=True):
        row: dict[str, Any] = {"cell": c.index, "cell_id": c.key, **c.values}
        row.update(flat_summary(summary))
        rows.append(row)
    frame = pd.DataFrame(rows)
    frame.attrs["sweep"] = sweep.name
    tmp = path.with_suffix(".parquet.tmp")
    frame.to_parquet(tmp, index=False)
    os.replace(tmp, path)
    return path
