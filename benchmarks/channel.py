"""The fleet case against the thesis case: falling vehicle-steps per second, and their ratio.

In one run, in-process (compile caches loaded first), 2 workers:
  * the thesis case, ``scenarios/thesis/basic_kinematic.yaml`` at 100,000 trials;
  * the fleet case, ``scenarios/fleet/row_of_32_staggered.yaml`` (32 gliders,
    the shared two-way staggered channel, collision checks on) at 2,000 trials
    (two blocks, one per worker);
  * beside it, the same fleet without collision checks, and with the study's
    instant fixes (``navigation.timing=thesis_hold``) instead of the channel,
    to show what each costs.
The rate counts only vehicle-steps of vehicles in the water (drop to
touchdown), over the wall time of the whole run (vehicles on deck and on the
bottom cost time but are not counted). The cases alternate ``--repeats``
times and each keeps its best, since machines here are shared and noisy.

    python benchmarks/channel.py [--repeats N]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
THESIS = ROOT / "scenarios" / "thesis" / "basic_kinematic.yaml"
FLEET = ROOT / "scenarios" / "fleet" / "row_of_32_staggered.yaml"
CASES = {
    "thesis basic kinematic, 100,000 trials": (THESIS, {}, 100_000),
    "row of 32, staggered channel, collisions, 2,000 trials": (FLEET, {}, 2_000),
    "row of 32, staggered channel, no collisions": (FLEET, {"collisions.enabled": False}, 2_000),
    "row of 32, thesis_hold fixes, no collisions": (
        FLEET, {"collisions.enabled": False, "navigation.timing": "thesis_hold", "navigation.scheduler": None},
        2_000),
}  # fmt: skip


def falling_rate(scenario, trials: int) -> float:
    from fleet import engine

    start = time.perf_counter()
    params, state = engine.run(scenario, trials=trials, workers=2)
    elapsed = time.perf_counter() - start
    v = state.vehicles
    falling_steps = np.nansum(v.landing_time_s - params.drop_s) / params.dt_s
    return falling_steps / elapsed


def main() -> None:
    import fleet
    from fleet import engine

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    scenarios = {}
    for label, (path, over, _) in CASES.items():
        scenarios[label] = fleet.load_scenario(path, overrides=over)
        engine.run(scenarios[label], trials=4, workers=1)  # compile / load the cache
    best = dict.fromkeys(CASES, 0.0)
    for _ in range(args.repeats):
        for label, (_, _, trials) in CASES.items():
            best[label] = max(best[label], falling_rate(scenarios[label], trials))
    thesis = best[next(iter(CASES))]
    print(f"{'case (2 workers)':<56} {'falling vehicle-steps/s':>24} {'/ thesis':>9}")
    for label, rate in best.items():
        print(f"{label:<56} {rate:>24.3e} {rate / thesis:>9.3f}")
    fleet_rate = best["row of 32, staggered channel, collisions, 2,000 trials"]
    print(f"fleet / thesis ratio: {fleet_rate / thesis:.3f}")


if __name__ == "__main__":
    main()
