"""Reproduce the reference study's K = 1 tables (Ambler 2010, Tables 3.5 and 3.6).

Runs the study's grid (sigma_alpha 0-1.6 deg x sigma_w 0-0.25 m/s) for the
basic and extended kinematic models at any list of gains: the two shipped
sweeps ``scenarios/sweeps/thesis_table_3_5.yaml`` and ``thesis_table_3_6.yaml``
on the cell runner every sweep and trade uses, then a report:
``thesis_tables.csv`` and ``report.md`` put the published values, ours (the
runs' own sigma_E with its 95 % chi-square interval) and the analytic values
of docs/models.md 3.1 side by side.

sigma_E is the per-axis landing-error standard deviation. Our engine is
two-dimensional; both horizontal axes follow the same law independently, so
sigma_E here pools the x and y errors (2 x trials samples). Every cell uses
the same seed: common random numbers make the table smooth across cells.
"""

from __future__ import annotations

import csv
import io
import math
from importlib.resources import files
from pathlib import Path
from typing import TYPE_CHECKING

from fleet.engine import constants as C
from fleet.metrics.scoring import sample_sigma_band
from fleet.scenario import Scenario, validate_data

if TYPE_CHECKING:
    from fleet.studies.sweep import CellProgress

SIGMA_ALPHA_DEG = (0.0, 0.4, 0.8, 1.2, 1.6)
SIGMA_W_MPS = (0.0, 0.10, 0.15, 0.20, 0.25)
MODELS = ("basic", "extended")
PUBLISHED_FILES = {
    "basic": "thesis_table_3_5_basic_k1.csv",
    "extended": "thesis_table_3_6_extended_k1.csv",
}
#: Trials behind each published figure (thesis section 3.2).
PUBLISHED_TRIALS = 100
#: Published values are rounded to 0.01 m.
PUBLISHED_ROUNDING_M = 0.005

COLUMNS = (
    "model", "K", "sigma_alpha_deg", "sigma_w_mps", "trials", "samples", "sigma_E_m",
    "ci95_low_m", "ci95_high_m", "analytic_sigma_E_m", "analytic_kind",
    "published_sigma_E_m", "band100_low_m", "band100_high_m", "published_in_band",
)  # fmt: skip


def thesis_scenario(
    model: str, gain: float, sigma_alpha_deg: float, sigma_w_mps: float, trials: int, seed: int
) -> Scenario:
    """The study's setting: D = 4000 m, 1 m/s, c = 1500 m/s, dt = 1 s, ship above target.

    The extended model adds tau = 26.6 s and Xmax = 0.5 m/s (docs/models.md 3.2).
    ``scenarios/thesis/*.yaml`` hold the same settings (a test checks it).
    """
    group: dict = {
        "count": 1,
        "model": model,
        "dive_rate_mps": 1.0,
        "control": {"law": "proportional_angle", "gain": float(gain), "filter_tau_s": 0.0},
    }
    if model == "extended":
        group["control"]["filter_tau_s"] = C.THESIS_FILTER_TAU_S
        group["max_lateral_speed_mps"] = 0.5
    data = {
        "schema_version": 2,
        "name": f"thesis-{model}-K{gain:g}",
        "seed": int(seed),
        "trials": int(trials),
        "time": {"dt_s": 1.0},
        "ocean": {
            "depth_m": 4000.0,
            "sound_speed_mps": C.SOUND_SPEED_MPS,
            "current": {"kind": "white", "sigma_m_per_sqrt_s": float(sigma_w_mps)},
        },
        "navigation": {
            "timing": "thesis_hold",
            "bearing_sigma_deg": float(sigma_alpha_deg),
            "first_fix_s": C.THESIS_FIRST_FIX_S,
        },
        "fleet": {"glider": group},
        "scoring": {"tolerance_m": 5.0},
    }
    return validate_data(Scenario, data, "<thesis>")


