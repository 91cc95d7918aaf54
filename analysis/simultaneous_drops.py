"""Thesis Figure 2-4: probability that at least one of N simultaneous drops lands within r.

Deployment concept 3 (docs/models.md 2): drop N landers per target, keep the closest.
For independent drops, P(at least one within r) = 1 - (1 - p(r))^N. With a
circular normal landing error of per-axis sigma, p(r) = 1 - exp(-r^2 / (2 sigma^2))
(Rayleigh). The simulated curves use the passive reference lander
(scenarios/passive/reference_lander.yaml, sigma ~ 50 m per axis) with N landers
per trial and take the closest of each trial. (The thesis quotes the 1-D
figure p = 0.68 within 1 sigma: N = 2 gives 0.8976, N = 5 gives 0.9966.)

    python analysis/simultaneous_drops.py [--trials N] [--out analysis/figures/thesis_fig_2_4.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import fleet

ROOT = Path(__file__).resolve().parents[1]
COUNTS = (1, 2, 3, 5)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=4000)
    ap.add_argument("--out", type=Path, default=ROOT / "analysis" / "figures" / "thesis_fig_2_4.png")
    args = ap.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = ROOT / "scenarios" / "passive" / "reference_lander.yaml"
    r = np.linspace(0.0, 150.0, 301)
    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    for n in COUNTS:
        sc = fleet.load_scenario(path, overrides={"fleet.lander.count": n})
        res = fleet.simulate(sc, trials=args.trials, seed=2)
        closest = res.landings.groupby("trial")["error_m"].min().to_numpy()
        sigma = sc.fleet["lander"].sway_sigma_m_per_sqrt_s * np.sqrt(sc.ocean.depth_m / sc.fleet["lander"].dive_rate_mps)
        analytic = 1.0 - np.exp(-(r**2) / (2 * sigma**2) * n)  # 1 - (1 - p)^N with Rayleigh p
        simulated = (closest[None, :] <= r[:, None]).mean(axis=1)
        (line,) = ax.plot(r, analytic, label=f"N = {n}, analytic")
        ax.plot(r, simulated, "--", color=line.get_color(), label=f"N = {n}, simulated ({args.trials} trials)")
        i = np.searchsorted(r, 50.0)
        print(f"N = {n}: P(closest within 50 m) analytic {analytic[i]:.4f}, simulated {simulated[i]:.4f}")
    ax.set_xlabel("radius r from the target (m)")
    ax.set_ylabel("P(at least one of N within r)")
    ax.set_title("Simultaneous deployment, passive lander from 4000 m (after thesis Figure 2-4)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
