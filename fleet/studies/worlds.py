"""Plausible worlds of a trade (``fleet trade TRADE --worlds N``): the design, the cells, the table.

A world is one draw of every uncertain assumption of the trade file
(:mod:`fleet.scenario.robust_schema`). The N worlds are a scrambled Sobol'
sequence (or a Latin hypercube) in the unit cube, one axis per assumption,
seeded by the trade's seed, each coordinate taken through its distribution's
inverse CDF. A Sobol' design's first N points are the same for every N, so
``--worlds 16`` after ``--worlds 8`` reuses the first eight worlds' cells.

Each world runs every concept on every sea: the trade's cell (concept, sea,
``set``) with the world's values set (or scaling the concept's own,
``apply: scale``) at their paths, ``trials_per_world`` trials, the world's
own seed for every concept and sea of the world (common random numbers
across concepts within a world; each world its own draws), and every
requirement's tolerance among the reported radii. World cells are sweep cells
(:mod:`fleet.studies.sweep`): cached by content in ``DIR/cells/``, resumable,
on the process pool or Dask.

``robustness.parquet`` (:func:`world_table`): one row per world x concept x
sea with the world's drawn values and the cell's figures.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from fleet.scenario import Scenario, validate_data
from fleet.scenario.robust_schema import Uncertain
from fleet.scenario.trade_schema import Trade
from fleet.scenario.yamlio import InputError, locate, read_yaml
from fleet.studies.sweep import Cell, CellProgress, cell_key, run_cells, with_keys
from fleet.studies.trade import TradeCell

#: Tags of the trade's seed for the worlds' design and for each world's own seed (fixed forever: changing one
#: changes every world).
DESIGN_TAG, WORLD_TAG = 0x574F524C, 0x53454544


def requirements(trade: Trade, cells: list[TradeCell]) -> list[float]:
    """The tolerances (m) the robustness is reported at, the leading one first."""
    if trade.requirements is not None:
        return list(dict.fromkeys(float(r) for r in trade.requirements.tolerance_m))
    return [float(cells[0].cell.scenario.scoring.tolerance_m)]


def design(trade: Trade, n: int) -> np.ndarray:
    """(n, assumptions) positions in (0, 1): the worlds' draws before their distributions."""
    from scipy.stats import qmc

    d = len(trade.uncertain)
    rng = np.random.default_rng(np.random.SeedSequence([trade.seed, DESIGN_TAG]))
    kind = qmc.Sobol if trade.design == "sobol" else qmc.LatinHypercube
    extra = {"scramble": True} if trade.design == "sobol" else {}
    try:
        engine = kind(d, rng=rng, **extra)
    except TypeError:  # scipy before 1.15 names it seed
        engine = kind(d, seed=rng, **extra)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # Sobol' balance needs n a power of 2: stated in the report
        return np.asarray(engine.random(n), dtype=float)


def world_values(trade: Trade, u: np.ndarray) -> dict[str, np.ndarray]:
    """Each assumption's drawn value per world (n,), by its label."""
    return {e.label: e.quantile(u[:, j]) for j, e in enumerate(trade.uncertain)}


def world_seed(seed: int, world: int) -> int:
    """World ``world``'s seed: every concept and sea of the world draws from it."""
    return int(np.random.SeedSequence([seed, WORLD_TAG, world]).generate_state(1, dtype=np.uint32)[0])


def _applies(entry: Uncertain, concept: str) -> bool:
    return entry.applies_to is None or concept in entry.applies_to


def _set_value(data: dict, entry: Uncertain, value, concept: str) -> None:
    """Set (or scale by) ``value`` at every path of ``entry`` in a scenario's plain data, in place. Raises
    ValueError with a readable reason when the concept has no such key."""
    for path in entry.paths:
        parts = path.split(".")
        nodes = [data]
        for n, part in enumerate(parts[:-1]):
            nxt = []
            for node in nodes:
                if part == "*" and isinstance(node, dict):
                    nxt += [v for v in node.values() if isinstance(v, dict)]
                elif isinstance(node, dict) and isinstance(node.get(part), dict):
                    nxt.append(node[part])
            if not nxt:
                raise ValueError(f"concept {concept} has no {'.'.join(parts[: n + 1])} (use * or applies_to)")
            nodes = nxt
        for node in nodes:
            last = parts[-1]
            keys = list(node) if last == "*" else [last]
            for key in keys:
                if entry.apply == "set":
                    node[key] = value
                    continue
                own = node.get(key)
                if isinstance(own, list) and all(isinstance(x, (int, float)) for x in own):
                    node[key] = [float(x) * float(value) for x in own]
                elif isinstance(own, (int, float)) and not isinstance(own, bool):
                    node[key] = float(own) * float(value)
                else:
                    raise ValueError(f"concept {concept} has no number at {path} to scale (it is {own!r})")