def analytic_sigma_e(
    gain: float, sigma_alpha_deg: float, sigma_w_mps: float,
    depth_m: float = 4000.0, dive_mps: float = 1.0, c_mps: float = C.SOUND_SPEED_MPS,
) -> tuple[float, str]:  # fmt: skip
    """Analytic sigma_E of the basic model where docs/models.md 3.1 gives one.

    sigma_alpha = 0: Var = sigma_w^2 T / (1 + 2K) (continuous-time limit, exact
    for the model without hold). sigma_w = 0: Var ~ K^2 sigma_alpha^2 zdot D^2 /
    (c (1 + K)) (ignores the hold; runs 5-8 % low). Otherwise NaN.
    """
    sa = math.radians(sigma_alpha_deg)
    if sigma_alpha_deg == 0.0:
        t = depth_m / dive_mps
        return math.sqrt(sigma_w_mps**2 * t / (1.0 + 2.0 * gain)), "process_noise"
    if sigma_w_mps == 0.0:
        var = gain**2 * sa**2 * dive_mps * depth_m**2 / (c_mps * (1.0 + gain))
        return math.sqrt(var), "measurement_noise_approx"
    return math.nan, ""


def published_table(model: str) -> dict[tuple[float, float], float]:
    """The published K = 1 table: {(sigma_alpha_deg, sigma_w_mps): sigma_E_m}."""
    text = (files("fleet") / "data" / PUBLISHED_FILES[model]).read_text()
    rows = [r for r in csv.reader(io.StringIO(text)) if r and not r[0].startswith("#")]
    header, body = rows[0], rows[1:]
    widths = [float(h.split("_")[-1]) for h in header[1:]]
    out = {}
    for r in body:
        for w, v in zip(widths, r[1:], strict=True):
            out[(float(r[0]), w)] = float(v)
    return out


#: The shipped sweeps of the two tables (scenarios/sweeps/), by model.
SWEEPS = {"basic": "sweeps/thesis_table_3_5.yaml", "extended": "sweeps/thesis_table_3_6.yaml"}
_AXES = ("fleet.glider.control.gain", "navigation.bearing_sigma_deg", "ocean.current.sigma_m_per_sqrt_s")


def table_cells(trials: int, gains: list[float], seed: int) -> list[tuple[str, object]]:
    """(model, cell) of both shipped table sweeps at these trials, gains and seed (fleet.studies.sweep cells)."""
    from fleet.api import resolve_scenario_path
    from fleet.studies.sweep import build_cells, load_sweep

    out = []
    for model, name in SWEEPS.items():
        path = resolve_scenario_path(name)
        over = {"trials": int(trials), "seed": int(seed), f"grid.{_AXES[0]}": [float(g) for g in gains]}
        out += [(model, c) for c in build_cells(load_sweep(path, over), path)]
    return out


def row_of(model: str, values: dict, summary: dict) -> dict:
    """One row of the tables from a cell's swept values and its run's summary."""
    gain, sigma_alpha, sigma_w = (float(values[k]) for k in _AXES)
    sigma = summary["sigma_e_m"]
    lo, hi = summary["sigma_e_ci95_m"]
    row = {
        "model": model,
        "K": gain,
        "sigma_alpha_deg": sigma_alpha,
        "sigma_w_mps": sigma_w,
        "trials": int(summary["landed"]),
        "samples": 2 * int(summary["landed"]),
        "sigma_E_m": sigma,
        "ci95_low_m": lo,
        "ci95_high_m": hi,
        "analytic_sigma_E_m": math.nan,
        "analytic_kind": "",
        "published_sigma_E_m": math.nan,
        "band100_low_m": math.nan,
        "band100_high_m": math.nan,
        "published_in_band": "",
    }
    if model == "basic":
        row["analytic_sigma_E_m"], row["analytic_kind"] = analytic_sigma_e(gain, sigma_alpha, sigma_w)
    if gain == 1.0:
        pub = published_table(model)[(sigma_alpha, sigma_w)]
        blo, bhi = sample_sigma_band(sigma, PUBLISHED_TRIALS)
        row["published_sigma_E_m"] = pub
        row["band100_low_m"], row["band100_high_m"] = blo, bhi
        slack = PUBLISHED_ROUNDING_M
        row["published_in_band"] = bool(blo - slack <= pub <= bhi + slack)
    return row


