"""What every ``fleet`` command shares: its options, one-line failures, the output folder, Ctrl-C, the guards.

Options mean the same thing in every command that takes them (their help
texts live here, once): ``--trials``, ``--seed``, ``--set``, ``--out``
(default ``fleet-out/NAME``, NAME being the scenario's, sweep's or trade's
``name``), ``--workers`` (the cores to use: threads sharing a run's blocks of
trials, processes sharing a study's cells), ``--quiet``, ``--yes`` and
``--dry-run``.
"""

from __future__ import annotations

import os
import re
import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import typer

from fleet.io.terminal import seconds_text
from fleet.scenario import InputError

EXIT_INPUT = 2
EXIT_INTERRUPTED = 130
#: where outputs go unless --out says otherwise: fleet-out/NAME
OUT_ROOT = Path("fleet-out")
#: seconds between the memory guard's looks at the process's size
MEMORY_POLL_S = 0.2


def trials_option(what: str = "run"):
    return typer.Option(None, "--trials", "-n", min=1, help=f"Trials per {what} (default: the file's `trials`).")


def seed_option():
    return typer.Option(None, "--seed", min=0, help="Seed of the random streams (default: the file's `seed`).")


def set_option(what: str = "scenario"):
    return typer.Option([], "--set", help=f"Override a {what} field before validation: dotted.path=value "
                        "(a YAML scalar); repeat for more.")  # fmt: skip


def out_option():
    return typer.Option(None, "--out", "-o", help="Output directory (default: fleet-out/NAME, NAME the file's "
                        "`name`).")  # fmt: skip


def workers_option():
    return typer.Option(None, "--workers", "-w", min=1, help="Cores to use (default: all): threads sharing a "
                        "run's blocks of trials, or processes sharing a study's cells. Results do not depend on it.")  # fmt: skip


def quiet_option():
    return typer.Option(False, "--quiet", "-q", help="No progress, table or notes on success (errors and the "
                        "compile notice still print).")  # fmt: skip


def yes_option():
    return typer.Option(False, "--yes", "-y", help="Go on with a run estimated to take more than 10 minutes "
                        "(without it a non-interactive run refuses, an interactive one asks).")  # fmt: skip


def dry_run_option():
    return typer.Option(False, "--dry-run", help="Print what would run, its estimated time and memory; run "
                        "nothing.")  # fmt: skip


def fail(err: Exception) -> None:
    """One line on stderr, exit status 2."""
    typer.echo(str(err).replace("\n", " "), err=True)
    raise typer.Exit(EXIT_INPUT)


def slug(name: str) -> str:
    """A folder name from a scenario's name."""
    return re.sub(r"[^A-Za-z0-9._-]+", "-", str(name)).strip("-.") or "run"


def default_out(out: Path | None, name: str) -> Path:
    return out if out is not None else OUT_ROOT / slug(name)


def workers_or_all(workers: int | None) -> int:
    return workers or os.cpu_count() or 1


def load(path: Path | None, overrides: list[str]):
    """The scenario at ``path`` (a file or a shipped name; default: the built-in one), after ``--set``."""
    from fleet.api import default_scenario_path, resolve_scenario_path
    from fleet.scenario import load_scenario

    return load_scenario(resolve_scenario_path(path) if path else default_scenario_path(), overrides=overrides)


#: which command runs each kind of file
COMMAND_FOR = {"scenario": "fleet run", "sweep": "fleet sweep", "trade": "fleet trade"}
ARTICLE = {"scenario": "a scenario", "sweep": "a sweep", "trade": "a trade", "fragment": "a fragment (a sea or a site)"}


def require_kind(path: Path | None, want: str) -> Path | None:
    """The resolved path; a one-line error when the file is of another kind than ``want`` (naming its command)."""
    from fleet.api import resolve_scenario_path
    from fleet.scenario import file_kind

    if path is None:
        return None
    resolved = resolve_scenario_path(path)
    try:
        kind = file_kind(resolved)
    except InputError:
        return resolved  # the loader says what is wrong with it
    if kind == want:
        return resolved
    if kind == "fragment":
        fail(InputError(str(resolved), None, "(file)", f"this is {ARTICLE[kind]}, not {ARTICLE[want]}: name it as a "
                        "scenario's base: or a trade's sea, and run that"))  # fmt: skip
    fail(InputError(str(resolved), None, "(file)", f"this is {ARTICLE[kind]} file, not {ARTICLE[want]}: run it "
                    f"with {COMMAND_FOR[kind]} {path}"))  # fmt: skip
    return None