def _plain(value):
    """A drawn value as YAML would give it (numpy scalars to Python)."""
    if isinstance(value, np.generic):
        return value.item()
    return value


def world_scenario(trade: Trade, base: Scenario, concept: str, values: dict[str, Any], overrides: dict[str, Any],
                   source: str, lines: dict, where: str) -> Scenario:  # fmt: skip
    """The cell of ``concept`` (its scenario ``base``) in a world: the assumptions' ``values`` by label, then
    ``overrides`` (trials, seed, report radii). Bad values raise :class:`InputError` at the trade file's line of
    the assumption, naming the concept and sea (``where``)."""
    data = base.model_dump(mode="json")
    for i, entry in enumerate(trade.uncertain):
        if entry.label not in values or not _applies(entry, concept):
            continue
        loc = ("uncertain", i, "path")
        try:
            _set_value(data, entry, _plain(values[entry.label]), concept)
        except ValueError as err:
            raise InputError(source, locate(loc, lines), f"uncertain.{i}.path", str(err)) from None
    for key, value in overrides.items():
        node = data
        *head, last = key.split(".")
        for part in head:
            node = node[part]
        node[last] = value
    try:
        return validate_data(Scenario, data, source)
    except InputError as err:
        mine = [i for i, e in enumerate(trade.uncertain) if e.label in values and _applies(e, concept)]
        named = [i for i in mine if any(_matches(err.field, p) for p in trade.uncertain[i].paths)]
        loc = ("uncertain", (named or mine)[0], "path") if (named or len(mine) == 1) else ("uncertain",)
        shown = ", ".join(f"{k} = {_show(v)}" for k, v in values.items())
        raise InputError(source, locate(loc, lines), ".".join(map(str, loc)),
                         f"{err.field}: {err.message} ({shown}, for {where})") from None  # fmt: skip


def _matches(field: str, path: str) -> bool:
    """Whether the error's ``field`` lies at or under ``path`` (``*`` matching any key)."""
    f, p = field.split("."), path.split(".")
    return len(f) >= len(p) and all(b in ("*", a) for a, b in zip(f, p, strict=False))


def _show(v) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def check_uncertain_values(trade: Trade, path: str | Path, cells: list[TradeCell]) -> None:
    """Every assumption's extreme values (its support's ends, or each choice) against every cell it applies
    to, one assumption at a time: an error names the trade file's line of the assumption."""
    if not trade.uncertain:
        return
    _, lines = read_yaml(path)
    for c in cells:
        for entry in trade.uncertain:
            if not _applies(entry, c.concept):
                continue
            for value, how in entry.extremes():
                value = float(value) if entry.distribution != "choice" else value
                where = f"concept {c.concept} on sea {c.sea}; {how}"
                world_scenario(trade, c.cell.scenario, c.concept, {entry.label: value}, {}, str(path), lines, where)


def build_world_cells(trade: Trade, path: str | Path, nominal: list[TradeCell], worlds: int,
                      tolerances: list[float]) -> tuple[np.ndarray, list[TradeCell]]:  # fmt: skip
    """The design (worlds, assumptions) and every world's cells (world-major, then the trade's order); a
    cell's ``values`` are {world, concept, sea}."""
    u = design(trade, worlds)
    values = world_values(trade, u)
    _, lines = read_yaml(path)
    out = []
    for w in range(worlds):
        seed = world_seed(trade.seed, w)
        here = {k: v[w] for k, v in values.items()}
        for c in nominal:
            radii = sorted({*c.cell.scenario.scoring.report_radii_m, *tolerances})
            over = {"trials": trade.trials_per_world, "seed": seed, "scoring.report_radii_m": radii}
            sc = world_scenario(trade, c.cell.scenario, c.concept, here, over, str(path), lines,
                                f"world {w}: concept {c.concept} on sea {c.sea}")  # fmt: skip
            key = cell_key(sc, trade.trials_per_world, seed)
            cell = Cell(len(out), {"world": w, "concept": c.concept, "sea": c.sea}, sc, key)
            out.append(TradeCell(c.concept, c.sea, cell))
    return u, out


