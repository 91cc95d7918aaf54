"""Time the full Figure 3-8 to 3-10 grid: 20 x 20 x 4 gains x 3 dive rates x 100 trials.

Runs ``fleet sweep scenarios/sweeps/thesis_fig_3_8_to_3_10.yaml`` as a whole
process into a fresh directory (nothing cached), with 2 workers, and beside it
times the plain numpy baseline of ``benchmarks/kinematic.py`` in the same run,
extrapolated to the grid's vehicle-steps (480,000 drops; 2.24e9 vehicle-steps
since the 0.5 m/s drops take 8000 steps and the 2 m/s ones 2000).

    python benchmarks/sweep.py
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SWEEP = ROOT / "scenarios" / "sweeps" / "thesis_fig_3_8_to_3_10.yaml"
sys.path.insert(0, str(ROOT / "benchmarks"))

from kinematic import numpy_baseline  # noqa: E402


def main() -> None:
    steps = 20 * 20 * 4 * 100 * (8000 + 4000 + 2000)
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        cmd = [sys.executable, "-m", "fleet", "sweep", str(SWEEP), "--workers", "2", "-q", "--out", out]
        subprocess.run(cmd, check=True)
        elapsed = time.perf_counter() - start
    rate = numpy_baseline(10_000)
    numpy_s = steps / rate
    print(f"full Figure 3-8..3-10 grid, 480,000 drops, {steps:.3g} vehicle-steps")
    print(f"  fleet sweep, 2 workers, whole process: {elapsed:8.1f} s  ({steps / elapsed:.3e} vehicle-steps/s)")
    print(f"  plain numpy baseline (1 core), extrapolated: {numpy_s:8.1f} s  ({rate:.3e} vehicle-steps/s)")
    print(f"  ratio numpy / fleet: {numpy_s / elapsed:.2f}")


if __name__ == "__main__":
    main()