@contextmanager
def output_dir(out: Path) -> Iterator[Path]:
    """Make sure ``out`` can be written before anything is computed (exit 2 at once if not); if the command does
    not finish (an error, Ctrl-C), remove the folders it created that are still empty."""
    import tempfile

    if out.exists() and not out.is_dir():
        fail(InputError("--out", None, "out", f"{out} exists and is not a directory"))
    created = []
    p = out.absolute()
    while not p.exists():
        created.append(p)
        p = p.parent
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=out, prefix=".fleet-probe-"):
            pass
    except OSError as err:
        _remove_empty(created)
        fail(InputError("--out", None, "out", f"cannot write to {out}: {err.strerror or err}"))
    finished = False
    try:
        yield out
        finished = True
    finally:
        if not finished:
            _remove_empty(created)


def _remove_empty(created: list[Path]) -> None:
    for d in created:  # deepest first
        try:
            d.rmdir()
        except OSError:
            break


class _Guard:
    """The memory guard's verdict, read when the run is interrupted."""

    tripped: str | None = None


@contextmanager
def interruptible(kept: str, limit_bytes: int | None = None) -> Iterator[None]:
    """Ctrl-C ends the command with one line saying what was kept, and exit status 130.

    With ``limit_bytes``, a guard samples the process's memory (its children's
    included) every :data:`MEMORY_POLL_S` s and stops the command the same way,
    with exit status 2 and a line saying so, if it passes the limit: whatever
    the input, fleet stays under what its estimate said.
    """
    guard = _Guard()
    stop = threading.Event()
    watcher = None
    previous = None
    if limit_bytes and threading.current_thread() is threading.main_thread():
        def tripped(signum, frame):
            raise KeyboardInterrupt

        previous = signal.signal(signal.SIGUSR1, tripped)
    else:
        limit_bytes = None
    if limit_bytes:
        watcher = threading.Thread(target=_watch_memory, args=(limit_bytes, guard, stop), daemon=True,
                                   name="fleet-memory")  # fmt: skip
        watcher.start()
    try:
        yield
    except KeyboardInterrupt:
        stop.set()
        if guard.tripped:
            typer.echo(guard.tripped, err=True)
            _leave(EXIT_INPUT)
        typer.echo(f"interrupted: {kept}", err=True)
        _leave(EXIT_INTERRUPTED)
    finally:
        stop.set()
        if previous is not None:
            signal.signal(signal.SIGUSR1, previous)


#: set by :func:`fleet.cli.main`: the process is the command, and may end without waiting for its threads
HARD_EXIT = False


def _leave(status: int) -> None:
    """Exit now: run as the command with work still running in other threads (a compiled block cannot be
    stopped), end the process without waiting for it; else as usual (an in-process caller, a test, gets the
    status and its threads finish their blocks)."""
    busy = [t for t in threading.enumerate() if t is not threading.main_thread() and not t.daemon and t.is_alive()]
    if busy and HARD_EXIT:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    raise typer.Exit(status)


def rss_bytes(pid: int | None = None) -> int:
    """Resident memory of a process and its children (bytes; Linux /proc, 0 elsewhere)."""
    pid = os.getpid() if pid is None else pid
    page = os.sysconf("SC_PAGE_SIZE")
    total = 0
    try:
        with open(f"/proc/{pid}/statm") as f:
            total += int(f.read().split()[1]) * page
        kids = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
    except (OSError, ValueError, IndexError):
        return total
    for k in kids:
        total += rss_bytes(int(k))
    return total


#: the process's resident size when the guard starts, run as the command (193-249 MiB measured: the interpreter
#: and fleet's libraries imported); what the estimate's process part assumes before the run adds its own
STARTED_B = 256 * 2**20


#: the guard stops a run past GUARD_FACTOR x its estimate plus GUARD_SLACK_B: the estimate is a model (within a
#: factor of 2 of the measured peaks, benchmarks/estimates.py), and the guard is there to stop a runaway before
#: the machine swaps, not to stop a run the model undercounted (a trade on 2 workers compiling in both peaked at
#: 1.75 GiB against an estimate of 1.71)
GUARD_FACTOR = 2.0
GUARD_SLACK_B = 2**30


