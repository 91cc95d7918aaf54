"""Which navigation error matters? Landing error against each error source's strength, with 95 % intervals.

Each source of navigation error (docs/models/channel.md) is swept over its
strengths, weakest (none) first, with everything else fixed, at one seed:
the same sea, fixes and drift at every strength (common random numbers), so
the differences between strengths are the source's, not the scatter of the
draws. The sources:

- bias: a transducer mounting pitch (``navigation.errors.mounting_deg``
  [0, p, 0]), against the theory beta D K / (K + 1) for the landing offset;
- profile: the Munk sound-speed profile (``ocean.sound_speed_profile``)
  with its perturbation coefficient epsilon swept (epsilon = 0 is the
  constant ocean), fixed along straight rays
  (``navigation.ray_bending_correction: false``), plus one row with the
  correction at the literature epsilon;
- SNR: the link budget (``navigation.link``) with the transponder's source
  level swept, against no link at all; the other link figures (25 kHz,
  4 kHz band, noise spectrum level 50 dB, detection threshold 10 dB, 3 dB
  fading) are illustrative, not any vendor's;
- GPS: a 3 m ship GPS error (``ship.gps_sigma_m``), white or an
  Ornstein-Uhlenbeck process of time constant ``ship.gps_tau_s``, against
  none (``gps_sigma_m: 0``; the row of 8's own scenario has 0.5 m white);
- scheduler realism (the row of 8 only, which is staggered):
  ``navigation.stagger_delays`` true_range or ship_estimate, crossed with a
  spread of dive rates ``fleet.glider.dive_rate_sigma_mps``.

Two set-ups. "The study's glider" is ``scenarios/thesis/basic_kinematic.yaml``
switched to ``navigation.timing: two_way`` with ``scheduler: round_robin``
(and ``downlink: instant``, as the row of 8 has it): its own ``thesis_hold``
timing has no channel, so it refuses a sound-speed profile and a link budget
(they would act on nothing) (a mounting bias and the GPS act in both; two-way ranging
with one glider adds a fix latency and nothing else, the same 5.2 m). "A row of 8" is ``scenarios/fleet/row_of_8_staggered.yaml`` (HiPAP
500, staggered replies, 0.5 m GPS, 2 m ship wander). The same seed serves
both.

Figures per setting: the radial RMS landing error (m) with its 95 % interval
(:func:`fleet.metrics.scoring.radial_rms_ci`, over all landings: the vehicles of one
trial of the row share the ship, so its interval is a little optimistic),
the paired change of e^2 against the source's weakest setting (the mean of
e^2 - e0^2 over the same vehicles with its t interval), the mean offset
ahead (along the ship's heading, the axis a mounting pitch acts on: north
for the study's glider under a ship on station, east for the row's ship
steaming east) and the mean east offset, the share of fixes lost and the longest gap between fixes.

    python analysis/navigation_errors.py [--trials N] [--row-trials N] [--out analysis/figures]

writes ``navigation_errors.csv``, ``navigation_errors.png`` and
``navigation_errors.md`` to ``--out``.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

import fleet
from fleet import engine
from fleet.metrics.scoring import mean_ci, radial_rms_ci

ROOT = Path(__file__).resolve().parents[1]
BASIC = ROOT / "scenarios" / "thesis" / "basic_kinematic.yaml"
ROW = ROOT / "scenarios" / "fleet" / "row_of_8_staggered.yaml"

STUDY, ROW8 = "study's glider", "row of 8"
#: set-up -> (scenario, overrides)
SETUPS: dict[str, tuple[Path, dict]] = {
    STUDY: (BASIC, {"navigation.timing": "two_way", "navigation.scheduler": "round_robin", "navigation.downlink": "instant"}),
    ROW8: (ROW, {}),
}

#: illustrative link figures (not a vendor's): the source level is swept
LINK = {"frequency_khz": 25.0, "bandwidth_khz": 4.0, "noise_level_db": 50.0, "detection_threshold_db": 10.0,
        "fading_sigma_db": 3.0}  # fmt: skip
MUNK_EPSILON = 0.00737  # Munk 1974's, fleet's default


def _profile(eps: float, corrected: bool = False) -> dict:
    if eps == 0.0:
        return {"ocean.sound_speed_profile.kind": "constant"}
    return {"ocean.sound_speed_profile.kind": "munk", "ocean.sound_speed_profile.epsilon": eps,
            "navigation.ray_bending_correction": corrected}  # fmt: skip


def _gps(tau: float | None) -> dict:
    return {"ship.gps_sigma_m": 0.0} if tau is None else {"ship.gps_sigma_m": 3.0, "ship.gps_tau_s": tau}


#: source -> (what the strength is, [(label, strength, overrides)] weakest first, the set-ups it applies to)
SOURCES: dict[str, tuple[str, list[tuple[str, float, dict]], tuple[str, ...]]] = {
    "bias": ("mounting pitch (deg)",
             [(f"{p:g} deg", p, {"navigation.errors.mounting_deg": [0.0, p, 0.0]}) for p in (0.0, 0.05, 0.1, 0.2, 0.5)],
             (STUDY, ROW8)),
    "profile": ("Munk epsilon (0: constant), straight-ray fixes",
                [(f"eps {e:g}", e, _profile(e)) for e in (0.0, 0.0025, 0.005, MUNK_EPSILON, 0.01)]
                + [("munk, corrected", MUNK_EPSILON, _profile(MUNK_EPSILON, corrected=True))],
                (STUDY, ROW8)),
    "SNR": ("transponder source level (dB re 1 uPa at 1 m)",
            [("no link", math.nan, {})]
            + [(f"SL {sl:g} dB", sl, {"navigation.link": {**LINK, "source_level_db": sl}})
               for sl in (200.0, 190.0, 185.0, 182.0, 180.0)],
            (STUDY, ROW8)),
    "GPS": ("ship GPS: 3 m, correlation time (s)",
            [("none", math.nan, _gps(None))] + [(f"3 m, tau {t:g} s", t, _gps(t)) for t in (0.0, 60.0, 600.0, 3600.0)],
            (STUDY, ROW8)),
    "scheduler": ("dive-rate spread (m/s), stagger delays",
                  [(f"{how}, {s:g} m/s", s, {"navigation.stagger_delays": how, "fleet.glider.dive_rate_sigma_mps": s})
                   for how in ("true_range", "ship_estimate") for s in (0.0, 0.02, 0.05)],
                  (ROW8,)),
}  # fmt: skip
#: rows that are comparisons, not steps of the sweep (left out of the monotonicity verdict)
ASIDE = {"munk, corrected"}
#: the settings the README's compact table quotes (a middle one and the strongest)
README_ROWS = {"bias": ("0.1 deg", "0.5 deg"), "profile": ("eps 0.005", "eps 0.01", "munk, corrected"),
               "SNR": ("SL 185 dB", "SL 180 dB"), "GPS": ("3 m, tau 600 s", "3 m, tau 3600 s"),
               "scheduler": ("ship_estimate, 0.02 m/s", "ship_estimate, 0.05 m/s")}  # fmt: skip


def _theory_bias_m(sc, pitch_deg: float) -> float:
    """beta D K / (K + 1): the offset (m, astern: against the ship's heading) at which the proportional law stops
    steering out a pitch bias."""
    k = sc.fleet["glider"].control.gain
    return math.radians(pitch_deg) * sc.ocean.depth_m * k / (k + 1.0)


def _series(source: str, label: str) -> str:
    """The sweep a setting belongs to: the scheduler's two (one per kind of delay), one for every other source."""
    return label.split(",")[0] if source == "scheduler" else source


def sweep(source: str, setup: str, trials: int, seed: int = 3):
    """Rows (one per setting) of ``source`` (a key of :data:`SOURCES`) on ``setup`` (a key of :data:`SETUPS`)."""
    meaning, levels, _ = SOURCES[source]
    path, base = SETUPS[setup]
    rows, e2s, last = [], {}, {}
    for label, strength, over in levels:
        sc = fleet.load_scenario(path, overrides={**base, **over})
        res = fleet.simulate(sc, trials=trials, seed=seed)
        d = res.landings.sort_values(["trial", "vehicle"])
        err = d.error_m.to_numpy()
        e2 = err**2
        base_e2 = e2s.get(levels[0][0], e2)
        change, (lo, hi) = mean_ci(e2 - base_e2)
        # the paired step from the setting before it in its series (an aside: from the setting it qualifies)
        series = _series(source, label)
        prev = (next(lab for lab, x, _ in levels if x == strength and lab not in ASIDE) if label in ASIDE
                else last.get(series))  # fmt: skip
        step, (s_lo, s_hi) = mean_ci(e2 - e2s[prev]) if prev is not None else (math.nan, (math.nan, math.nan))
        ideal = label.replace("ship_estimate", "true_range")
        vs_ideal, (i_lo, i_hi) = (mean_ci(e2 - e2s[ideal]) if ideal != label else (math.nan, (math.nan, math.nan)))
        e2s[label] = e2
        if label not in ASIDE:
            last[series] = label
        rms, rms_lo, rms_hi = radial_rms_ci(err)
        psi = float(engine.build_params(sc).kernel.ship.heading_rad[0])  # the frame a mounting pitch acts in
        ahead, (n_lo, n_hi) = mean_ci(d.error_x_m.to_numpy() * math.sin(psi) + d.error_y_m.to_numpy() * math.cos(psi))
        s = res.summary
        rows.append({"source": source, "setup": setup, "setting": label, "strength": strength, "meaning": meaning,
                     "trials": trials, "landings": len(d), "seed": seed,
                     "radial_rms_m": rms, "radial_rms_lo_m": rms_lo, "radial_rms_hi_m": rms_hi,
                     "paired_change_m2": change, "paired_change_lo_m2": lo, "paired_change_hi_m2": hi,
                     "step_from": prev or "", "step_change_m2": step, "step_change_lo_m2": s_lo,
                     "step_change_hi_m2": s_hi, "vs_true_range_m2": vs_ideal, "vs_true_range_lo_m2": i_lo,
                     "vs_true_range_hi_m2": i_hi,
                     "mean_ahead_m": ahead, "mean_ahead_lo_m": n_lo, "mean_ahead_hi_m": n_hi,
                     "mean_east_m": float(s["bias_x_m"]), "sigma_e_m": float(s["sigma_e_m"]),
                     "theory_ahead_m": (0.0 - _theory_bias_m(sc, strength) if source == "bias" else math.nan),
                     "fixes_lost_fraction": float(s["fixes_lost_fraction"]),
                     "max_fix_gap_s": float(s["max_fix_interval_s"]),
                     "mean_max_fix_gap_s": float(np.nanmean(d.max_fix_interval_s.to_numpy())),
                     "nan_positions": int(d[["x_m", "y_m"]].isna().to_numpy().sum())})  # fmt: skip
    return rows


def run(trials: int, row_trials: int, seed: int = 3, progress=print):
    import pandas as pd

    rows = []
    for source, (_, _, setups) in SOURCES.items():
        for setup in setups:
            for r in sweep(source, setup, row_trials if setup == ROW8 else trials, seed):
                rows.append(r)
                progress(f"{source:9s} {setup:14s} {r['setting']:24s} RMS {r['radial_rms_m']:6.2f} m "
                         f"[{r['radial_rms_lo_m']:.2f}, {r['radial_rms_hi_m']:.2f}]  ahead {r['mean_ahead_m']:+6.2f}  "
                         f"lost {r['fixes_lost_fraction']:.4f}  max gap {r['max_fix_gap_s']:6.1f} s", flush=True)  # fmt: skip
    return pd.DataFrame(rows)


def _errorbar(ax, x, d, **kw):
    y = d.radial_rms_m.to_numpy()
    yerr = np.vstack([y - d.radial_rms_lo_m.to_numpy(), d.radial_rms_hi_m.to_numpy() - y])
    ax.errorbar(x, y, yerr=yerr, marker="o", capsize=3, **kw)


def _categorical(ax, labels):
    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels(labels, rotation=25, ha="right", fontsize=7)


def plot(df, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {STUDY: "C0", ROW8: "C1"}
    fig, axes = plt.subplots(2, 4, figsize=(17, 8.5))
    rms_label = "radial RMS landing error (m), 95 % CI"

    def part(source, setup, aside=False):
        d = df[(df.source == source) & (df.setup == setup)]
        return d[d.setting.isin(ASIDE)] if aside else d[~d.setting.isin(ASIDE)]

    ax = axes[0, 0]  # bias against theory
    for setup in SETUPS:
        d = part("bias", setup)
        _errorbar(ax, d.strength, d, color=colours[setup], label=f"{setup}: RMS")
        ax.plot(d.strength, -d.mean_ahead_m, "s--", color=colours[setup], mfc="none", label=f"{setup}: mean offset astern")
    b = part("bias", STUDY)
    ax.plot(b.strength, -b.theory_ahead_m, "k:", label="theory beta D K / (K + 1)")
    ax.set(title="bias: transducer mounting pitch", xlabel="mounting pitch (deg)", ylabel="landing error (m): RMS (95 % CI), mean offset astern")

    ax = axes[0, 1]  # profile
    for setup in SETUPS:
        d = part("profile", setup)
        _errorbar(ax, d.strength, d, color=colours[setup], label=f"{setup}, straight-ray fixes")
        c = part("profile", setup, aside=True)
        _errorbar(ax, c.strength, c, color=colours[setup], mfc="none", linestyle="none", label=f"{setup}, corrected")
    ax.set(title="profile: Munk sound speed, rays bend", xlabel="Munk epsilon (0: constant ocean)", ylabel=rms_label)

    for col, source, title in ((2, "SNR", "SNR: link budget"), (3, "GPS", "GPS: 3 m ship error")):
        ax = axes[0, col]
        for setup in SETUPS:
            d = part(source, setup)
            _errorbar(ax, np.arange(len(d)), d, color=colours[setup], label=setup)
        _categorical(ax, list(d.setting))
        ax.set(title=title, ylabel=rms_label,
               xlabel="transponder source level (dB re 1 uPa at 1 m)" if source == "SNR"
               else "GPS error: 3 m per axis, correlation time tau (s)")

    ax = axes[1, 0]  # SNR: losses
    for setup in SETUPS:
        d = part("SNR", setup)
        ax.plot(np.arange(len(d)), 100.0 * d.fixes_lost_fraction, "o-", color=colours[setup], label=setup)
    _categorical(ax, list(d.setting))
    ax.set(title="SNR: replies lost", xlabel="transponder source level", ylabel="fixes lost (% of replies asked for)")

    ax = axes[1, 1]  # SNR: gaps
    for setup in SETUPS:
        d = part("SNR", setup)
        ax.plot(np.arange(len(d)), d.max_fix_gap_s, "o-", color=colours[setup], label=f"{setup}: longest gap")
        ax.plot(np.arange(len(d)), d.mean_max_fix_gap_s, "s--", color=colours[setup], mfc="none",
                label=f"{setup}: mean per-vehicle longest gap")
    _categorical(ax, list(d.setting))
    ax.set_yscale("log")
    ax.set(title="SNR: gaps between fixes", xlabel="transponder source level", ylabel="gap between fixes (s)")

    sched = df[df.source == "scheduler"]
    for col, (field, ylabel, title) in enumerate(
        (("radial_rms_m", rms_label, "scheduler realism (row of 8, staggered)"),
         ("max_fix_gap_s", "longest gap between fixes (s)", "scheduler realism: gaps and losses"))):
        ax = axes[1, 2 + col]
        for k, how in enumerate(("true_range", "ship_estimate")):
            d = sched[sched.setting.str.startswith(how)]
            if field == "radial_rms_m":
                _errorbar(ax, d.strength + 0.001 * (2 * k - 1), d, color=f"C{2 + k}", label=f"delays from {how}")
            else:
                ax.plot(d.strength, d.max_fix_gap_s, "o-", color=f"C{2 + k}", label=f"{how}: longest gap")
        if field == "max_fix_gap_s":
            twin = ax.twinx()
            for k, how in enumerate(("true_range", "ship_estimate")):
                d = sched[sched.setting.str.startswith(how)]
                twin.plot(d.strength, 100.0 * d.fixes_lost_fraction, "s--", color=f"C{2 + k}", mfc="none",
                          label=f"{how}: fixes lost")
            twin.set_ylabel("fixes lost (% of replies), dashed", fontsize=8)
            twin.set_ylim(0.0, max(1.0, 120.0 * sched.fixes_lost_fraction.max()))
            ax.set_ylim(0.0, 1.5 * sched.max_fix_gap_s.max())
            twin.legend(fontsize=7, loc="center right")
        ax.set(title=title, xlabel="spread of dive rates between vehicles (m/s)", ylabel=ylabel)

    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper left")
        ax.yaxis.label.set_size(8)
        ax.xaxis.label.set_size(8)
    trials = df.groupby("setup").trials.first()
    fig.suptitle(f"Which navigation error matters? Landing error against each source's strength\n"
                 f"{trials[STUDY]} trials of the study's glider (two-way, round robin), {trials[ROW8]} trials of "
                 "the row of 8 (staggered) per point; one seed: common random numbers")  # fmt: skip
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=100)
    plt.close(fig)


def monotone(df, source: str, setup: str) -> tuple[bool, str]:
    """Whether the radial RMS gets no better at any stronger setting of each of the source's sweeps (asides left
    out), and if it does, whether every such fall is within its paired 95 % interval (the scatter of the draws)."""
    d = df[(df.source == source) & (df.setup == setup) & ~df.setting.isin(ASIDE) & (df.step_from != "")]
    falls = d[d.step_change_m2 < 0.0]
    if falls.empty:
        return True, "no better at any stronger setting"
    worst = falls.loc[falls.step_change_m2.idxmin()]
    real = falls[falls.step_change_hi_m2 < 0.0]
    what = ("NOT monotone beyond the noise: " + ", ".join(f"{r.step_from} to {r.setting} {r.step_change_m2:+.1f} m^2 "
                                                          f"[{r.step_change_lo_m2:+.1f}, {r.step_change_hi_m2:+.1f}]"
                                                          for r in real.itertuples())
            if len(real) else
            f"not monotone, but every fall is within its paired 95 % interval (largest: {worst.step_from} to "
            f"{worst.setting}, {worst.step_change_m2:+.1f} m^2 [{worst.step_change_lo_m2:+.1f}, "
            f"{worst.step_change_hi_m2:+.1f}])")  # fmt: skip
    return False, what


def _ci(v, lo, hi, fmt=".2f") -> str:
    return f"{v:{fmt}} [{lo:{fmt}}, {hi:{fmt}}]"


def markdown(df) -> str:
    lines = ["| source | set-up | setting | radial RMS (m), 95 % CI | paired change of e^2 vs none (m^2), 95 % CI | "
             "paired step from the setting before (m^2), 95 % CI | mean offset ahead (m), 95 % CI | "
             "theory ahead (m) | mean east (m) | fixes lost | longest fix gap (s) |",
             "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]  # fmt: skip
    for r in df.itertuples():
        theory = "" if math.isnan(r.theory_ahead_m) else f"{r.theory_ahead_m:.2f}"
        lines.append(f"| {r.source} | {r.setup} | {r.setting} | {_ci(r.radial_rms_m, r.radial_rms_lo_m, r.radial_rms_hi_m)} "
                     f"| {_ci(r.paired_change_m2, r.paired_change_lo_m2, r.paired_change_hi_m2, '.1f')} "
                     f"| {_ci(r.step_change_m2, r.step_change_lo_m2, r.step_change_hi_m2, '.1f') if r.step_from else ''} "
                     f"| {_ci(r.mean_ahead_m, r.mean_ahead_lo_m, r.mean_ahead_hi_m)} | {theory} | {r.mean_east_m:+.2f} "
                     f"| {100 * r.fixes_lost_fraction:.2f} % | {r.max_fix_gap_s:.1f} |")  # fmt: skip
    return "\n".join(lines) + "\n\nVerdicts (computed from the table):\n\n" + "\n".join(verdicts(df)) + "\n"


def readme_table(df) -> str:
    """The compact table of the README: the error-free case, then each source at a middle and its strongest setting."""

    def cell(d, setup, what):
        if not (d.setup == setup).any():
            return "-"
        r = d[d.setup == setup].iloc[0]
        if what == "rms":
            return _ci(r.radial_rms_m, r.radial_rms_lo_m, r.radial_rms_hi_m)
        return f"{100 * r.fixes_lost_fraction:.1f} % / {r.max_fix_gap_s:.0f} s"

    lines = [f"| source | setting | {STUDY}: radial RMS (m), 95 % CI | {ROW8}: radial RMS (m), 95 % CI | "
             f"fixes lost / longest gap ({STUDY}; {ROW8}) |", "|---|---|---:|---:|---:|"]  # fmt: skip
    picks = [("none", df[(df.source == "bias") & (df.strength == 0.0)])]
    picks += [(source, df[(df.source == source) & (df.setting == label)])
              for source, labels in README_ROWS.items() for label in labels]  # fmt: skip
    for source, d in picks:
        setting = d.setting.iloc[0] if source != "none" else "no bias, constant ocean, no link, the scenario's GPS"
        lines.append(f"| {source} | {setting} | {cell(d, STUDY, 'rms')} | {cell(d, ROW8, 'rms')} | "
                     f"{cell(d, STUDY, 'lost')}; {cell(d, ROW8, 'lost')} |")  # fmt: skip
    return "\n".join(lines) + "\n"


def verdicts(df) -> list[str]:
    out = []
    for source, (_, _, setups) in SOURCES.items():
        for setup in setups:
            d = df[(df.source == source) & (df.setup == setup) & ~df.setting.isin(ASIDE)]
            last = d.iloc[-1]
            worse = last.paired_change_lo_m2 > 0.0
            out.append(f"- {source}, {setup}: {monotone(df, source, setup)[1]}; "
                       f"strongest ({last.setting}) {'worse than none beyond' if worse else 'within'} its paired 95 % "
                       f"interval ({last.paired_change_m2:+.1f} m^2 [{last.paired_change_lo_m2:+.1f}, "
                       f"{last.paired_change_hi_m2:+.1f}])")  # fmt: skip
    b = df[(df.source == "bias") & (df.strength > 0)]
    for setup in SETUPS:
        d = b[b.setup == setup]
        inside = ((d.mean_ahead_lo_m <= d.theory_ahead_m) & (d.theory_ahead_m <= d.mean_ahead_hi_m)).to_numpy()
        ratio = (d.mean_ahead_m / d.theory_ahead_m).to_numpy()
        out.append(f"- bias theory beta D K / (K + 1), {setup}: inside the 95 % interval of the mean offset ahead at "
                   f"{int(inside.sum())} of {len(d)} pitches; measured / theory {ratio.min():.3f} to {ratio.max():.3f}")  # fmt: skip
    for setup in SETUPS:
        p = df[(df.source == "profile") & (df.setup == setup)].set_index("setting")
        c, m, k = p.loc["eps 0"], p.loc[f"eps {MUNK_EPSILON:g}"], p.loc["munk, corrected"]
        out.append(f"- profile, {setup}: Munk (eps {MUNK_EPSILON:g}) moves the mean east offset by "
                   f"{m.mean_east_m - c.mean_east_m:+.2f} m uncorrected and {k.mean_east_m - c.mean_east_m:+.2f} m "
                   "corrected, against the constant ocean")  # fmt: skip
    for r in df[df.vs_true_range_m2.notna()].itertuples():
        out.append(f"- scheduler, {r.setup}: delays from the ship's estimate against the true range at "
                   f"{r.strength:g} m/s: {r.vs_true_range_m2:+.1f} m^2 [{r.vs_true_range_lo_m2:+.1f}, "
                   f"{r.vs_true_range_hi_m2:+.1f}] paired, fixes lost {100 * r.fixes_lost_fraction:.2f} %, longest "
                   f"gap {r.max_fix_gap_s:.1f} s")  # fmt: skip
    rank = []
    for source in SOURCES:
        for setup in SOURCES[source][2]:
            d = df[(df.source == source) & (df.setup == setup) & ~df.setting.isin(ASIDE)]
            rank.append((d.radial_rms_m.iloc[-1] - d.radial_rms_m.iloc[0], source, setup))
    out.append("- largest rise of the radial RMS, none to strongest: " + ", ".join(
        f"{s} ({u}) {r:+.2f} m" for r, s, u in sorted(rank, reverse=True)))  # fmt: skip
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=200, help="trials of the study's glider per setting")
    ap.add_argument("--row-trials", type=int, default=None, help="trials of the row of 8 per setting (default --trials)")
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--out", type=Path, default=ROOT / "analysis" / "figures")
    args = ap.parse_args()
    row_trials = args.trials if args.row_trials is None else args.row_trials
    t0 = time.perf_counter()
    df = run(args.trials, row_trials, args.seed)
    args.out.mkdir(parents=True, exist_ok=True)
    df.to_csv(args.out / "navigation_errors.csv", index=False)
    plot(df, args.out / "navigation_errors.png")
    cmd = f"python analysis/navigation_errors.py --trials {args.trials} --row-trials {row_trials} --seed {args.seed}"
    (args.out / "navigation_errors.md").write_text(
        f"# Which navigation error matters?\n\n`{cmd}`\n\n{__doc__.split(chr(10))[0]} See the docstring of "
        "analysis/navigation_errors.py for the set-ups and settings.\n\n" + markdown(df)
        + "\n## Compact table (the README's)\n\n" + readme_table(df))  # fmt: skip
    print(f"wrote {args.out / 'navigation_errors.csv'}, navigation_errors.png, navigation_errors.md "
          f"in {time.perf_counter() - t0:.0f} s")  # fmt: skip


if __name__ == "__main__":
    main()
