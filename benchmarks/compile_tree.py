"""Where a first run's compile time goes: numba's compile events of a cold `fleet.simulate`, per function.

Runs each scenario in a new process with an empty kernel cache (a temporary
``NUMBA_CACHE_DIR``) and the compile helper off (``FLEET_COMPILE_HELPER=0``,
so the whole compile is in one process, as the helper's split is decided
from; ``--helper`` leaves it on), records numba's ``numba:compile`` events
(each function's start and end, nested callees inside their caller), and
prints the outermost compiles in order with their times, and the step's
(``advance``'s) direct callees with theirs: the shares docs/decisions/0006
quotes.

    python benchmarks/compile_tree.py [NAME ...] [--trials N] [--helper]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

DEFAULT = ["concepts/00_reference_lander", "concepts/01_tracking", "concepts/03_simultaneous",
           "concepts/08_glider_kalman_legs"]  # fmt: skip

#: run in the child: the events of one cold simulate, as JSON rows (name, depth, start, end)
CHILD = """
import json, sys, time
from numba.core import event
t0 = time.perf_counter()
stack, rows = [], []

class Recorder(event.Listener):
    def on_start(self, ev):
        stack.append((ev.data["dispatcher"].py_func.__qualname__, time.perf_counter() - t0, len(stack)))

    def on_end(self, ev):
        name, start, depth = stack.pop()
        rows.append((name, depth, start, time.perf_counter() - t0))

event.register("numba:compile", Recorder())
import fleet
sc = fleet.load_scenario(fleet.api.resolve_scenario_path(sys.argv[1]))
fleet.simulate(sc, trials=int(sys.argv[2]))
print(json.dumps({"rows": rows, "total_s": time.perf_counter() - t0}))
"""


def tree(name: str, trials: int, helper: bool) -> dict:
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache, "FLEET_COMPILE_HELPER": "1" if helper else "0"}
        out = subprocess.run([sys.executable, "-c", CHILD, name, str(trials)], env=env, capture_output=True,
                             text=True, check=True).stdout  # fmt: skip
    return json.loads(out.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", default=DEFAULT)
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--helper", action="store_true", help="leave the compile helper on")
    a = ap.parse_args()
    for name in a.names:
        r = tree(name, a.trials, a.helper)
        rows = r["rows"]
        print(f"{name}: simulate {r['total_s']:.2f} s from the import")
        tops = sorted((x for x in rows if x[1] == 0), key=lambda x: x[2])
        for fn, _, start, end in tops:
            print(f"  {fn:36s} {start:6.2f} -> {end:6.2f} s  {end - start:5.2f} s")
        for _, _, start, end in (x for x in tops if x[0] == "advance"):
            kids = sorted((x for x in rows if x[1] == 1 and start <= x[2] <= end), key=lambda x: x[2])
            for k in kids:
                print(f"    advance > {k[0]:32s} {k[3] - k[2]:5.2f} s")
            print(f"    advance's own (its callees left out) {end - start - sum(k[3] - k[2] for k in kids):5.2f} s")


if __name__ == "__main__":
    main()
