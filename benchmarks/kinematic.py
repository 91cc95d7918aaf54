"""Throughput of the thesis basic kinematic model, in vehicle-steps and axis-steps per second.

Times, in one run on the same machine:
  * a plain vectorised numpy implementation of the same 2-D equations
    (a Python loop over time, numpy over trials) -- the baseline;
  * fleet's engine in-process at 10,000 and 200,000 trials, 1 and 2 workers;
  * ``fleet run`` as a whole process (import, compile cache, run, write files)
    at 200,000 trials with 2 workers, for this tree and, with ``--against
    REV``, for the tree of git revision REV checked out beside it (a
    temporary worktree), alternating the two ``--repeats`` times and keeping
    each one's best.
A vehicle-step advances one vehicle in 2-D (east and north) by one time step;
an axis-step is one axis of it (the study's 1-D figures): twice as many.
Figures are quoted as ratios to the baseline measured in the same run, since
machines here are shared and noisy.

    python benchmarks/kinematic.py [--quick] [--against REV] [--repeats N]

REV defaults to 6bdcc33, the last commit before the engine was opened
(the records-based engine, docs/engine.md); pass ``--against none`` to skip it.
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = Path("scenarios") / "thesis" / "basic_kinematic.yaml"
BEFORE_ENGINE = "6bdcc33"


def numpy_baseline(trials: int, seed: int = 1) -> float:
    """Thesis basic model in plain numpy (both axes); returns vehicle-steps/s."""
    D, zdot, c, K, dt = 4000.0, 1.0, 1500.0, 1.0, 1.0
    sw, sa = 0.1, math.radians(0.4)
    rng = np.random.default_rng(seed)
    pos = np.zeros((trials, 2))
    meas = np.zeros((trials, 2))
    next_fix = np.full(trials, 1e-4)
    depth = 0.0
    steps = int(D / zdot / dt)
    start = time.perf_counter()
    for k in range(steps):
        t = k * dt
        fix = t >= next_fix
        if depth > 0:
            angle = np.arctan(pos / depth)
        else:
            angle = np.arctan2(pos, depth)
        meas = np.where(fix[:, None], angle + sa * rng.standard_normal((trials, 2)), meas)
        next_fix = np.where(fix, t + 2 * depth / c, next_fix)
        pos += -K * meas * zdot * dt + sw * math.sqrt(dt) * rng.standard_normal((trials, 2))
        depth += zdot * dt
    elapsed = time.perf_counter() - start
    assert abs(np.std(pos[:, 0]) - 3.69) < 0.5  # sanity: same physics as fleet
    return trials * steps / elapsed


def engine_rate(trials: int, workers: int) -> float:
    import fleet
    from fleet import engine

    sc = fleet.load_scenario(ROOT / SCENARIO)
    engine.run(sc, trials=min(trials, 1000), workers=1)  # compile / load cache
    start = time.perf_counter()
    _, state = engine.run(sc, trials=trials, workers=workers)
    elapsed = time.perf_counter() - start
    steps = int(np.round(np.nanmean(state.vehicles.landing_time_s) / sc.time.dt_s))
    return trials * state.vehicle_count * steps / elapsed


def tree_env(tree: Path) -> dict:
    """The environment a tree's ``fleet`` runs in: its own source and its own kernel cache (a folder per tree
    under ``NUMBA_CACHE_DIR``, or the system's temporary folder), so one tree cannot evict the other's kernels
    (an older fleet's ``import fleet`` deletes cache folders it does not own)."""
    root = Path(os.environ.get("NUMBA_CACHE_DIR") or tempfile.gettempdir()) / f"kinematic-bench-{tree.name}"
    return dict(os.environ, PYTHONPATH=str(tree), NUMBA_CACHE_DIR=str(root))


def process_seconds(tree: Path, trials: int, workers: int) -> float:
    """Wall time of ``fleet run`` of tree's own thesis scenario, as a fresh process (its compile cache warm)."""
    env = tree_env(tree)
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "fleet", "run", str(tree / SCENARIO), "--trials", str(trials),
               "--workers", str(workers), "--out", out, "--quiet"]  # fmt: skip
        start = time.perf_counter()
        subprocess.run(cmd, check=True, env=env, cwd=tree)
        return time.perf_counter() - start


def warm(tree: Path) -> None:
    env = tree_env(tree)
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([sys.executable, "-m", "fleet", "run", str(tree / SCENARIO), "--trials", "1000",
                        "--out", out, "--quiet"], check=True, env=env, cwd=tree)  # fmt: skip


def checkout(rev: str, where: Path) -> Path | None:
    """A worktree of rev (detached) in where, or None (with a note) when git cannot give one."""
    tree = where / "tree"
    done = subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), rev],
                          capture_output=True, text=True)  # fmt: skip
    if done.returncode != 0:
        print(f"note: no worktree of {rev} ({done.stderr.strip().splitlines()[-1]}); comparison skipped")
        return None
    return tree


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="20,000 trials at most")
    ap.add_argument("--against", default=BEFORE_ENGINE, help="git revision to compare `fleet run` with, or none")
    ap.add_argument("--repeats", type=int, default=3, help="alternating whole-process runs of each tree")
    args = ap.parse_args()
    big = 20_000 if args.quick else 200_000
    rows = []
    base_small = numpy_baseline(10_000)
    rows.append(("numpy baseline, 10,000 trials", base_small))
    base_big = numpy_baseline(big)
    rows.append((f"numpy baseline, {big:,} trials", base_big))
    for trials in (10_000, big):
        for w in (1, 2):
            rows.append((f"fleet engine, {trials:,} trials, {w} worker(s)", engine_rate(trials, w)))
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"this tree": ROOT}
        if args.against.lower() != "none":
            other = checkout(args.against, Path(tmp))
            if other is not None:
                trees[args.against] = other
        try:
            for tree in trees.values():
                warm(tree)
            best = {label: math.inf for label in trees}
            for _ in range(args.repeats):
                for label, tree in trees.items():
                    best[label] = min(best[label], process_seconds(tree, big, 2))
        finally:
            if len(trees) > 1:
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(trees[args.against])],
                               capture_output=True)  # fmt: skip
    for label, seconds in best.items():
        rows.append((f"`fleet run` whole process, {label}, {big:,} trials, 2 workers ({seconds:.1f} s)",
                     big * 4000 / seconds))  # fmt: skip
    base = max(base_small, base_big)
    print(f"{'implementation':<78} {'vehicle-steps/s':>16} {'axis-steps/s':>13} {'x numpy':>8}")
    for name, r in rows:
        print(f"{name:<78} {r:>16.3e} {2 * r:>13.3e} {r / base:>8.2f}")
    if len(best) > 1:
        print(f"`fleet run` whole process: this tree / {args.against} = {best[args.against] / best['this tree']:.2f}")


if __name__ == "__main__":
    main()
