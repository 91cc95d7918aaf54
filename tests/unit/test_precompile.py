"""The compile helper (fleet.engine.precompile): its probe types the step's callees as the step does, the
helper process caches them, and a run helped by it gives the results of one that is not, bit for bit."""

from __future__ import annotations

import os
import subprocess
import sys

import pandas as pd
import pytest

import fleet
from fleet.engine import precompile
from fleet.engine.params import build_params
from tests.conftest import SCENARIOS

ROW = SCENARIOS / "fleet" / "row_of_8_staggered.yaml"  # the channel (two-way) and bodies to check


def test_the_probe_types_the_steps_callees_with_the_steps_own_types():
    """After the step of a scenario with a channel and bodies is compiled (or loaded), typing the helper's
    probe for the same scenario compiles nothing: it asks for the very signatures the step compiled, which
    are in this process or in the cache. A probe whose argument types drifted from the step's would compile
    the channel and the broad phase again (numba fires its compile event only on a miss)."""
    from numba.core import event

    sc = fleet.load_scenario(ROW)
    assert precompile._may_help(sc)
    fleet.simulate(sc, trials=2)
    compiled: list[str] = []

    class Listener(event.Listener):
        def on_start(self, ev):
            compiled.append(ev.data["dispatcher"].py_func.__qualname__)

        def on_end(self, ev):
            pass

    listener = Listener()
    event.register("numba:compile", listener)
    try:
        precompile.type_probe(precompile.step_args(build_params(sc, types_only=True)))
    finally:
        event.unregister("numba:compile", listener)
    assert compiled == [], compiled


def test_types_only_records_have_the_types_of_the_real_ones():
    """The step compiled ahead for records without the eigenray tables is the one the run calls."""
    from fleet.engine.kernel import advance

    sc = fleet.load_scenario(SCENARIOS / "concepts" / "01_tracking.yaml")
    real, typed = build_params(sc), build_params(sc, types_only=True)
    assert real.kernel.rays is not None and typed.kernel.rays.dt_s.shape == (2, 2)
    assert ([advance.typeof_pyval(a) for a in precompile.step_args(real)]
            == [advance.typeof_pyval(a) for a in precompile.step_args(typed)])  # fmt: skip


#: run in a new process with an empty cache: the helper's job on ROW's step (waited for), then this process
#: types the same probe (which must find everything in the cache), then runs ROW; prints the helper's exit
#: status and what this process compiled of the probe's callees, and writes the landings
HELPED_RUN = """
import sys
from numba.core import event
import fleet
from fleet.engine import precompile
from fleet.engine.params import build_params

sc = fleet.load_scenario(sys.argv[1])
args = precompile.step_args(build_params(sc, types_only=True))
helper = precompile.Helper()
helper.give(args)
rc = helper.proc.wait()
compiled = []

class Listener(event.Listener):
    def on_start(self, ev):
        compiled.append(ev.data["dispatcher"].py_func.__qualname__)

    def on_end(self, ev):
        pass

event.register("numba:compile", Listener())
precompile.type_probe(args)
print(rc, sorted(set(compiled)))
fleet.simulate(sc, trials=3, workers=1).landings.to_parquet(sys.argv[2])
"""


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="the helper needs a second core")
def test_the_helper_caches_the_probes_callees_and_a_helped_run_gives_the_same_results(tmp_path):
    """From empty kernel caches: the helper process, given a scenario's step arguments, exits 0 having cached
    the channel's and the broad phase's callees for exactly those types (typing the probe again in another
    process compiles nothing); a run on that cache and a run without any helper (FLEET_COMPILE_HELPER=0,
    ``fleet run``) land identically, bit for bit."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "helped")}
    r = subprocess.run([sys.executable, "-c", HELPED_RUN, str(ROW), str(tmp_path / "helped.parquet")], env=env,
                       capture_output=True, text=True)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert r.stdout.split("\n")[-2] == "0 []", r.stdout
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "plain"), precompile.SWITCH: "0"}
    r = subprocess.run([sys.executable, "-m", "fleet", "run", str(ROW), "--trials", "3", "-q", "--workers", "1",
                        "-o", str(tmp_path / "plain")], env=env, capture_output=True, text=True)  # fmt: skip
    assert r.returncode == 0 and "compiling kernels" in r.stderr, r.stderr  # from an empty cache, unhelped
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "helped.parquet"),
                                  pd.read_parquet(tmp_path / "plain" / "landings.parquet"), check_exact=True)  # fmt: skip