def run_worlds(cells: list[TradeCell], out: Path, workers: int = 1, scheduler: str | None = None,
               progress: CellProgress | None = None) -> list[dict]:  # fmt: skip
    """Run (or resume) the world cells in ``out/cells``; every cell's summary, in order."""
    return run_cells([c.cell for c in cells], out / "cells", workers, scheduler, progress)


def _cost(s: dict, r: float) -> tuple[float, float, float, float]:
    """(cost per placed lander, its standard error, placed fraction, cost per lander) at tolerance ``r``."""
    ops = s["operations_by_radius"][f"{r:g}"]
    p, cost = ops["p_placed_within_tolerance"], ops["cost_per_lander_usd"]
    lo, hi = ops["cost_per_lander_usd_ci95"]
    if p <= 0:
        return math.inf, math.nan, p, cost
    m = ops["targets_per_trial"] * s["trials"]  # targets deployed
    se_cost = (hi - lo) / (2 * 1.959963984540054) / cost if cost > 0 else 0.0
    se_p = math.sqrt(max(p * (1 - p), 0.0) / m) / p
    return cost / p, cost / p * math.hypot(se_cost, se_p), p, cost


def world_table(trade: Trade, u: np.ndarray, cells: list[TradeCell], summaries: list[dict],
                tolerances: list[float]):  # fmt: skip
    """robustness.parquet: one row per world x concept x sea (docs/robustness.md lists the columns)."""
    import pandas as pd

    values = world_values(trade, u)
    rows = []
    for c, s in zip(cells, summaries, strict=True):
        w = c.cell.values["world"]
        row: dict[str, Any] = {"world": w, "world_seed": c.cell.scenario.seed, "concept": c.concept, "sea": c.sea,
                               "trials": s["trials"]}  # fmt: skip
        row.update({k: _plain(v[w]) for k, v in values.items()})
        cost, se, placed, per_lander = _cost(s, tolerances[0])
        row.update({"tolerance_m": tolerances[0], "cost_per_placed_lander_usd": cost,
                    "cost_per_placed_lander_se_usd": se, "placed_fraction": placed,
                    "cost_per_lander_usd": per_lander,
                    "ship_hours_per_lander": s["operations_by_radius"][f"{tolerances[0]:g}"]["ship_hours_per_lander"],
                    "radial_rmse_m": _f(s.get("radial_rmse_m")), "p_upright": _f(s.get("p_upright"))})  # fmt: skip
        for r in tolerances[1:]:
            cost, se, placed, _ = _cost(s, r)
            row[f"cost_per_placed_lander_usd_at_{r:g}m"] = cost
            row[f"cost_per_placed_lander_se_usd_at_{r:g}m"] = se
            row[f"placed_fraction_at_{r:g}m"] = placed
        row["cell_id"] = c.cell.key
        rows.append(row)
    frame = pd.DataFrame(rows)
    frame.attrs["trade"] = trade.name
    return frame


def cost_column(tolerances: list[float], r: float) -> str:
    """robustness.parquet's cost column at requirement ``r``."""
    return "cost_per_placed_lander_usd" if r == tolerances[0] else f"cost_per_placed_lander_usd_at_{r:g}m"


def _f(v) -> float:
    return math.nan if v is None else float(v)


def analyse(trade: Trade, frame, u: np.ndarray, tolerances: list[float]) -> list:
    """A :class:`~fleet.studies.robustness.Decision` per sea (the trade's order) and requirement."""
    from fleet.studies.robustness import decide

    concepts = [e.name for e in trade.entries]
    seas = list(dict.fromkeys(frame["sea"]))
    out = []
    for i, sea in enumerate(seas):
        part = frame[frame["sea"] == sea]
        for j, r in enumerate(tolerances):
            col = cost_column(tolerances, r)
            se_col = "cost_per_placed_lander_se_usd" + ("" if j == 0 else f"_at_{r:g}m")
            cost = part.pivot(index="world", columns="concept", values=col)[concepts].to_numpy(dtype=float)
            se = part.pivot(index="world", columns="concept", values=se_col)[concepts].to_numpy(dtype=float)
            worlds = np.sort(part["world"].unique())
            with np.errstate(invalid="ignore", divide="ignore"):
                rel = se / cost
            out.append(decide(sea, r, concepts, cost, u[worlds], trade.uncertain, rel, trade.seed, 64 * i + j))
    return out


