"""Throughput with the shared channel: the 32-glider scenario at 1,000 trials.

Times ``fleet run scenarios/fleet/row_of_32_staggered.yaml --trials 1000`` as a
whole process, beside the same fleet with the thesis's instant fixes
(``navigation.timing=thesis_hold``) timed in the same run, and prints
vehicle-steps per second for both.

    python benchmarks/channel.py
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "fleet" / "row_of_32_staggered.yaml"


def timed(extra: list[str]) -> tuple[float, dict]:
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "fleet", "run", str(SCENARIO), "--trials", "1000", "--out", out, "-q", *extra]
        subprocess.run(cmd[:5] + ["--trials", "2", "--out", out, "-q", *extra], check=True)  # compile cache
        start = time.perf_counter()
        subprocess.run(cmd, check=True)
        elapsed = time.perf_counter() - start
        return elapsed, json.loads((Path(out) / "summary.json").read_text())


def main() -> None:
    rows = []
    for label, extra in (("thesis_hold (no channel)", ["--set", "navigation.timing=thesis_hold",
                                                         "--set", "navigation.scheduler=null"]),
                         ("two_way staggered channel", [])):  # fmt: skip
        elapsed, s = timed(extra)
        steps = s["trials"] * s["vehicles_per_trial"] * s["mean_descent_time_s"]
        rows.append((label, elapsed, steps / elapsed, s["mean_fix_interval_s"]))
    base = rows[0][2]
    print(f"{'32 gliders x 1000 trials':<30} {'wall s':>8} {'vehicle-steps/s':>16} {'ratio':>6} {'fix interval s':>15}")
    for label, el, rate, fi in rows:
        print(f"{label:<30} {el:8.1f} {rate:16.3e} {rate / base:6.2f} {fi:15.2f}")


if __name__ == "__main__":
    main()
