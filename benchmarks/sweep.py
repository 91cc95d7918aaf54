"""Time the full Figure 3-8 to 3-10 grid: 20 x 20 x 4 gains x 3 dive rates x 100 trials.

Runs ``fleet sweep scenarios/sweeps/thesis_fig_3_8_to_3_10.yaml`` as a whole
process into a fresh directory (nothing cached), with 2 workers; with
``--against REV`` (default: 6bdcc33, the commit before the engine was
opened) the same sweep of that revision's tree, checked out beside it, in
the same run. Beside them it times the plain numpy baseline of
``benchmarks/kinematic.py``, extrapolated to the grid's vehicle-steps
(480,000 drops; 2.24e9 vehicle-steps since the 0.5 m/s drops take 8000 steps
and the 2 m/s ones 2000).

    python benchmarks/sweep.py [--against REV]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SWEEP = Path("scenarios") / "sweeps" / "thesis_fig_3_8_to_3_10.yaml"
sys.path.insert(0, str(ROOT / "benchmarks"))

from kinematic import BEFORE_ENGINE, checkout, numpy_baseline  # noqa: E402


def sweep_seconds(tree: Path) -> float:
    env = dict(os.environ, PYTHONPATH=str(tree))
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        cmd = [sys.executable, "-m", "fleet", "sweep", str(tree / SWEEP), "--workers", "2", "-q", "--out", out]
        subprocess.run(cmd, check=True, env=env, cwd=tree)
        return time.perf_counter() - start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", default=BEFORE_ENGINE, help="git revision to compare with, or none")
    args = ap.parse_args()
    steps = 20 * 20 * 4 * 100 * (8000 + 4000 + 2000)
    print(f"full Figure 3-8..3-10 grid, 480,000 drops, {steps:.3g} vehicle-steps")
    elapsed = sweep_seconds(ROOT)
    print(f"  fleet sweep, this tree, 2 workers, whole process: {elapsed:8.1f} s  ({steps / elapsed:.3e} vehicle-steps/s)")
    if args.against.lower() != "none":
        with tempfile.TemporaryDirectory() as tmp:
            other = checkout(args.against, Path(tmp))
            if other is not None:
                try:
                    before = sweep_seconds(other)
                finally:
                    subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(other)],
                                   capture_output=True)  # fmt: skip
                print(f"  fleet sweep, {args.against}, 2 workers, whole process: {before:8.1f} s  "
                      f"({steps / before:.3e} vehicle-steps/s); this tree is {before / elapsed:.2f}x as fast")  # fmt: skip
    rate = numpy_baseline(10_000)
    numpy_s = steps / rate
    print(f"  plain numpy baseline (1 core), extrapolated: {numpy_s:8.1f} s  ({rate:.3e} vehicle-steps/s)")
    print(f"  ratio numpy / fleet: {numpy_s / elapsed:.2f}")


if __name__ == "__main__":
    main()
