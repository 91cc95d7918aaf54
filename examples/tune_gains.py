"""Tune a controller's gains in the batched environment by the cross-entropy method, and report the gain.

The study's law (-K alpha zdot on the low-pass filtered angle, Eq. 3.6 and
3.14) is tuned for the sea it will meet: by default the study's white-noise
sea plus the shared Ornstein-Uhlenbeck current (0.05 m/s, 600 s), where the
study's K = 1 leaves tens of metres. Each candidate (K, filter tau) flies
``--envs`` episodes of ``BatchedFleetEnv`` on one training seed (the same
seas for every candidate: common random numbers); the cross-entropy method
keeps the best ``--elite`` of ``--population`` candidates per iteration and
refits a normal distribution to them. The tuned and the study's gains are
then compared on a held-out seed, with 95 % intervals.

    python examples/tune_gains.py [--iterations 6] [--population 10] [--envs 128] [--depth 4000]
"""

from __future__ import annotations

import argparse
import functools
import math

import numpy as np

from fleet.env import BatchedFleetEnv
from fleet.guidance.policies import ProportionalAngle

OU_SEA = {"ocean.current.kind": ["white", "ou"], "ocean.current.ou.sigma_mps": 0.05, "ocean.current.ou.tau_s": 600.0}


def landing_errors(env: BatchedFleetEnv, gain: float, tau_s: float, seed: int) -> np.ndarray:
    """Landing errors (m) of every episode with the law at (gain, tau)."""
    policy = env.policy(functools.partial(ProportionalAngle, gain=gain, filter_tau_s=tau_s))
    obs = env.reset(seed=seed)
    infos = {}
    while not env.done:
        obs, _, _, _, infos = env.step(policy.act(obs))
    return infos["landing_error_m"].ravel()


def rms_ci(e: np.ndarray) -> tuple[float, float, float]:
    e2 = e**2
    m, se = e2.mean(), e2.std(ddof=1) / math.sqrt(e2.size)
    return math.sqrt(m), math.sqrt(max(m - 1.96 * se, 0.0)), math.sqrt(m + 1.96 * se)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--iterations", type=int, default=6)
    ap.add_argument("--population", type=int, default=10)
    ap.add_argument("--elite", type=int, default=3)
    ap.add_argument("--envs", type=int, default=128)
    ap.add_argument("--depth", type=float, default=4000.0)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    env = BatchedFleetEnv(None, args.envs, {**OU_SEA, "ocean.depth_m": args.depth})
    rng = np.random.default_rng(args.seed)
    # search in (log K, log(1 + tau)): both positive, spanning decades
    mean, sd = np.array([0.0, math.log1p(10.0)]), np.array([1.5, 1.5])
    train = 1000 + args.seed
    for it in range(args.iterations):
        cand = rng.normal(mean, sd, size=(args.population, 2))
        scores = []
        for c in cand:
            gain, tau = math.exp(c[0]), math.expm1(max(c[1], 0.0))
            scores.append(rms_ci(landing_errors(env, gain, tau, train))[0])
        elite = cand[np.argsort(scores)[: args.elite]]
        mean, sd = elite.mean(axis=0), np.maximum(elite.std(axis=0), 0.05)
        print(f"iteration {it + 1}: best radial RMS {min(scores):.2f} m; mean K = {math.exp(mean[0]):.2f}, "
              f"tau = {math.expm1(max(mean[1], 0.0)):.1f} s", flush=True)  # fmt: skip
    gain, tau = math.exp(mean[0]), math.expm1(max(mean[1], 0.0))
    held_out = 2000 + args.seed
    base = rms_ci(landing_errors(env, 1.0, 0.0, held_out))
    tuned = rms_ci(landing_errors(env, gain, tau, held_out))
    print(f"held-out seed {held_out}, {args.envs} episodes each, radial RMS landing error [95 % CI]:")
    print(f"  study law K = 1, no filter:        {base[0]:7.2f} m [{base[1]:.2f}, {base[2]:.2f}]")
    print(f"  tuned K = {gain:.2f}, tau = {tau:5.1f} s:  {tuned[0]:7.2f} m [{tuned[1]:.2f}, {tuned[2]:.2f}]")
    print(f"  gain: the tuned law's error is {tuned[0] / base[0]:.2f} of the study's")


if __name__ == "__main__":
    main()