def _write(path: Path, write) -> None:
    """Write through a temporary file and rename (a reader never sees half a file)."""
    import os

    tmp = path.with_name(path.name + ".tmp")
    write(tmp)
    os.replace(tmp, path)


def run_robust_trade(trade: Trade, path: str | Path, out_dir: str | Path, worlds: int | None = None,
                     workers: int = 1, scheduler: str | None = None,
                     progress: CellProgress | None = None) -> dict[str, Path]:  # fmt: skip
    """The trade with its worlds (``worlds``: the file's ``worlds`` when None; 0: the nominal trade alone):
    robustness.parquet, robustness.md and the figures, then the nominal trade whose report leads with the
    robustness. Returns every path written."""
    from fleet.io import robustness_plots
    from fleet.studies import robust_report
    from fleet.studies.trade import build_trade_cells, run_trade

    out = Path(out_dir)
    n = world_count(trade, worlds, path)
    if n == 0:
        return run_trade(trade, path, out, workers, scheduler, progress)
    progress = None if progress is None else with_keys(progress)
    nominal = build_trade_cells(trade, path)
    tolerances = requirements(trade, nominal)
    u, cells = build_world_cells(trade, path, nominal, n, tolerances)
    total = len(cells) + len(nominal)
    step = None if progress is None else (lambda done, _, keys=(): progress(done, total, keys))
    summaries = run_worlds(cells, out, workers, scheduler, step)
    frame = world_table(trade, u, cells, summaries, tolerances)
    paths = {"robustness": out / "robustness.parquet", "robustness_report": out / "robustness.md"}
    _write(paths["robustness"], lambda p: frame.to_parquet(p, index=False))
    decisions = analyse(trade, frame, u, tolerances)
    figures = robustness_plots.write_all(trade, frame, decisions, u, tolerances, out)
    names = {k: v.name for k, v in figures.items()}
    values = world_values(trade, u)
    text = robust_report.robustness_md(trade, decisions, values, n, names)
    _write(paths["robustness_report"], lambda p: p.write_text(text))
    lead = robust_report.lead_section(trade, decisions, n, names)
    step = None if progress is None else (lambda done, _, keys=(): progress(len(cells) + done, total, keys))
    paths.update(run_trade(trade, path, out, workers, scheduler, step, lead=lead))
    paths.update(figures)
    return paths


def world_count(trade: Trade, worlds: int | None, path: str | Path) -> int:
    """The worlds to draw: ``worlds`` (--worlds) or the file's; InputError if there are worlds but nothing uncertain."""
    n = trade.worlds if worlds is None else worlds
    if n > 0 and not trade.uncertain:
        raise InputError(str(path), None, "uncertain", f"{n} worlds need uncertain assumptions: add an `uncertain:` "
                         "section (docs/robustness.md) or use --worlds 0")  # fmt: skip
    return n


def robust_cells(trade: Trade, path: str | Path, worlds: int | None = None) -> list[TradeCell]:
    """Every cell ``fleet trade`` runs: the worlds' (``worlds`` or the file's) then the nominal trade's."""
    from fleet.studies.trade import build_trade_cells

    nominal = build_trade_cells(trade, path)
    n = world_count(trade, worlds, path)
    if n == 0:
        return nominal
    return build_world_cells(trade, path, nominal, n, requirements(trade, nominal))[1] + nominal


def describe(trade: Trade, worlds: int | None = None) -> str:
    """One line: what ``fleet trade`` will run."""
    nominal = (f"{len(trade.entries) * len(trade.seas)} cells ({len(trade.entries)} concepts x {len(trade.seas)} "
               f"seas), {trade.trials} trials each")  # fmt: skip
    n = trade.worlds if worlds is None else worlds
    if n == 0:
        return f"{trade.name}: {nominal}"
    per = len(trade.entries) * len(trade.seas)
    return (f"{trade.name}: {n} worlds x {per} cells, {trade.trials_per_world} trials each ({n * per} cells, "
            f"{len(trade.uncertain)} uncertain assumptions, {trade.design} design), then the nominal {nominal}")