def memory_limit(estimated: float, processes: int = 1) -> int:
    """What the memory guard allows: twice the estimate (it holds the process itself) and a GiB, and more by
    what an in-process caller (a notebook, a test) already held beyond a new command's start, once per process
    (``processes``: this one and the workers forked from it, which start with its pages)."""
    return int(GUARD_FACTOR * estimated + GUARD_SLACK_B) + max(1, processes) * max(0, rss_bytes() - STARTED_B)


def pool_processes(workers: int, cells: int, scheduler: str | None) -> int:
    """The processes a study runs in: this one, and with more than one worker a local pool of up to one per
    cell (:func:`fleet.studies.sweep.executor_for`; Dask's workers are not children)."""
    return 1 + min(workers, cells) if scheduler is None and workers > 1 else 1


def _watch_memory(limit: int, guard: _Guard, stop: threading.Event) -> None:
    while not stop.wait(MEMORY_POLL_S):
        used = rss_bytes()
        if used > limit:
            guard.tripped = (f"stopped: fleet's memory reached {used / 2**30:.2f} GiB, past the "
                             f"{limit / 2**30:.2f} GiB the guard allows (twice the run's estimate and 1 GiB): nothing more was written "
                             "(fewer --trials, or a smaller scenario, fit)")  # fmt: skip
            signal.pthread_kill(threading.main_thread().ident, signal.SIGUSR1)
            return


def gib(b: float) -> str:
    return f"{b / 2**30:,.1f} GiB" if b >= 2**30 / 10 else f"{b / 2**20:,.0f} MiB"


def crowd_text(crowd) -> str:
    x, y = crowd.where_m
    return (f"{crowd.bodies:,} bodies of fleet.{crowd.group} are released at one point ({x:g}, {y:g} m) at the same "
            f"time with collisions on: they would touch all the way down; set deployment.drop_interval_s (e.g. 60), "
            f"spread deployment.targets (layout: line or grid), or set collisions.enabled: false")  # fmt: skip


def check_budget(budget, trials_hint: str = "--trials", yes: bool = False, what: str = "run", warn: bool = True):
    """Refuse what cannot fit or would run for long unasked; warn about bodies released on one another.

    Memory beyond :data:`fleet.engine.budget.MEMORY_SHARE` of what the machine
    has available: a one-line refusal with the size and the trials that fit.
    Bodies released at one point at the same time with collisions on: a
    refusal naming the fix when that makes the run too long or too big, else
    a one-line warning. Longer than :data:`fleet.engine.budget.LONG_S`: asked
    on a terminal, refused elsewhere without ``--yes``.
    """
    from fleet.engine.budget import LONG_S, MEMORY_SHARE, available_bytes

    crowd = budget.work.crowd
    have = available_bytes()
    too_big = have is not None and budget.bytes > MEMORY_SHARE * have
    too_long = budget.seconds > LONG_S
    if crowd is not None and (too_big or (too_long and not yes)):
        fail(InputError("deployment", None, "deployment.drop_interval_s", crowd_text(crowd) + f" (the {what} would "
                        f"take about {seconds_text(budget.seconds)} and {gib(budget.bytes)})"))  # fmt: skip
    if too_big:
        fixed = sum(budget.parts_b.get(k, 0) for k in ("process", "compile", "outputs", "candidates"))
        per_trial = max(budget.bytes - fixed, 1) / budget.trials
        fit = int((MEMORY_SHARE * have - fixed) / per_trial)
        need = (f"{budget.trials:,} trials of {budget.vehicles:,} vehicles need about {gib(budget.bytes)}, this "
                f"machine has {gib(have)} available")  # fmt: skip
        if fit < 1:
            fail(InputError("fleet", None, "fleet.*.count", f"{need}: not even one trial fits; use fewer vehicles "
                            "(fleet.<group>.count) or a smaller scenario"))  # fmt: skip
        fail(InputError(trials_hint, None, trials_hint.lstrip("-"), f"{need}: use {trials_hint} {fit:,} or fewer, "
                        "or a sweep of smaller runs"))  # fmt: skip
    if crowd is not None and warn:
        typer.echo(f"warning: {crowd_text(crowd)}", err=True)
    if too_long and not yes:
        text = (f"the {what} would take about {seconds_text(budget.seconds)} (estimated, "
                f"{gib(budget.bytes)})")  # fmt: skip
        if sys.stdin.isatty() and sys.stderr.isatty():
            if not typer.confirm(f"{text}: go on?", default=False, err=True):
                raise typer.Exit(EXIT_INPUT)
        else:
            fail(InputError("--yes", None, "yes", f"{text}: add --yes to run it, or ask for fewer {trials_hint}"))
    return budget