def reproduce(
    trials: int = 10_000,
    gains: list[float] | None = None,
    seed: int = 1,
    workers: int | None = None,
    progress: CellProgress | None = None,
    cell_dir: Path | None = None,
    scheduler: str | None = None,
) -> list[dict]:
    """Run both table sweeps on the shared cell runner (fleet.studies.sweep.run_cells: resumable when
    ``cell_dir`` is kept, on processes or Dask); return one row per (model, K, sigma_alpha, sigma_w)."""
    import tempfile

    from fleet.studies.sweep import run_cells

    pairs = table_cells(trials, gains or [1.0], seed)
    cells = [c for _, c in pairs]
    with tempfile.TemporaryDirectory() as tmp:
        summaries = run_cells(cells, Path(cell_dir) if cell_dir else Path(tmp), workers or 1, scheduler, progress)
    return [row_of(model, c.values, s) for (model, c), s in zip(pairs, summaries, strict=True)]


def write_csv(rows: list[dict], path: Path) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: _fmt(r[k]) for k in COLUMNS})


def _fmt(v):
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.6g}"
    return v


def _side_by_side(rows: list[dict], model: str) -> list[str]:
    sel = {(r["sigma_alpha_deg"], r["sigma_w_mps"]): r for r in rows if r["model"] == model and r["K"] == 1.0}
    head = "| sigma_alpha (deg) | " + " | ".join(f"sigma_w = {w:.2f}" for w in SIGMA_W_MPS) + " |"
    lines = [head, "|---|" + "---|" * len(SIGMA_W_MPS)]
    for a in SIGMA_ALPHA_DEG:
        cells = []
        for w in SIGMA_W_MPS:
            r = sel[(a, w)]
            mark = "" if r["published_in_band"] else " **x**"
            txt = f"{r['published_sigma_E_m']:.2f} / {r['sigma_E_m']:.2f} [{r['ci95_low_m']:.2f}, {r['ci95_high_m']:.2f}]"
            if not math.isnan(r["analytic_sigma_E_m"]):
                txt += f" / {r['analytic_sigma_E_m']:.2f}"
            cells.append(txt + mark)
        lines.append(f"| {a:.1f} | " + " | ".join(cells) + " |")
    return lines


def chance_floor(cells: int, p: float = 0.95, level: float = 0.01) -> int:
    """Fewest cells inside their 95 % band that chance allows at ``level``: the ``level`` quantile of
    Binomial(cells, p) (each published cell falls inside with probability p if both agree)."""
    from scipy.stats import binom

    return int(binom.ppf(level, cells, p))


def _verdict(inside: int, cells: int, model: str) -> str:
    """The verdict sentence for one table, from its count of published cells inside the band."""
    floor = chance_floor(cells)
    if inside >= floor:
        return (f"- Verdict: the published {model} table agrees with ours: {inside} of {cells} cells inside, and "
                f"chance alone leaves at least {floor} inside with 99 % probability; the differences are the "
                "scatter of 100-trial estimates.")  # fmt: skip
    return (f"- Verdict: the published {model} table does **not** agree with ours: {inside} of {cells} cells "
            f"inside, fewer than the {floor} that chance leaves inside with 99 % probability.")  # fmt: skip


