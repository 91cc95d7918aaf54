"""A second core's help with a first run: a helper process compiles part of the kernel's call tree into the
shared cache while this process compiles the rest.

numba compiles a kernel's callees one after another, as its type inference
reaches each call, in one process. fleet's helpers are compiled and cached
each on its own (:func:`fleet.engine.jit.compiled`), and a callee's cache is
looked up when a caller's typing reaches it, so a second process that
compiles some callees first, for the same argument types, takes them off
this one's path: they are loaded when the kernel's typing gets to them.
The step (:func:`fleet.engine.kernel.advance`) types, in order, the ship,
``move_vehicles`` (about 5 s of one core from an empty cache), the channel's
``deliver_fixes`` (3.3-3.5 s) and the broad phase's ``detect_contacts`` (1.3 s)
(numba's compile events on four concepts, ``python benchmarks/compile_tree.py``); the helper types a probe (:func:`type_probe`) that
calls the last two as the step does, with the step's own argument types, so they are
compiled (and cached) while this process compiles ``move_vehicles``. Only the
probe's typing runs in the helper (its callees are compiled and cached as
typing reaches them; the probe itself is never lowered). For a scenario with
a sound-speed profile the helper then compiles the eigenray solver (1.6 s),
which the records' tables need: this process compiles the step first, for
records of the scenario's types without the tables
(:func:`fleet.engine.params.build_params` ``types_only``), and traces the
tables after it, with the solver loaded from the cache. The machine code is
the same either way (the same IR through the same LLVM passes): results do
not depend on whether a helper ran (tests/unit/test_precompile.py).

The helper runs when the step is not in numba's cache index (which must be
readable: the disk cache is the only way the two processes share code), the
scenario has a channel or bodies to check (else the probe's callees are
empty), this process may run on a second core, and it is not a study's
worker (:func:`off`: its siblings have the other cores), once per kind of
scenario and process; ``FLEET_COMPILE_HELPER=0`` turns it off. :func:`prepare`
starts it early (``fleet run`` does, once the scenario is read), so that its
imports overlap this process's setup; the engine compiles the step
ahead of the first block (:func:`ahead`), handing the helper the step's
arguments, and stops it once the real records are built (:meth:`Helper.stop`;
at exit, any left). A helper that fails, or that the kernel overtakes, costs
nothing but its core: the kernel compiles what the cache does not hold.
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

#: the environment variable that turns the helper off ("0")
SWITCH = "FLEET_COMPILE_HELPER"


_off: list[bool] = []  # set while a study's worker runs its cells (its siblings have the other cores)


def enabled() -> bool:
    """Whether a helper may run here: not switched off (:data:`SWITCH`, :func:`off`), and a second core."""
    return not _off and os.environ.get(SWITCH, "1") != "0" and _cores() > 1


def _cores() -> int:
    """The cores this process may run on (its affinity, else the machine's)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


@contextmanager
def off() -> Iterator[None]:
    """No helper inside the block (a study's worker: the other cores run the other workers)."""
    _off.append(True)
    try:
        yield
    finally:
        _off.pop()


class Helper:
    """A helper process: started at once (its imports), given the step's arguments once, stopped when done."""

    def __init__(self) -> None:
        if not _exit_hook:
            import atexit

            atexit.register(_stop_all)
            _exit_hook.append(True)
        self.proc = subprocess.Popen([sys.executable, "-m", "fleet.engine.precompile"], stdin=subprocess.PIPE,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
        _live.append(self)

    def give(self, args: tuple) -> None:
        """Send the step's arguments of one trial (:func:`step_args`); the helper starts compiling. Written
        from a thread: a pipe takes 64 KiB before its reader (still importing) reads."""
        import threading

        try:
            data = pickle.dumps(args, protocol=pickle.HIGHEST_PROTOCOL)
        except Exception:  # a record that does not pickle: the step compiles everything itself
            self.stop()
            return

        def send() -> None:
            try:
                self.proc.stdin.write(data)
                self.proc.stdin.close()
            except (OSError, ValueError):  # the helper is gone: the step compiles everything itself
                pass

        threading.Thread(target=send, daemon=True, name="fleet-compile-helper").start()

    def stop(self) -> None:
        """End the helper if it is still running (what it cached stays: numba writes each file whole)."""
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()
        if self in _live:
            _live.remove(self)
        try:
            self.proc.stdin.close()
        except (OSError, ValueError):
            pass

    def running(self) -> bool:
        """Whether it is working now (runnable: not waiting for its arguments, not done)."""
        if self.proc.poll() is not None:
            return False
        try:
            with open(f"/proc/{self.proc.pid}/stat") as f:
                return f.read().rsplit(")", 1)[1].split()[0] == "R"
        except (OSError, IndexError):
            return True


_prepared: list[Helper] = []
_live: list[Helper] = []
_exit_hook: list[bool] = []


def live() -> int:
    """This process's helpers working now (a machine's load they are not: :func:`fleet.engine.budget.cores`)."""
    return sum(h.running() for h in _live)


def will_help(scenario) -> bool:
    """Whether a first run of ``scenario`` here would have a helper, were its step not cached (the estimate's
    compile time, fleet.engine.budget_compile.compile_seconds)."""
    return enabled() and _may_help(scenario)


def prepare(scenario=None) -> None:
    """Start a helper now, for the next :func:`ahead` of this process, if it may help ``scenario`` (stopped at
    exit if none uses it: no helper outlives the process)."""
    if enabled() and not _prepared and (scenario is None or _may_help(scenario)):
        _prepared.append(Helper())


def _drop() -> None:
    while _prepared:
        _prepared.pop().stop()


def _stop_all() -> None:
    """At exit: no helper outlives the process (one started and not yet stopped, after an error)."""
    _drop()
    for h in list(_live):
        h.stop()


def step_args(params) -> tuple:
    """The step's record arguments for one trial as :func:`fleet.engine.loop.rollout` passes them
    (``(p, s, cand, streams)``): their types are those of every block of the scenario (they do not depend on
    the counts)."""
    from fleet.engine import loop
    from fleet.engine.draws import as_rows, take
    from fleet.physics.contact import Candidates

    streams = loop.Streams.for_block(params.seed, 0)
    state = loop.initial_state(params, 1, streams)
    return (params.kernel, state.kernel, Candidates.empty(1, params.vehicles), as_rows(take(streams)))


def step_call(params) -> tuple:
    """The step's whole argument tuple for one trial, as the first call of a rollout passes it: the step
    counts, :func:`step_args`, the commands (an array when a vehicle's commands come in: a policy's, a
    camera law's, the caller's) and the contact flag."""
    commands = np.zeros((1, params.vehicles, 2)) if params.commanded.any() else None
    return (0, 1, *step_args(params), commands, False)


def ahead(scenario, seed: int | None = None, check=None) -> Helper | None:
    """Compile the scenario's step now if it is not cached, with a helper compiling its later callees (and the
    eigenray solver, for a scenario with a sound-speed profile) beside it; the helper, or None when none runs
    (see the module docstring). The caller builds the real records afterwards and stops the helper
    (:meth:`Helper.stop`).

    The step is compiled for records of the scenario's types (:func:`fleet.engine.params.build_params` with
    ``types_only``: no eigenray tables, which need the solver the helper is compiling), the types every block
    passes (the machine code depends on nothing else). ``check(params)``: the caller's checks of the records,
    made before the compile (an error in the scenario is not kept waiting)."""
    from fleet.engine.budget_compile import step_cached
    from fleet.engine.kernel import advance
    from fleet.engine.params import build_params

    if not enabled() or not _may_help(scenario) or _seen(scenario):
        _drop()
        return None
    typed = build_params(scenario, seed, types_only=True)
    if check is not None:
        check(typed)
    if typed.kernel.channel is None and typed.kernel.bodies is None:  # the probe's callees are empty
        _drop()
        return None
    full = step_call(typed)
    if step_cached(full) is not False:  # cached, compiled in this process already, or cannot tell
        _drop()
        return None
    helper = _prepared.pop() if _prepared else Helper()
    helper.give(full[2:6])  # the records the probe types
    try:
        advance.compile(tuple(advance.typeof_pyval(a) for a in full))
    except BaseException:
        helper.stop()
        raise
    return helper


_kinds: set[tuple] = set()


def _seen(scenario) -> bool:
    """Whether a scenario of this kind (fleet.engine.budget_cells.kind_of) came here before in this process
    (its step is compiled or loaded: no need to build its records twice to find out)."""
    from fleet.engine.budget_cells import kind_of

    key = kind_of(scenario)
    if key in _kinds:
        return True
    _kinds.add(key)
    return False


def _may_help(scenario) -> bool:
    """Whether the scenario's step calls the channel or the broad phase (the probe's callees): the features
    the helper compiles (fleet.engine.budget_compile.HELPED) among the kernel's (fleet.engine.budget.features)."""
    from fleet.engine.budget import features
    from fleet.engine.budget_compile import HELPED

    return any(f in HELPED for f in features(scenario))


def probe_types(args: tuple) -> tuple:
    """The numba types the probe (:func:`type_probe`) is typed for: ``args`` (:func:`step_args`), then the
    step's own locals at those calls: trial i, times t and dt, the flag of vehicles dropped or landed, the
    closing distance, the step number."""
    from numba import typeof

    return tuple(typeof(a) for a in (*args, np.int64(0), 0.0, 1.0, False, 0.0, np.int64(0)))


def type_probe(args: tuple) -> None:
    """Type a probe that calls the channel and the broad phase as the step does, for ``args``: numba
    compiles (and caches) the callees as typing reaches them; the probe itself is not lowered."""
    from numba.core import compiler, typed_passes
    from numba.core.compiler_lock import global_compiler_lock
    from numba.core.registry import cpu_target

    from fleet.engine.kernel import deliver_fixes, detect_contacts, trial_streams

    def probe(p, s, cand, streams, i, t, dt, dirty, closing, k):  # the step's calls (fleet.engine.kernel.advance)
        ts = trial_streams(streams, i)
        deliver_fixes(p.channel, p, s, ts, i, t, dt, dirty)
        detect_contacts(p.bodies, k, t, i, s.vehicles, s.broad, cand, dirty, closing)

    ir = compiler.run_frontend(probe)
    with global_compiler_lock:
        typing, target = cpu_target.typing_context, cpu_target.target_context
        typing.refresh()
        target.refresh()
        typed_passes.type_inference_stage(typing, target, ir, probe_types(args), None)


def main() -> int:
    """The helper process: import the kernel, read the step's arguments, type the probe."""
    from fleet.engine import kernel  # noqa: F401 - its modules' dispatchers, before the arguments come

    try:
        args = pickle.load(sys.stdin.buffer)
    except (EOFError, pickle.UnpicklingError):
        return 0  # not needed after all
    type_probe(args)
    if args[0].rays is not None:  # the step is compiled by now; the real records' tables come next
        warm_eigenray()
    return 0


def warm_eigenray() -> None:
    """Compile the eigenray solver (its one signature: 1-D arrays of float64, whatever the profile)."""
    from fleet.physics.acoustics.propagation import eigenray

    eigenray(np.array([0.0, 1000.0]), np.array([1500.0, 1490.0]), 0.0, 500.0, 100.0, shadow="nan")


if __name__ == "__main__":
    sys.exit(main())
