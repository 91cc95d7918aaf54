"""Agent-steps per second of the environments, beside MPE2's ``simple_spread`` in the same run.

In one run, in-process (compile caches warmed first), one thread:
  * ``glider_fleet_v0.parallel_env`` on ``scenarios/fleet/row_of_8_staggered.yaml``
    with 16 gliders (the shared staggered channel, collision checks on),
    random actions from the action spaces, dicts in and out;
  * ``BatchedFleetEnv`` on the same scenario, 256 envs x 16 agents, random
    actions as one array;
  * MPE2's ``simple_spread_v4.parallel_env(N=16, continuous_actions=True)``
    (the PettingZoo team's particle environments), random actions, and the
    same at its default N = 3; install it with ``pip install ".[bench]"``.
Each runs ``--steps`` steps (episodes reset as they end) and the cases
alternate ``--repeats`` times, each keeping its best (machines here are
shared and noisy). The ratio to simple_spread is the figure to quote.

    python benchmarks/env.py [--steps N] [--repeats N]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
ROW = ROOT / "scenarios" / "fleet" / "row_of_8_staggered.yaml"
SIXTEEN = {"fleet.glider.count": 16}


def parallel_rate(env, steps: int, seed: int = 0) -> float:
    """Agent-steps/s of a PettingZoo parallel env under uniform random actions inside its Box action spaces.

    The actions of a step are one numpy draw (gymnasium's ``Box.sample`` per
    agent costs more than either environment's step, so it is not used).
    """
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    agents = list(env.possible_agents)
    low = np.stack([env.action_space(a).low for a in agents])
    high = np.stack([env.action_space(a).high for a in agents])
    done = agent_steps = 0
    start = time.perf_counter()
    while done < steps:
        if not env.agents:
            env.reset()
        draw = rng.uniform(low, high).astype(np.float32)
        live = set(env.agents)
        actions = {a: draw[i] for i, a in enumerate(agents) if a in live}
        agent_steps += len(actions)
        env.step(actions)
        done += 1
    return agent_steps / (time.perf_counter() - start)


def batched_rate(env, steps: int, seed: int = 0) -> float:
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    bound = env.action_bound[None, :, None]
    shape = (env.num_envs, env.num_agents, 2)
    start = time.perf_counter()
    for _ in range(steps):
        if env.done:
            env.reset(seed=seed)
        env.step(rng.uniform(-1.0, 1.0, shape).astype(np.float32) * bound)
    return steps * env.num_envs * env.num_agents / (time.perf_counter() - start)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    from fleet.env import BatchedFleetEnv, glider_fleet_v0

    cases = {
        "glider_fleet_v0 parallel, 16 agents": lambda: parallel_rate(
            glider_fleet_v0.parallel_env(ROW, SIXTEEN), args.steps),
        "BatchedFleetEnv, 256 envs x 16 agents": lambda: batched_rate(
            BatchedFleetEnv(ROW, 256, SIXTEEN), max(args.steps // 10, 50)),
    }  # fmt: skip
    try:
        from mpe2 import simple_spread_v4

        cases["MPE2 simple_spread_v4, N=16, continuous"] = lambda: parallel_rate(
            simple_spread_v4.parallel_env(N=16, continuous_actions=True, max_cycles=25), args.steps)
        cases["MPE2 simple_spread_v4, N=3 (its default)"] = lambda: parallel_rate(
            simple_spread_v4.parallel_env(N=3, continuous_actions=True, max_cycles=25), args.steps)
    except ImportError:
        print("mpe2 is not installed (pip install '.[bench]'): no baseline")
    for run in cases.values():  # warm: compile caches, imports
        run()
    best = dict.fromkeys(cases, 0.0)
    for _ in range(args.repeats):
        for name, run in cases.items():
            best[name] = max(best[name], run())
    base = best.get("MPE2 simple_spread_v4, N=16, continuous")
    for name, rate in best.items():
        ratio = f"  ({rate / base:.2f}x simple_spread)" if base else ""
        print(f"{name:45s} {rate:10.3g} agent-steps/s{ratio}")


if __name__ == "__main__":
    main()
