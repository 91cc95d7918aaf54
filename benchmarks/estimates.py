"""The time estimates against the measured time: dry runs and progress lines of runs, sweeps and trades.

Each case runs as a whole process twice: ``--dry-run`` (its "estimated time"),
then for real with stderr piped, so progress comes as lines ("about N s
left"), each stamped with the time it arrived. For every line the estimate
of the time left is compared with the time that was actually left; the
dry run's estimate with the whole run's wall time. A ratio within [0.5, 2]
is what fleet promises. The machine's load moves both, so read the ratios:
each row also gives the run's process time (its children's included) and
the 1-minute load average at its start, which tell a model's error (process
time against the estimate's parts, fleet.engine.budget) from the load's.

    python benchmarks/estimates.py [--only NAME ...] [--cold] [--json OUT]

``--cold`` gives every case an empty kernel cache (``NUMBA_CACHE_DIR`` in a
new folder), so the estimates must include compiling.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import subprocess
import sys
import tempfile
import time

#: (name, the command's arguments after ``fleet``)
CASES = [
    ("default run", ["run"]),
    ("row of 8, 200 trials", ["run", "fleet/row_of_8_staggered"]),
    ("row drop 5 s (contacts)", ["run", "fleet/row_drop_5s"]),
    ("tracking concept", ["run", "concepts/01_tracking", "--trials", "100"]),
    ("kalman, 2,000 trials", ["evaluate", "kalman", "thesis/basic_kinematic", "--trials", "2000"]),
    ("dynamic glider", ["run", "thesis/dynamic_glider", "--trials", "100"]),
    ("pool camera", ["run", "pool/prototype_camera", "--trials", "20"]),
    ("sweep fig 3-16", ["sweep", "sweeps/thesis_fig_3_16"]),
    ("trade, 50 trials per cell", ["trade", "trade/table_2_1", "--trials", "50"]),
]

LEFT = re.compile(r"about ([\d,.]+) (s|min|h) left")
TOTAL = re.compile(r"estimated time: ([\d,.]+) (s|min|h)")
SCALE = {"s": 1.0, "min": 60.0, "h": 3600.0}


def seconds(m: re.Match) -> float:
    return float(m.group(1).replace(",", "")) * SCALE[m.group(2)]


def run_case(python: str, args: list[str], env: dict, out: str) -> dict:
    dry = subprocess.run([python, "-m", "fleet", *args, "--dry-run", "--yes", "-o", out], env=env,
                         capture_output=True, text=True)  # fmt: skip
    m = TOTAL.search(dry.stdout)
    estimate = seconds(m) if m else float("nan")
    load = os.getloadavg()[0]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.Popen([python, "-m", "fleet", *args, "--yes", "-o", out], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)  # fmt: skip
    lines = []
    for line in proc.stderr:
        lines.append((time.perf_counter() - start, line.rstrip()))
    rc = proc.wait()
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    progress = [(t, seconds(m)) for t, text in lines if (m := LEFT.search(text))]
    # lines with a few seconds left are noise
    ratios = [left / (wall - t) for t, left in progress if wall - t >= 3.0]
    notice = next((t for t, text in lines if "compiling kernels" in text), None)
    return {"estimate_s": estimate, "wall_s": wall, "ratio": estimate / wall, "rc": rc,
            "first_line": (progress[0] if progress else None), "line_ratios": ratios, "notice_s": notice,
            "cpu_s": cpu, "load": load, "lines": progress}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", help="case names (substrings) to run")
    ap.add_argument("--cold", action="store_true", help="an empty kernel cache for every case")
    ap.add_argument("--python", default=sys.executable)
    ap.add_argument("--json", help="write the results here")
    a = ap.parse_args()
    rows = {}
    print(f"{'case':28s} {'estimate':>9s} {'wall':>8s} {'ratio':>6s} {'cpu':>7s} {'load':>5s}  "
          "progress lines (estimate / actual left)")  # fmt: skip
    for name, args in CASES:
        if a.only and not any(o in name for o in a.only):
            continue
        with tempfile.TemporaryDirectory() as tmp:
            env = dict(os.environ)
            if a.cold:
                env["NUMBA_CACHE_DIR"] = os.path.join(tmp, "cache")
            r = run_case(a.python, args, env, os.path.join(tmp, "out"))
        rows[name] = r
        lines = " ".join(f"{x:.2f}" for x in r["line_ratios"][:8])
        worst = max(r["line_ratios"], key=lambda x: abs(__import__("math").log(x)), default=float("nan"))
        print(f"{name:28s} {r['estimate_s']:8.0f}s {r['wall_s']:7.1f}s {r['ratio']:6.2f} {r['cpu_s']:6.1f}s {r['load']:5.1f}  "
              f"worst {worst:.2f}: {lines}"
              + (f" (rc {r['rc']})" if r["rc"] else ""), flush=True)  # fmt: skip
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
