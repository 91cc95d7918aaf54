"""Throughput of the thesis basic kinematic model: vehicle-steps per second.

Times, in one run on the same machine:
  * a plain vectorised numpy implementation of the same 2-D equations
    (a Python loop over time, numpy over trials) -- the baseline;
  * fleet's engine in-process at 10,000 and 200,000 trials, 1 and 2 workers;
  * ``fleet run`` as a whole process (import, compile cache, run, write files)
    at 200,000 trials with 2 workers.
Figures are quoted as ratios to the baseline measured in the same run, since
machines here are shared and noisy.

    python benchmarks/kinematic.py [--quick]
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "thesis" / "basic_kinematic.yaml"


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

    sc = fleet.load_scenario(SCENARIO)
    engine.run(sc, trials=min(trials, 1000), workers=1)  # compile / load cache
    start = time.perf_counter()
    _, state = engine.run(sc, trials=trials, workers=workers)
    elapsed = time.perf_counter() - start
    steps = int(np.round(np.nanmean(state.landing_time_s) / sc.time.dt_s))
    return trials * state.vehicles * steps / elapsed


def process_rate(trials: int, workers: int) -> tuple[float, float]:
    with tempfile.TemporaryDirectory() as out:
        cmd = [
            sys.executable, "-m", "fleet", "run", str(SCENARIO), "--trials", str(trials),
            "--workers", str(workers), "--out", out, "--quiet",
        ]  # fmt: skip
        subprocess.run(cmd[:5] + ["--trials", "1000", "--out", out, "--quiet"], check=True)
        start = time.perf_counter()
        subprocess.run(cmd, check=True)
        elapsed = time.perf_counter() - start
    return trials * 4000 / elapsed, elapsed


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="10,000 trials only")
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
    rate, elapsed = process_rate(big, 2)
    rows.append((f"`fleet run` whole process, {big:,} trials, 2 workers ({elapsed:.1f} s)", rate))
    base = max(base_small, base_big)
    print(f"{'implementation':<62} {'vehicle-steps/s':>16} {'x numpy':>8}")
    for name, r in rows:
        print(f"{name:<62} {r:>16.3e} {r / base:>8.2f}")


if __name__ == "__main__":
    main()
