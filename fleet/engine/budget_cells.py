"""The estimate of a study's cells (a sweep, a trade, the study's grid): wall time, compiling and memory of
running many scenarios on a pool of processes or one after another on threads, from the single run's
prices of ``fleet.engine.budget``.

Moved here from ``fleet.engine.budget``, which re-exports every name.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import TYPE_CHECKING

from fleet.engine import constants as C
from fleet.engine.budget_compile import helpers_compiled, to_compile

if TYPE_CHECKING:
    from fleet.engine.budget import Budget
    from fleet.scenario.schema import Scenario


#: a worker process's start: importing fleet and its libraries (s)
PROCESS_START_S = 2.0
#: a cell's own cost beside its trials: validating it, building its records, its summary, its file (s): the
#: process time of sweeps/thesis_fig_3_16 (32.1-32.7 s for 1,600 cells of 100 trials, its workers' included,
#: benchmarks/estimates.py), less its start (1 s), is 19.5 ms a cell, of which its trials 15.2 and results 1.5
CELL_FIXED_S = 0.003


@dataclass(frozen=True)
class CellsEstimate:
    """The estimate of a study's cells (a sweep, a trade, the study's grid)."""

    seconds: float  # wall time, compiling included
    compile_s: float
    kinds: int  # kinds of scenario (kernels) among the cells
    uncached: int  # of which not compiled yet
    cell_s: list[float]  # each cell's own time on one core, in order
    budget: Budget  # the largest cell's budget, its time and memory replaced by the study's

    overhead_s: float = 0.0  # the workers' start and compiling, before the first cell is done
    tail_s: float = 0.0  # after the last cell: the table, the report, the figures

    @property
    def cells_total_s(self) -> float:
        """The cells' own part of the wall time."""
        return self.seconds - self.overhead_s - self.tail_s - self.startup_s

    startup_s: float = 0.0


def kind_of(scenario: Scenario) -> tuple:
    """What selects a scenario's compiled kernel (cells of one kind share it)."""
    from fleet.engine.budget import features

    return (features(scenario), tuple(sorted({g.model for g in scenario.fleet.values()})),
            scenario.navigation.timing)  # fmt: skip


def estimate_cells(scenarios: list[Scenario], workers: int | None, post_s: float = 0.0,
                   threads: bool = False) -> CellsEstimate:  # fmt: skip
    """Wall time and memory of running every scenario (each its own trials): on ``workers`` processes, one
    cell each at a time (a sweep, a trade), or with ``threads`` one cell after another on ``workers`` threads
    (``fleet reproduce``); ``post_s`` (one core's s, divided by the load's share as the rest) after the last cell
    (tables, figures).

    Compiling: each kind of scenario (:func:`kind_of`) whose kernel is not cached is compiled once, the
    helpers a kind compiles serving the kinds after it (:func:`compile_seconds`)."""
    from fleet.engine.budget import (
        COMPILE_B,
        LOAD_S,
        PROCESS_B,
        RUN_FIXED_S,
        STARTUP_S,
        cores,
        estimate,
        features,
        run_seconds,
        work,
    )

    if not scenarios:
        empty = estimate(_placeholder(), trials=1, cached=True, check_cache=False)
        return CellsEstimate(0.0, 0.0, 0, 0, [], replace_budget(empty, 0.0, 0.0, empty.bytes))
    kinds: dict[tuple, Scenario] = {}
    for sc in scenarios:
        kinds.setdefault(kind_of(sc), sc)
    one = min(cores(1, 1), 1.0)
    compiled, compile_cpu, uncached = helpers_compiled(), 0.0, 0
    for sc in kinds.values():
        feats = features(sc)
        cpu, cached = to_compile(sc, feats, compiled)
        compile_cpu += cpu
        uncached += cached is not True
        compiled |= {"base", *feats}
    compile_s = compile_cpu / one
    cell_s, budgets = [], []
    for sc in scenarios:
        w = work(sc)
        n = sc.trials
        if threads:
            parts = run_seconds(sc, n, w, cores(workers, max(1, math.ceil(n / C.BLOCK_TRIALS))))
            cell_s.append(sum(parts.values()))
        else:
            parts = run_seconds(sc, n, w, 1.0)  # one core's seconds: a worker runs a cell on one thread
            cell_s.append(sum(parts.values()) - RUN_FIXED_S + CELL_FIXED_S)
        budgets.append((sc, w))
    sc, w = max(budgets, key=lambda b: b[0].trials * b[0].vehicles_per_trial * (1 + b[1].contacts))
    biggest = estimate(sc, workers=1 if not threads else workers, cached=True, check_cache=False)
    own = biggest.bytes - biggest.parts_b["process"]
    if threads:
        cells, start = sum(cell_s), (LOAD_S * len(kinds)) / one
        memory = PROCESS_B + own
    else:
        parallel = cores(workers, len(scenarios))
        cells, start = sum(cell_s) / parallel, (PROCESS_START_S + LOAD_S * len(kinds)) / one
        pool = int(workers or os.cpu_count() or 1)
        procs = max(1, min(pool, len(scenarios)))
        # more than one worker: a pool of processes beside this one, even for one cell (fleet.studies.sweep)
        memory = (procs + 1) * PROCESS_B + procs * own if pool > 1 else PROCESS_B + own
    if uncached:
        memory += COMPILE_B * (1 if threads else procs)
    startup = STARTUP_S / one
    tail = post_s / one  # the table, report and figures: in this process, on one core's share
    seconds = startup + start + compile_s + cells + tail
    return CellsEstimate(seconds, compile_s, len(kinds), uncached, cell_s,
                         replace_budget(biggest, seconds, compile_s, memory), overhead_s=start + compile_s,
                         tail_s=tail, startup_s=startup)  # fmt: skip


def replace_budget(b: Budget, seconds: float, compile_s: float, memory: int) -> Budget:
    from dataclasses import replace

    return replace(b, seconds=seconds, compile_s=compile_s, bytes=int(memory))


def _placeholder() -> Scenario:
    from fleet.api import default_scenario_path
    from fleet.scenario import load_scenario

    return load_scenario(default_scenario_path())
