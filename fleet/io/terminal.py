"""What the command line shows while it works and when it is done: progress, the compile notice, the summary.

Progress is a rich bar on a terminal and a line every :data:`PIPED_PROGRESS_S`
seconds when stderr is piped; either way the time left comes from
:class:`Remaining`, which starts from the run's estimate
(:mod:`fleet.engine.budget`) and moves to the measured rate as work is done,
leaving out the time numba spent compiling. The compile notice is printed at
the first compile of one of fleet's functions (:mod:`fleet.engine.compiling`).
"""

from __future__ import annotations

import heapq
import math
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import contextmanager

#: Seconds between progress lines when stderr is not a terminal (piped, logged).
PIPED_PROGRESS_S = 5.0
COMPILE_NOTICE = "compiling kernels, once per install and kind of scenario (cached in {where})"


def _echo(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


class Chunks:
    """A study's pool as a first-in first-out schedule of chunks, for the time left once the rate is known.

    The cells (``costs``, in the order they were submitted) are cut into
    chunks of ``chunk``; ``workers`` processes take them in order, each the
    next one when it reports the last done. So chunk k >= workers started at
    the (k - workers + 1)-th report, and a report's keys tell which chunk it
    was: what has run how long, and what is left in the queue, are known.
    The seconds per unit of estimated cost are measured on the chunks whose
    start is known (not the first wave's, which holds the workers' start);
    the time left is the pool's schedule from now (the running chunks'
    expected ends, not before now; the queue given to the first free worker).
    A report that is not one whole chunk (another pool's chunking), or of a
    chunk that cannot have started yet in this order, turns the model off
    (:attr:`valid`): the caller has its rate measure to fall back on. Where
    the order is not a pool's own (a Dask scheduler) or the study runs two
    pools one after the other (a trade's worlds, then its nominal cells), the
    caller does not use it.
    """

    def __init__(self, costs: Mapping[str, float], workers: int, chunk: int) -> None:
        keys = list(costs)
        self.cost = [sum(costs[k] for k in keys[i : i + chunk]) for i in range(0, len(keys), chunk)]
        self.index = {k: i // chunk for i, k in enumerate(keys)}
        self.size = [len(keys[i : i + chunk]) for i in range(0, len(keys), chunk)]
        self.workers = max(1, workers)
        self.reports: list[float] = []
        self.ended: dict[int, float] = {}
        self.valid = True

    def report(self, keys: Iterable[str], now: float) -> None:
        keys = list(keys)
        chunks = {self.index.get(k, -1) for k in keys}
        k = chunks.pop() if len(chunks) == 1 else -1
        # not one whole chunk, one reported twice, or one that cannot have started yet in this order
        if k < 0 or k in self.ended or len(keys) != self.size[k] or k >= self.workers + len(self.reports):
            self.valid = False
            return
        self.reports.append(now)
        self.ended[k] = now

    def start(self, k: int) -> float | None:
        """When chunk k started (None: in the first wave, or not yet)."""
        r = k - self.workers
        return self.reports[r] if 0 <= r < len(self.reports) else None

    def left(self, now: float) -> float | None:
        """Seconds until the last chunk ends, or None while no chunk with a known start has ended."""
        ended = dict(self.ended)  # a terminal's refresh thread asks while the main thread reports
        timed = [(end - s, self.cost[k]) for k, end in ended.items() if (s := self.start(k)) is not None]
        spent, cost = sum(t for t, _ in timed), sum(c for _, c in timed)
        if not self.valid or not timed or cost <= 0.0:
            return None
        rate = spent / cost
        free, queue = [], []  # the workers' expected ends of what runs; what waits, in order
        for k in (k for k in range(len(self.cost)) if k not in ended):
            s = self.start(k)
            if s is None and k < self.workers:  # the first wave's: started with the pool, half-way, say
                s = now - rate * self.cost[k] / 2.0
            if s is None:
                queue.append(rate * self.cost[k])
            else:  # running: its expected end, not before now
                free.append(max(s + rate * self.cost[k], now))
        free += [now] * max(0, self.workers - len(free))
        heapq.heapify(free)
        for t in queue:  # each to the first worker free
            heapq.heappush(free, heapq.heappop(free) + t)
        return max(free) - now


class Remaining:
    """Seconds left of a piece of work done in units (blocks of trials, cells) by ``workers`` in parallel.

    ``estimate_s``: the up-front estimate of the units' running time, or None;
    ``compile_s``: the compiling it expects before the first unit is done;
    ``overhead_s``: time at the start that is not the units' (a study's worker
    processes starting and compiling, which this process does not see);
    ``tail_s``: what follows the last unit (the results, the files, a trade's
    figures). ``costs``: each unit's estimated cost by its key, for units of
    unequal cost (a study's cells): the share done is then the cost of the
    units reported finished (``keys`` of each call, in whatever order they
    finish) over the whole, not ``done / total``. ``chunk``: units a worker
    takes at a time (reported together when the chunk is done).

    Before any unit is done the estimate is all there is. In the first wave
    of units the rate measured from the running time (compiling and the
    overhead left out) is blended in as the wave's units finish, for half at
    most (that time holds whatever the overhead's estimate and the compile
    watch missed): when
    the first of the units started together finishes, the others in flight
    are about as far along, so the work seen is at least a wave's. Past the
    first wave the time left is the measured rate's alone, measured from the
    first unit done on (the work seen then and now; later the others in
    flight are half-way through theirs on average): the estimate was made
    from the load of one moment, the rate is what the run gets, and the
    workers' start and compiling, whose length this process cannot see
    exactly, are left out by construction. A study's cells (``costs``) on one
    pool of its own (``schedule``) are its chunks past the first wave: the
    time left is their schedule (:class:`Chunks`) once one chunk whose start
    is known has ended.
    """

    def __init__(self, estimate_s: float | None, workers: int = 1, compiling: Callable[[], float] | None = None,
                 costs: Mapping[str, float] | None = None, compile_s: float = 0.0, chunk: int = 1,
                 overhead_s: float = 0.0, tail_s: float = 0.0, schedule: bool = True) -> None:  # fmt: skip
        self.estimate_s = estimate_s
        self.compile_s = compile_s
        self.workers = max(1, int(workers))
        self.compiling = compiling or (lambda: 0.0)
        self.costs = dict(costs) if costs else None
        self.whole = sum(self.costs.values()) if self.costs else 0.0
        self.finished: set[str] = set()
        self.finished_cost = 0.0
        self.chunk = max(1, int(chunk))
        self.pool = Chunks(self.costs, self.workers, self.chunk) if self.costs and schedule else None
        self.overhead_s = overhead_s
        self.tail_s = tail_s
        self.began = time.monotonic()
        self.compiled_at_start = self.compiling()
        self.first: tuple[float, float] | None = None  # (time, work seen) when the first unit was done

    def share(self, done: int, total: int) -> float:
        if total <= 0:
            return 1.0
        if self.costs is not None and self.whole > 0.0:
            return 1.0 if done >= total else min(self.finished_cost / self.whole, 1.0)
        return done / total

    def __call__(self, done: int, total: int, now: float | None = None, keys: Iterable[str] = ()) -> float | None:
        now = time.monotonic() if now is None else now
        keys = tuple(keys)
        if self.costs is not None:
            for key in keys:
                if key not in self.finished:
                    self.finished.add(key)
                    self.finished_cost += self.costs.get(key, 0.0)
            if keys and self.pool is not None:
                self.pool.report(keys, now)
        elapsed = now - self.began
        compiled = self.compiling() - self.compiled_at_start
        running = max(elapsed - compiled - min(elapsed, self.overhead_s), 1e-6)
        f = self.share(done, total)
        prior = None if self.estimate_s is None else max(self.estimate_s - running, 0.0) + self.tail_s
        if done <= 0 or f <= 0.0:
            return None if prior is None else prior + max(self.compile_s - compiled, 0.0)
        if f >= 1.0:
            return self.tail_s
        per_unit = f / done  # share of one average unit done so far
        flight = min(self.workers, math.ceil(total / self.chunk)) * self.chunk  # units in flight at once
        if done <= flight:  # the first wave: the others started with the finished ones, and are as far along
            seen = max(f, min(flight * per_unit, 1.0))
        else:  # later, the others are half-way through theirs on average
            seen = min(f + 0.5 * (flight - self.chunk) * per_unit, 1.0)
        if self.first is None:
            self.first = (now, seen)
        t1, seen1 = self.first
        if done > flight and self.pool is not None and (scheduled := self.pool.left(now)) is not None:
            return scheduled + self.tail_s  # a study's pool: the schedule of what runs and what is queued
        if done > flight and seen - seen1 > 0.5 * per_unit and now > t1:  # the rate since the first unit done
            return (now - t1) * (1.0 - seen) / (seen - seen1) + self.tail_s
        # the overhead is an estimate too (a study's compiling in its workers, which may be cached after all):
        # in the first wave it is taken to be at most half the time to now
        running = max(running, 0.5 * (elapsed - compiled))
        measured = running * (1.0 - seen) / max(seen, 1e-9) + self.tail_s
        if prior is None:
            return measured
        # the first wave's time holds what the estimate of the overhead and the compile watch missed: half at most
        trust = 0.5 * min(1.0, done / flight)
        return trust * measured + (1.0 - trust) * prior


@contextmanager
def compile_notice(say: Callable[[str], None]) -> Iterator[None]:
    """Say :data:`COMPILE_NOTICE` at the first compile of a fleet function inside the block (at most once)."""
    from fleet.engine.cache import cache_dir
    from fleet.engine.compiling import watch

    where = cache_dir()
    said: list[bool] = []

    def first() -> None:
        if not said:
            said.append(True)
            say(COMPILE_NOTICE.format(where=where))

    w = watch()
    w.on_first(first)
    try:
        yield
    finally:
        w.cancel(first)


@contextmanager
def progress(label: str, quiet: bool, unit: str = "trials", estimate_s: float | None = None, workers: int = 1,
             costs: Mapping[str, float] | None = None, compile_s: float = 0.0, chunk: int = 1,
             overhead_s: float = 0.0, tail_s: float = 0.0, schedule: bool = True) -> Iterator:  # fmt: skip
    """A progress callback ``update(done, total, keys=())`` (``keys``: the units just finished, for ``costs``): a rich bar on a terminal, lines when piped, nothing with quiet.

    Whatever the mode (quiet included, which prints nothing else), the compile
    notice is printed when a kernel is compiled: the one wait a user cannot
    tell from a hang otherwise.
    """
    from fleet.engine.compiling import watch

    left = Remaining(estimate_s, workers, watch().compiling_s, costs, compile_s, chunk, overhead_s, tail_s, schedule)
    if quiet:
        with compile_notice(_echo):
            yield None
        return
    if not sys.stderr.isatty():
        with compile_notice(_echo):
            yield from _piped(label, unit, left)
        return
    yield from _bar(label, unit, left)


def seconds_text(s: float) -> str:
    """A duration as the terminal says it: seconds, minutes from 2 min, hours from 1.5 h."""
    if s >= 5400:
        return f"{s / 3600:,.1f} h"
    if s >= 120:
        return f"{s / 60:,.0f} min"
    return f"{s:,.0f} s"


def _piped(label: str, unit: str, left: Remaining) -> Iterator:
    """Progress as a line every PIPED_PROGRESS_S seconds (and at the end), for logs and pipes."""
    last = [time.monotonic()]

    def line(done: int, total: int, keys: Iterable[str] = ()) -> None:
        now = time.monotonic()
        rest = left(done, total, now, keys)  # at every report: the rate's first point, the units' costs
        rest = rest if done < total else None
        if done >= total or now - last[0] >= PIPED_PROGRESS_S or done == 0:
            last[0] = now
            tail = f", about {seconds_text(rest)} left" if rest is not None else ""
            _echo(f"{label}: {done:,}/{total:,} {unit}{tail}")

    yield line


def _bar(label: str, unit: str, left: Remaining) -> Iterator:
    """A rich progress bar on stderr, with the compile notice printed above it."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, ProgressColumn
    from rich.text import Text

    state = {"done": 0, "total": 0}

    class LeftColumn(ProgressColumn):
        def render(self, task) -> Text:
            rest = left(state["done"], state["total"]) if state["total"] and state["done"] < state["total"] else None
            return Text(f"about {seconds_text(rest)} left" if rest is not None else "", style="progress.remaining")

    with Progress("[progress.description]{task.description}", BarColumn(), MofNCompleteColumn(), LeftColumn(),
                  console=Console(stderr=True), transient=True) as bar:  # fmt: skip
        task = bar.add_task(f"{label} ({unit})", total=None)

        def update(done: int, total: int, keys: Iterable[str] = ()) -> None:
            state.update(done=done, total=total)
            if total:
                left(done, total, keys=keys)  # at every report: the rate's first point, the units' costs
            bar.update(task, completed=done, total=total)

        with compile_notice(lambda text: bar.console.print(text)):
            yield update


# ------------------------------------------------------------------ the summary table


def summary_rows(s: dict, sc) -> tuple[str, list[tuple[str, str]]]:
    """The terminal summary: a title naming the model and the sea; the radial RMS error first, then the bias and
    the spread it is made of, the study's sigma_E, then each figure the scenario's features give (only those)."""

    def ci(key: str, fmt: str = ".3f") -> str:
        lo, hi = s.get(key) or (math.nan, math.nan)
        return f"[{lo:{fmt}}, {hi:{fmt}}]"

    models = "/".join(sorted({g.model for g in sc.fleet.values()}))
    kinds = "+".join(sc.ocean.current.kinds)
    title = (f"{s['scenario']}: {s['trials']} trials x {s['vehicles_per_trial']} vehicles, {models}, "
             f"{sc.ocean.depth_m:g} m, current {kinds}, fixes {sc.navigation.timing}")  # fmt: skip
    rows = [
        ("radial RMS error (m) [95% CI]", f"{s['radial_rmse_m']:.3f} {ci('radial_rmse_ci95_m')}"),
        ("bias east / north (m)", f"{s['bias_x_m']:+.3f} / {s['bias_y_m']:+.3f}"),
        ("spread per axis about the bias (m) [95% CI]", f"{s['spread_m']:.3f} {ci('spread_ci95_m')}"),
        ("sigma_E, the study's figure (m) [95% CI]", f"{s['sigma_e_m']:.3f} {ci('sigma_e_ci95_m')}"),
        ("sigma_x / sigma_y (m)", f"{s['sigma_x_m']:.3f} / {s['sigma_y_m']:.3f}"),
        ("CEP50 / CEP95 (m)", f"{s['cep50_m']:.3f} / {s['cep95_m']:.3f}"),
        (f"P(within {s['tolerance_m']:g} m)", f"{s['p_within_tolerance']:.4f}"),
        ("landed", f"{s['landed']} of {s['trials'] * s['vehicles_per_trial']}"),
        ("mean descent time (s)", f"{s['mean_descent_time_s']:.1f}"),
    ]
    if any(g.model == "dynamic" for g in sc.fleet.values()):
        rows.append(("steady dive rate (m/s)", f"{s.get('steady_dive_rate_mps', math.nan):.4f}"))
    if s.get("mean_fixes", 0.0) > 0:
        rows.append(("mean / max fix interval (s)",
                     f"{s['mean_fix_interval_s']:.3f} / {s.get('max_fix_interval_s', math.nan):.1f}"))  # fmt: skip
    if sc.navigation.timing != "thesis_hold":
        rows += [("replies lost (fraction of fixes)", f"{s.get('fixes_lost_fraction', 0.0):.4f}"),
                 ("replies garbled per trial", f"{s.get('replies_garbled_per_trial', 0.0):.2f}")]  # fmt: skip
    if "collisions_per_trial" in s and sc.collisions.enabled and (sc.vehicles_per_trial > 1
                                                                   or sc.ocean.seafloor.obstacles):  # fmt: skip
        rows += [("contacts per trial (water / landing)", f"{s['collisions_per_trial']:.2f} "
                  f"({s.get('collisions_descent_per_trial', 0.0):.2f} / {s.get('collisions_landing_per_trial', 0.0):.2f})"),
                 ("P(trial with a contact)", f"{s.get('p_trial_with_collision', 0.0):.4f}")]  # fmt: skip
    if sc.faults.active:
        rows.append(("fixes lost to injected faults per vehicle", f"{s.get('mean_fixes_lost_to_faults', 0.0):.1f}"))
    if sc.deployment.tracking:
        rows.append(("knowledge error, estimate vs truth (m) [95% CI]",
                     f"{s['knowledge_rmse_m']:.3f} {ci('knowledge_rmse_ci95_m')}"))  # fmt: skip
    if "array" in s:
        a = s["array"]
        rows.append(("neighbour spacing RMSE (m) / spacing CV", f"{a['neighbour_spacing_rmse_m']:.3f} / "
                     f"{a['spacing_cv']:.4f}"))  # fmt: skip
    if "simultaneous" in s:
        m = s["simultaneous"]
        rows.append((f"P(one of {m['bodies_per_target']} within {s['tolerance_m']:g} m)",
                     f"{m['p_any_within_tolerance']:.4f} (Rayleigh {m['p_any_within_tolerance_rayleigh']:.4f})"))  # fmt: skip
    if "operations" in s and uses_operations(sc):
        o = s["operations"]
        rows.append(("ship hours per lander / landers per ship-day", f"{o['ship_hours_per_lander']:.2f} / "
                     f"{o['landers_per_ship_day']:.2f}"))  # fmt: skip
    if sc.ocean.seafloor.kind != "flat" or any(g.body.kind != "glider" for g in sc.fleet.values()):
        for key, label in (("p_upright", "P(upright) (stable, tilt <= max)"), ("p_stable", "P(stable) (not tipped)")):
            lo, hi = s.get(f"{key}_ci95", [math.nan] * 2)
            rows.append((label, f"{s.get(key, math.nan):.4f} (95 % {lo:.4f}-{hi:.4f})"))
        rows.append(("mean impact energy (J)", f"{s.get('mean_impact_energy_j', math.nan):.1f}"))
    return title, rows


def uses_operations(sc) -> bool:
    """Whether the scenario states its ship operations (``operations`` other than the defaults, retries or
    tracking): only then are ship hours and landers per ship-day its figures rather than the defaults'
    arithmetic."""
    from fleet.scenario.schema import OperationsConfig

    return sc.operations != OperationsConfig() or sc.deployment.retry.max_attempts > 1 or sc.deployment.tracking


def print_summary(s: dict, elapsed: float, paths: dict, sc) -> None:
    """The summary table on stdout, then the files written."""
    from rich.console import Console
    from rich.table import Table

    title, rows = summary_rows(s, sc)
    t = Table(title=title, show_header=True)
    t.add_column("figure")
    t.add_column("value", justify="right")
    for k, v in [*rows, ("wall time (s)", f"{elapsed:.2f}")]:
        t.add_row(k, v)
    con = Console()
    con.print(t)
    files = [str(p) for k, p in paths.items() if k != "plots"] + [str(p) for p in paths.get("plots", [])]
    con.print("wrote " + ", ".join(files))
