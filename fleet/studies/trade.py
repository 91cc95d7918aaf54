"""The concept trade study (``fleet trade``): every concept on the same seas and seeds, the quantitative Table 2.1.

A trade file (:mod:`fleet.scenario.trade_schema`) lists concept scenarios
and seas. Each (concept, sea) is a sweep cell (:mod:`fleet.studies.sweep`): the
concept's scenario with the sea laid over it, the trade's trials and seed,
cached by its content in ``DIR/cells/`` (so an interrupted trade resumes and
an edited one reruns only what changed), on the local pool or Dask. Every
cell draws the same streams, keyed by (seed, block, subsystem): common random
numbers across concepts and seas.

Outputs: ``DIR/trade.parquet`` (one row per concept x sea, :data:`COLUMNS`),
``DIR/report.md`` (the table per sea with 95 % intervals, the ranking per
criterion, the recommendation and what would change it: every verdict is
computed from the table), and figures (``trade_scatter.png``,
``trade_bars.png``, ``trade_ranking.png``, ``trade_adaptive.png``).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fleet.metrics.scoring import poisson_ci
from fleet.scenario import Scenario, validate_data
from fleet.scenario.compose import Composed, _absolute_files, named_file, overlay, read_composed
from fleet.scenario.trade_schema import Trade
from fleet.scenario.yamlio import InputError, apply_overrides, locate, read_yaml
from fleet.studies.sweep import Cell, CellProgress, cell_key, run_cells
from fleet.studies.trade_explain import caveats, explain_flip, figures_of, legged_twin

#: The sea's current replaces the concept's whole current block (kinds that are not the sea's must not leak in).
SEA_REPLACES = frozenset({("ocean", "current")})
#: Landings kept per cell for the scatter plots.
SAMPLE = 400

#: trade.parquet's columns (intervals are 2-lists: [low, high], 95 %).
COLUMNS = (
    "concept", "sea", "trials", "landers", "sigma_e_m", "sigma_e_ci95_m", "spread_m", "bias_m", "radial_rmse_m",
    "cep95_m", "p_within_5m", "p_within_5m_ci95", "p_within_50m", "p_within_50m_ci95", "knowledge_rmse_m",
    "knowledge_rmse_ci95_m", "neighbour_spacing_rmse_m", "neighbour_spacing_rmse_ci95_m", "ship_hours_per_lander",
    "ship_hours_per_lander_ci95", "landers_per_ship_day", "landers_per_ship_day_ci95", "p_placed_within_tolerance",
    "placed_fraction", "placed_fraction_ci95", "placed_targets", "ship_hours", "mean_attempts", "collisions_per_100_drops", "collisions_per_100_drops_ci95", "p_upright", "p_upright_ci95",
    "mean_impact_energy_j", "cost_per_lander_usd", "cost_per_lander_usd_ci95", "cost_index", "cost_index_ci95",
    "cost_per_placed_lander_usd", "row_placements", "target_slope_median_deg", "target_slope_p90_deg",
    "landing_slope_median_deg", "landing_slope_p90_deg", "tolerance_m", "cell_id",
)  # fmt: skip


@dataclass(frozen=True)
class TradeCell:
    concept: str
    sea: str
    cell: Cell


def load_trade(path: str | Path, overrides: list[str] | None = None) -> Trade:
    """Read, override and validate a trade file (one-line :class:`InputError` on bad input)."""
    data, lines = read_yaml(path)
    data, touched = apply_overrides(data, overrides, str(path))
    return validate_data(Trade, data, str(path), lines, touched)


def build_trade_cells(trade: Trade, path: str | Path) -> list[TradeCell]:
    """Every (concept, sea) cell's validated scenario; errors name the file (trade, concept or sea) and field."""
    path = Path(path)
    _, lines = read_yaml(path)
    seas: list[tuple[str, Composed]] = []
    for i, sea in enumerate(trade.seas):
        seas.append((Path(sea).stem, _read(path, sea, ("seas", i), lines, sea=True)))
    cells = []
    for i, entry in enumerate(trade.entries):
        loc = ("concepts", i) if isinstance(trade.concepts[i], str) else ("concepts", i, "file")
        concept = _read(path, entry.file, loc, lines)
        for sea_name, sea in seas:
            merged = overlay(concept, sea, replace=SEA_REPLACES)
            data, touched = apply_overrides(merged.data, {**trade.set, **entry.set}, str(path))
            data["trials"], data["seed"] = trade.trials, trade.seed
            top = str((path.parent / entry.file).resolve())
            try:
                sc = validate_data(Scenario, data, top, merged.lines, touched, base_dir=Path(top).parent,
                                   files=merged.files)  # fmt: skip
            except InputError as err:
                raise InputError(err.source, err.line, err.field,
                                 f"{err.message} (trade {path.name}: concept {entry.name} on sea {sea_name})") from None  # fmt: skip
            key = cell_key(sc, trade.trials, trade.seed)
            values = {"concept": entry.name, "sea": sea_name}
            cells.append(TradeCell(entry.name, sea_name, Cell(len(cells), values, sc, key)))
    tolerances = {c.cell.scenario.scoring.tolerance_m for c in cells}
    if len(tolerances) > 1:
        raise InputError(str(path), locate(("concepts",), lines), "concepts", "every concept must score with the "
                         f"same scoring.tolerance_m (the recommendation's criterion), got {sorted(tolerances)}")  # fmt: skip
    from fleet.studies.worlds import check_uncertain_values

    check_uncertain_values(trade, path, cells)  # every uncertain assumption's extremes, in every cell it applies to
    return cells