def report(rows: list[dict], trials: int, seed: int) -> str:
    """The markdown report: published vs ours vs analytic, and a plain verdict."""
    out = [
        "# The reference study's K = 1 tables, reproduced",
        "",
        f"fleet ran the study's grid with {trials} trials per cell (x and y errors pooled: "
        f"{2 * trials} samples), seed {seed}, D = 4000 m, zdot = 1 m/s, c = 1500 m/s, dt = 1 s.",
        "",
        "Each cell: **published / ours [95 % chi-square interval] / analytic** (metres; the "
        "analytic value only where docs/models.md 3.1 gives one: sigma_alpha = 0 exact in "
        "continuous time, sigma_w = 0 approximate and 5-8 % low). A cell is marked **x** "
        "when the published figure lies outside the range a 100-trial sample standard "
        "deviation would fall in 95 % of the time if our estimate were the truth "
        "(about +-14 %).",
        "",
    ]
    for model, title in (("basic", "Table 3.5: basic kinematic model"), ("extended", "Table 3.6: extended kinematic model")):
        sel = [r for r in rows if r["model"] == model and r["K"] == 1.0]
        if not sel:
            continue
        inside = sum(bool(r["published_in_band"]) for r in sel)
        out += [f"## {title}", "", *_side_by_side(rows, model), ""]
        out.append(f"Published figures inside our 100-trial band: **{inside} of {len(sel)}**.")
        out.append("")
        if model == "basic":
            an = [r for r in rows if r["model"] == "basic" and not math.isnan(r["analytic_sigma_E_m"])]
            for kind, label in (("process_noise", "sigma_alpha = 0"), ("measurement_noise_approx", "sigma_w = 0")):
                sub = [r for r in an if r["analytic_kind"] == kind and r["analytic_sigma_E_m"] > 0]
                if sub:
                    ratios = [r["sigma_E_m"] / r["analytic_sigma_E_m"] for r in sub]
                    gains_run = ", ".join(f"{k:g}" for k in sorted({r["K"] for r in sub}))
                    out.append(
                        f"- {label}: ours / analytic from {min(ratios):.3f} to {max(ratios):.3f} "
                        f"over {len(sub)} cells (K = {gains_run})."
                    )
            out.append(_verdict(inside, len(sel), "basic"))
            out.append("")
        else:
            ratio = [r["published_sigma_E_m"] / r["sigma_E_m"] for r in sel if r["sigma_E_m"] > 0]
            out.append(_verdict(inside, len(sel), "extended"))
            basic = {(r["sigma_alpha_deg"], r["sigma_w_mps"]): r["sigma_E_m"] for r in rows
                     if r["model"] == "basic" and r["K"] == 1.0}  # fmt: skip
            vs = [r["sigma_E_m"] / basic[(r["sigma_alpha_deg"], r["sigma_w_mps"])] for r in sel
                  if basic.get((r["sigma_alpha_deg"], r["sigma_w_mps"]), 0) > 0]  # fmt: skip
            if ratio:
                out.append(f"- Published / ours ranges from {min(ratio):.2f} to {max(ratio):.2f}. We report the "
                           "equations' result (docs/models.md 3.2) and do not tune the model to the published column.")  # fmt: skip
            if vs:
                out.append(f"- Our extended / our basic model, cell by cell: {min(vs):.2f} to {max(vs):.2f} (the 26.6 s "
                           "filter lag is short beside a control time constant of thousands of seconds).")  # fmt: skip
            out += [
                "- Our 2-D extended model saturates the horizontal speed's magnitude and takes "
                "the dive rate from it; the thesis model is 1-D. Early in the descent, where "
                "saturation acts, this differs slightly from two independent 1-D models.",
                "",
            ]
    gains = sorted({r["K"] for r in rows})
    if len(gains) > 1 or gains != [1.0]:
        out += ["## All gains (ours)", "", "| model | K | sigma_alpha | sigma_w | sigma_E [95 % CI] | analytic |", "|---|---|---|---|---|---|"]
        for r in rows:
            an = "" if math.isnan(r["analytic_sigma_E_m"]) else f"{r['analytic_sigma_E_m']:.3f}"
            out.append(
                f"| {r['model']} | {r['K']:g} | {r['sigma_alpha_deg']:.1f} | {r['sigma_w_mps']:.2f} | "
                f"{r['sigma_E_m']:.3f} [{r['ci95_low_m']:.3f}, {r['ci95_high_m']:.3f}] | {an} |"
            )
        out.append("")
    return "\n".join(out)