def _read(trade_path: Path, name: str, loc: tuple, lines: dict, sea: bool = False) -> Composed:
    file = named_file(trade_path.parent, name, str(trade_path), locate(loc, lines), ".".join(map(str, loc)))
    out = read_composed(file)
    if not isinstance(out.data, dict):
        raise InputError(str(file), 1, "(root)", "expected a mapping at the top level")
    if sea:
        extra = sorted(k for k in out.data if k not in ("ocean", "schema_version"))
        if extra:
            raise InputError(str(file), out.lines.get((extra[0],)), extra[0],
                             "a sea holds only `ocean` (the vehicles, navigation and plan are the concept's)")  # fmt: skip
        _absolute_files(out.data, file.parent)
    return out


def run_trade(trade: Trade, path: str | Path, out_dir: str | Path, workers: int = 1, scheduler: str | None = None,
              progress: CellProgress | None = None, lead: list[str] = ()) -> dict[str, Path]:  # fmt: skip
    """Run (or resume) every cell; write the table, the report (``lead``: its first section, the robustness of
    :mod:`fleet.studies.worlds`) and the figures; return their paths."""
    out = Path(out_dir)
    cells = build_trade_cells(trade, path)
    summaries = run_cells([c.cell for c in cells], out / "cells", workers, scheduler, progress, sample=SAMPLE)
    table = trade_table(trade, cells, summaries)
    paths = {"table": out / "trade.parquet", "report": out / "report.md"}
    tmp = paths["table"].with_suffix(".parquet.tmp")
    table.to_parquet(tmp, index=False)
    os.replace(tmp, paths["table"])
    from fleet.io import trade_plots

    paths.update(trade_plots.write_all(table, cells, summaries, out))
    text = report(trade, table, cells, summaries, {k: v.name for k, v in paths.items() if k.startswith("fig")}, lead)
    tmp = paths["report"].with_suffix(".md.tmp")
    tmp.write_text(text)
    os.replace(tmp, paths["report"])
    return paths


def trade_table(trade: Trade, cells: list[TradeCell], summaries: list[dict]):
    """One row per concept x sea (:data:`COLUMNS`)."""
    import pandas as pd

    rows = [_row(c, s) for c, s in zip(cells, summaries, strict=True)]
    frame = pd.DataFrame(rows, columns=list(COLUMNS))
    ref = trade.reference_name
    for sea in frame["sea"].unique():
        here = frame["sea"] == sea
        base = frame.loc[here & (frame["concept"] == ref), "cost_per_lander_usd"]
        unit = float(base.iloc[0]) if len(base) else math.nan
        frame.loc[here, "cost_index"] = frame.loc[here, "cost_per_lander_usd"] / unit
        frame.loc[here, "cost_index_ci95"] = pd.Series(
            [[lo / unit, hi / unit] for lo, hi in frame.loc[here, "cost_per_lander_usd_ci95"]],
            index=frame.index[here], dtype=object)  # fmt: skip
    frame.attrs["trade"] = trade.name
    return frame


def _row(c: TradeCell, s: dict) -> dict[str, Any]:
    sc = c.cell.scenario
    ops = s["operations"]
    arr = s.get("array", {})
    drops = sc.vehicles_per_trial * s["trials"]
    contacts = int(round(s["collisions_per_trial"] * s["trials"]))
    lo, hi = poisson_ci(contacts)
    kept = s["trials"] * (sc.vehicles_per_trial // sc.deployment.per_target)
    upright = int(round(s["p_upright"] * s["trials"] * sc.vehicles_per_trial)) if s["p_upright"] is not None else 0
    from fleet.metrics.scoring import wilson

    nan2 = [math.nan, math.nan]
    placed = ops["p_placed_within_tolerance"]
    return {
        "concept": c.concept, "sea": c.sea, "trials": s["trials"], "landers": kept,
        "sigma_e_m": _f(s["sigma_e_m"]), "sigma_e_ci95_m": _pair(s["sigma_e_ci95_m"]),
        "spread_m": _f(s["spread_m"]), "bias_m": _f(s["bias_m"]), "radial_rmse_m": _f(s["radial_rmse_m"]),
        "cep95_m": _f(s["cep95_m"]),
        "p_within_5m": _f(s.get("p_within_5m")), "p_within_5m_ci95": _pair(s.get("p_within_5m_ci95", nan2)),
        "p_within_50m": _f(s.get("p_within_50m")), "p_within_50m_ci95": _pair(s.get("p_within_50m_ci95", nan2)),
        "knowledge_rmse_m": _f(s["knowledge_rmse_m"]), "knowledge_rmse_ci95_m": _pair(s["knowledge_rmse_ci95_m"]),
        "neighbour_spacing_rmse_m": _f(arr.get("neighbour_spacing_rmse_m")),
        "neighbour_spacing_rmse_ci95_m": _pair(arr.get("neighbour_spacing_rmse_ci95_m", nan2)),
        "ship_hours_per_lander": ops["ship_hours_per_lander"],
        "ship_hours_per_lander_ci95": _pair(ops["ship_hours_per_lander_ci95"]),
        "landers_per_ship_day": ops["landers_per_ship_day"],
        "landers_per_ship_day_ci95": _pair(ops["landers_per_ship_day_ci95"]),
        "p_placed_within_tolerance": placed, "placed_fraction": ops["placed_fraction"],
        "placed_fraction_ci95": _pair(ops["placed_fraction_ci95"]), "placed_targets": ops["placed_targets"],
        "ship_hours": ops["ship_hours"], "mean_attempts": ops["mean_attempts"],
        "collisions_per_100_drops": 100.0 * contacts / drops,
        "collisions_per_100_drops_ci95": [100.0 * lo / drops, 100.0 * hi / drops],
        "p_upright": _f(s["p_upright"]),
        "p_upright_ci95": list(wilson(upright, s["trials"] * sc.vehicles_per_trial)),
        "mean_impact_energy_j": _f(s["mean_impact_energy_j"]),
        "cost_per_lander_usd": ops["cost_per_lander_usd"],
        "cost_per_lander_usd_ci95": _pair(ops["cost_per_lander_usd_ci95"]),
        "cost_index": math.nan, "cost_index_ci95": nan2,
        "cost_per_placed_lander_usd": ops["cost_per_lander_usd"] / placed if placed > 0 else math.inf,
        "row_placements": s["row_placements"],
        "target_slope_median_deg": s["target_slope_deg"]["median"], "target_slope_p90_deg": s["target_slope_deg"]["p90"],
        "landing_slope_median_deg": s["landing_slope_deg"]["median"],
        "landing_slope_p90_deg": s["landing_slope_deg"]["p90"],
        "tolerance_m": sc.scoring.tolerance_m, "cell_id": c.cell.key,
    }  # fmt: skip


def _f(v) -> float:
    return math.nan if v is None else float(v)


def _pair(v) -> list[float]:
    return [_f(v[0]), _f(v[1])]


# -- the report ------------------------------------------------------------------------------------------------

#: Criteria of the ranking: (column, interval column or None, label, lower is better).
CRITERIA = (
    ("radial_rmse_m", None, "RMS landing error incl. bias (m)", True),
    ("p_within_5m", "p_within_5m_ci95", "P(within 5 m)", False),
    ("knowledge_rmse_m", "knowledge_rmse_ci95_m", "knowledge error, estimate vs truth (m)", True),
    ("neighbour_spacing_rmse_m", "neighbour_spacing_rmse_ci95_m", "neighbour spacing RMSE (m)", True),
    ("ship_hours_per_lander", "ship_hours_per_lander_ci95", "ship hours per lander", True),
    ("collisions_per_100_drops", "collisions_per_100_drops_ci95", "contacts per 100 drops", True),
    ("p_upright", "p_upright_ci95", "P(upright)", False),
    ("mean_impact_energy_j", None, "impact energy (J)", True),
    ("cost_per_placed_lander_usd", None, "cost per lander placed within tolerance (USD)", True),
)


def _fmt(v: float, digits: int = 3) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "n/a"
    if isinstance(v, float) and math.isinf(v):
        return "never"
    a = abs(v)
    if a >= 1000:
        return f"{v:,.0f}"
    if a >= 100:
        return f"{v:.0f}"
    return f"{v:.{digits}g}"


def _ci(v: float, ci) -> str:
    if ci is None or any(x is None or math.isnan(x) for x in ci):
        return _fmt(v)
    return f"{_fmt(v)} [{_fmt(ci[0])}, {_fmt(ci[1])}]"


def ranking(frame, column: str, interval: str | None, lower: bool) -> tuple[list[str], list[tuple[str, str]]]:
    """Concepts best first by ``column`` (those without a value last, left out), and the neighbouring pairs
    whose 95 % intervals overlap (not separated by this trade's trials)."""
    rows = frame[frame[column].notna() & (frame[column].abs() < math.inf)].sort_values(column, ascending=lower)
    order = list(rows["concept"])
    ties = []
    values = list(rows[column])
    cis = list(rows[interval]) if interval is not None else [None] * len(order)
    for a in range(len(order) - 1):
        if _same(values[a], values[a + 1]):
            ties.append((order[a], order[a + 1]))
        elif cis[a] is not None:
            (lo_a, hi_a), (lo_b, hi_b) = cis[a], cis[a + 1]
            if not any(math.isnan(x) for x in (lo_a, hi_a, lo_b, hi_b)) and lo_b <= hi_a and lo_a <= hi_b:
                ties.append((order[a], order[a + 1]))
    return order, ties


#: Values this close (relative) are the same number: concepts that change nothing the criterion sees.
SAME = 1e-6


def _same(a: float, b: float) -> bool:
    return abs(a - b) <= SAME * max(abs(a), abs(b), 1e-300)


def _eligible(frame):
    """Concepts that placed at least :data:`MIN_PLACED` targets within tolerance (their cost means something)."""
    return frame[(frame["placed_targets"] >= MIN_PLACED) & (frame["cost_per_placed_lander_usd"] < math.inf)]


def _ranked(frame, column: str) -> list[str]:
    """Eligible concepts, best (lowest ``column``) first, as groups of those with the same value."""
    rows = _eligible(frame)
    return _tie_groups(sorted(zip(rows[column], rows["concept"], strict=True)))


def _tie_groups(pairs: list[tuple[float, str]]) -> list[list[str]]:
    """Sorted (value, name) pairs grouped where the values are the same."""
    groups: list[list[str]] = []
    last = None
    for value, name in pairs:
        if groups and _same(value, last):
            groups[-1].append(name)
        else:
            groups.append([name])
            last = value
    return groups


def _label(group: list[str] | None) -> str | None:
    """``A``, or ``A (tied with B, C)``."""
    if not group:
        return None
    return group[0] + (f" (tied with {', '.join(group[1:])})" if len(group) > 1 else "")


def _changed(old: list[str] | None, new: list[str] | None) -> bool:
    """Whether a best concept (a tie group, or None: undecided) changed: no concept is best in both."""
    if old is None or new is None:
        return (old is None) != (new is None)
    return not set(old) & set(new)


def report(trade: Trade, frame, cells: list[TradeCell], summaries: list[dict], figures: dict[str, str],
           lead: list[str] = ()) -> str:  # fmt: skip
    """report.md: ``lead`` (a first section), the table per sea, rankings, the recommendation and its
    sensitivity, adaptive aiming."""
    seas = list(dict.fromkeys(frame["sea"]))
    tol = float(frame["tolerance_m"].iloc[0])
    lines = [f"# Trade study: {trade.name}", "",
             f"{trade.description}".strip(), "",
             f"Every concept on every sea, {trade.trials} trials per cell, seed {trade.seed} for all (common random "
             "numbers). Intervals are 95 %: chi-square for sigma_E and the knowledge error, Wilson for "
             "probabilities, Student t over trials for spacing, ship time and cost, Garwood (Poisson) for contacts. "
             f"Placement tolerance {tol:g} m (`scoring.tolerance_m`); cost index: cost per lander relative to "
             f"{trade.reference_name} on the same sea. Columns are defined in docs/concepts.md.", ""]  # fmt: skip
    lines += list(lead)
    for sea in seas:
        part = frame[frame["sea"] == sea]
        lines += [f"## Sea: {sea}", "",
                  "| concept | sigma_E (m) | bias (m) | RMS error (m) | P(<= 5 m) | P(<= 50 m) | knowledge (m) | "
                  "spacing RMSE (m) | placed fraction | ship h / lander | landers / ship-day | contacts / 100 drops | "
                  "P(upright) | impact energy (J) | cost index |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
        for _, r in part.iterrows():
            lines.append("| " + " | ".join([
                r["concept"], _ci(r["sigma_e_m"], r["sigma_e_ci95_m"]), _fmt(r["bias_m"]), _fmt(r["radial_rmse_m"]),
                _ci(r["p_within_5m"], r["p_within_5m_ci95"]), _ci(r["p_within_50m"], r["p_within_50m_ci95"]),
                _ci(r["knowledge_rmse_m"], r["knowledge_rmse_ci95_m"]),
                _ci(r["neighbour_spacing_rmse_m"], r["neighbour_spacing_rmse_ci95_m"]),
                _ci(r["placed_fraction"], r["placed_fraction_ci95"]),
                _ci(r["ship_hours_per_lander"], r["ship_hours_per_lander_ci95"]),
                _ci(r["landers_per_ship_day"], r["landers_per_ship_day_ci95"]),
                _ci(r["collisions_per_100_drops"], r["collisions_per_100_drops_ci95"]),
                _ci(r["p_upright"], r["p_upright_ci95"]), _fmt(r["mean_impact_energy_j"]),
                _ci(r["cost_index"], r["cost_index_ci95"])]) + " |")  # fmt: skip
        lines += ["", f"Ranking on {sea} (best first; `~` joins neighbours whose intervals overlap):", ""]
        for column, interval, label, lower in CRITERIA:
            costed = column == "cost_per_placed_lander_usd"
            # a cost per placed lander ranks only concepts that placed enough to rank: the rest are listed apart
            order, ties = ranking(_eligible(part) if costed else part, column, interval, lower)
            if not order and not costed:
                continue
            tied = set(ties)
            text = order[0] if order else f"no concept placed {MIN_PLACED} or more targets within tolerance"
            for a, b in zip(order, order[1:], strict=False):
                text += (" ~ " if (a, b) in tied else " > ") + b
            never = [c for c, v in zip(part["concept"], part[column], strict=True) if v == math.inf]
            if never:
                text += f"; none placed: {', '.join(never)}"
            if costed:
                few = sorted(set(part["concept"]) - set(order) - set(never))
                if few:
                    text += f" (fewer than {MIN_PLACED} placed, not rankable: {', '.join(few)})"
            lines.append(f"- {label}: {text}")
        lines.append("")
    lines += _recommendation(trade, frame, seas, summaries, cells, tol)
    lines += _adaptive(cells, summaries)
    if figures:
        lines += ["## Figures", ""] + [f"![{name}]({name})" for name in figures.values()] + [""]
    return "\n".join(lines) + "\n"


#: P(upright) below which the report names the cheapest concept that lands upright.
UPRIGHT_NEED = 0.9
#: Fewest targets placed within tolerance for a concept's cost per placed lander to count in the recommendation.
MIN_PLACED = 10


def _recommendation(trade, frame, seas, summaries, cells, tol) -> list[str]:
    crit = "cost_per_placed_lander_usd"
    lines = ["## Recommendation", "",
             f"Criterion: the cost of one lander placed within {tol:g} m (ship days at the stated day rate, "
             "expendables, recoveries and retries included; `cost_per_placed_lander_usd`), among concepts that "
             f"placed at least {MIN_PLACED} targets within it (fewer cannot be ranked)."]  # fmt: skip
    best: dict[str, list[str] | None] = {}
    for sea in seas:
        part = frame[frame["sea"] == sea]
        ranked = _ranked(part, crit)
        if not ranked:
            best[sea] = None
            lines.append(f"- {sea}: undecided: no concept placed {MIN_PLACED} or more targets within {tol:g} m.")
            continue
        b = ranked[0][0]
        best[sea] = ranked[0]
        row = part[part["concept"] == b].iloc[0]
        placed = int(row["placed_targets"])
        nxt = ""
        if len(ranked) > 1:
            nxt = (f"; next {_label(ranked[1])} at "
                   f"{_fmt(float(part.loc[part['concept'] == ranked[1][0], crit].iloc[0]))} USD")  # fmt: skip
        lines.append(f"- {sea}: **{_label(ranked[0])}**, {_fmt(row[crit])} USD per placed lander (placed within {tol:g} m "
                     f"after retries: {placed} of {row['landers']} targets){nxt}.")  # fmt: skip
    winners = {_label(b) for b in best.values() if b is not None}
    if len(winners) == 1 and all(b is not None for b in best.values()):
        lines.append(f"\nThe recommendation, **{winners.pop()}**, is the same on every sea of this trade.")
    elif winners:
        lines.append("\nThe sea changes the recommendation: "
                     + ", ".join(f"{s}: {_label(b) or 'undecided'}" for s, b in best.items()) + ".")  # fmt: skip
        lines += _sea_flips(best, cells, summaries)
    # landing upright is the study's other requirement: the criterion counts placement only
    legged = {c.concept for c in cells if all(g.body.kind == "lander_legs" for g in c.cell.scenario.fleet.values())}
    for sea in seas:
        if best[sea] is None:
            continue
        b = best[sea][0]
        part = frame[frame["sea"] == sea]
        up = float(part.loc[part["concept"] == b, "p_upright"].iloc[0])
        if up < UPRIGHT_NEED:
            ok = _eligible(part)
            ok = ok[ok["p_upright"] >= UPRIGHT_NEED]
            alt = _ranked(ok, crit) if len(ok) else []
            if alt:
                a = ok[ok["concept"] == alt[0][0]].iloc[0]
                text = (f"the cheapest concept that does is {_label(alt[0])} at {_fmt(a[crit])} USD per placed lander "
                        f"(P(upright) {_fmt(a['p_upright'])}).")  # fmt: skip
            else:
                text = f"no concept that does placed {MIN_PLACED} or more targets within {tol:g} m."
            hint = "" if b in legged else " Legs on the recommended body would be the next concept to simulate."
            twin = legged_twin(b, cells)
            if twin is not None:
                t = part[part["concept"] == twin].iloc[0]
                cost = (f"{_fmt(t[crit])} USD per placed lander" if t["placed_targets"] >= MIN_PLACED
                        else f"fewer than {MIN_PLACED} targets placed")  # fmt: skip
                hint = f" Its legged twin, {twin}, lands upright with P = {_fmt(t['p_upright'])} ({cost})."
                if alt and twin in alt[0]:  # the cheapest upright concept is the twin: named once
                    hint = " That concept is its legged twin."
            lines.append(f"On {sea}, {b} lands upright with P = {_fmt(up)}; if the survey needs landers upright "
                         f"(P >= {UPRIGHT_NEED:g}), {text}{hint}")  # fmt: skip
    # the tolerance: the same criterion at every radius every cell reports
    radii = set.intersection(*(set(s.get("operations_by_radius", {})) for s in summaries)) if summaries else set()
    for r in sorted(radii, key=float):
        if float(r) == tol:
            continue
        alt: dict[str, list[str] | None] = {}
        for sea in seas:
            rows = [(c.concept, s["operations_by_radius"][r]) for c, s in zip(cells, summaries, strict=True)
                    if c.sea == sea]  # fmt: skip
            costs = [(o["cost_per_lander_usd"] / o["p_placed_within_tolerance"], name) for name, o in rows
                     if o["placed_targets"] >= MIN_PLACED]
            groups = _tie_groups(sorted(costs))
            alt[sea] = groups[0] if groups else None
        changed = [s for s in seas if _changed(best[s], alt[s])]
        if changed:
            lines.append(f"With a {float(r):g} m tolerance instead, the best concept becomes "
                         + ", ".join(f"{_label(alt[s]) or 'undecided'} on {s}" for s in changed)
                         + ": the tolerance is an assumption that changes the recommendation.")  # fmt: skip
            lines += _tolerance_flips(r, tol, changed, best, alt, cells, summaries)
        else:
            lines.append(f"With a {float(r):g} m tolerance the recommendation is unchanged on every sea.")
    lines += ["", "Assumptions (each stated in its concept or site file, with its source): the ship's day rate "
              "and deck, survey and recovery times (`operations`, `deployment.retry`); each body's dive rate, sway "
              f"and mass; the navigation ({_navigation(cells)}); the "
              "glider's command is known to the ship's tracking filter; a retry flies later in the same trial's "
              "sea, with the same USBL misalignment (fleet.engine.attempts).", ""]  # fmt: skip
    return lines + caveats(cells, frame)


def _navigation(cells: list[TradeCell]) -> str:
    """Which concepts fly on which fixes: the study's idealised ``thesis_hold``, or each other timing."""
    by: dict[str, list[str]] = {}
    for c in cells:
        names = by.setdefault(c.cell.scenario.navigation.timing, [])
        if c.concept not in names:
            names.append(c.concept)
    what = {"thesis_hold": "the study's idealised per-body fixes, `thesis_hold`",
            "one_way": "one-way travel time on the ship's transducer, with drifting clocks",
            "two_way": "two-way ranging on the ship's transducer"}  # fmt: skip
    parts = (f"{', '.join(n)}: {what.get(timing, f'`{timing}`')}" for timing, n in by.items())
    return "; ".join(parts)


def _sea_flips(best, cells, summaries) -> list[str]:
    """For each sea whose best concept differs from the first decided sea's: why (explain_flip)."""
    decided = [(s, b[0]) for s, b in best.items() if b is not None]
    if not decided:
        return []
    figs = {(c.concept, c.sea): figures_of(s["operations"], s) for c, s in zip(cells, summaries, strict=True)}
    s0, a = decided[0]
    return [f"- {explain_flip(a, b, f'on {s0}', f'on {s}', {(n, f'on {w}'): f for (n, w), f in figs.items()})}"
            for s, b in decided[1:] if b != a]  # fmt: skip


def _tolerance_flips(r, tol, changed, best, alt, cells, summaries) -> list[str]:
    """For each sea whose best concept the report radius ``r`` changes: why (explain_flip)."""
    out = []
    for sea in changed:
        if best[sea] is None or alt[sea] is None:
            continue
        at, at_r = f"at {tol:g} m", f"at {float(r):g} m"
        figs = {}
        for c, s in zip(cells, summaries, strict=True):
            if c.sea == sea:
                figs[(c.concept, at)] = figures_of(s["operations"])
                figs[(c.concept, at_r)] = figures_of(s["operations_by_radius"][r])
        out.append(f"- On {sea}: {explain_flip(best[sea][0], alt[sea][0], at, at_r, figs)}")
    return out


def adaptive_pairs(cells: list[TradeCell]) -> list[tuple[str, str]]:
    """(variant, concept) for every ``<concept>+adaptive`` variant of the trade, in order."""
    return list(dict.fromkeys((c.concept, c.concept.removesuffix("+adaptive")) for c in cells
                              if c.concept.endswith("+adaptive")))  # fmt: skip


def _adaptive(cells, summaries) -> list[str]:
    by = {(c.concept, c.sea): s for c, s in zip(cells, summaries, strict=True)}
    pairs = adaptive_pairs(cells)
    if not pairs:
        return []
    rows = len(by[next(iter(by))].get("error_by_drop_m", [])) or 2
    half = rows // 2
    lines = ["## Adaptive aiming", "",
             f"Mean landing error (m, 95 % interval over trials) of the first and second half of each row (drops "
             f"1-{half} and {half + 1}-{rows} of a row of {rows}), with "
             "`deployment.release: adaptive` and without it. The verdict column compares the second half with "
             "adaptive aiming against its own first half and against the same drops without it; 'lower' only "
             "where the 95 % intervals do not overlap.", "",
             "| concept | sea | first half, adaptive | second half, adaptive | second half, without | reduction vs "
             "first half | verdict |", "|---|---|---|---|---|---|---|"]  # fmt: skip
    seas = list(dict.fromkeys(sea for _, sea in by))
    for adaptive, plain in pairs:
        for sea in seas:
            a, p = by.get((adaptive, sea)), by.get((plain, sea))
            if a is None or p is None or not a.get("error_drop_halves_m"):
                continue
            f, s2 = a["error_drop_halves_m"]["first"], a["error_drop_halves_m"]["second"]
            w = p["error_drop_halves_m"]["second"]
            cut = 1.0 - s2[0] / f[0] if f[0] else math.nan
            below_own = s2[2] < f[1]
            below_plain = s2[2] < w[1]
            above_plain = s2[1] > w[2]
            verdict = ("lower than both" if below_own and below_plain else
                       "lower than its first half only" if below_own else
                       "lower than without only" if below_plain else
                       "higher than without" if above_plain else "not distinguishable from without")  # fmt: skip
            lines.append(f"| {plain} | {sea} | {_ci(f[0], f[1:])} | {_ci(s2[0], s2[1:])} | {_ci(w[0], w[1:])} | "
                         f"{100 * cut:.0f} % | {verdict} |")  # fmt: skip
    return lines + [""]
