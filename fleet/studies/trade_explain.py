"""The trade report's explanations: why a flip of the recommendation happens, and what the landing figures rest on.

:func:`explain_flip` turns the figures of two concepts in two settings (two
seas, or two tolerances) into the sentence that says which of them moved the
recommendation: the cost per placed lander is the cost per lander over the
placed fraction, so the change of the ratio of two concepts' costs per placed
lander is the product of a placement factor (their placed fractions) and a
ship-time factor (their costs per lander), and the sentence names the larger.
:func:`caveats` states what P(upright) and the impact energy assume, with
each concept's mass and added mass from the code that computes them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: Costs per placed lander this close (relative) after a flip are called a tie in its explanation.
CLOSE = 0.01


@dataclass(frozen=True)
class Figures:
    """One concept in one setting: placed fraction (after retries), cost per lander (USD), ship hours per
    lander, mean attempts per target; RMS landing error and bias (m) where the setting is a sea."""

    placed: float
    cost_usd: float
    hours: float
    attempts: float
    rms_m: float = math.nan
    bias_m: float = math.nan

    @property
    def per_placed_usd(self) -> float:
        return self.cost_usd / self.placed if self.placed > 0 else math.inf


def figures_of(ops: dict, summary: dict | None = None) -> Figures:
    """:class:`Figures` from a cell's ``operations`` (or ``operations_by_radius[r]``) and, for a sea, its summary."""
    s = summary or {}
    return Figures(placed=float(ops["p_placed_within_tolerance"]), cost_usd=float(ops["cost_per_lander_usd"]),
                   hours=float(ops["ship_hours_per_lander"]), attempts=float(ops["mean_attempts"]),
                   rms_m=_num(s.get("radial_rmse_m")), bias_m=_num(s.get("bias_m")))  # fmt: skip


def _num(v) -> float:
    return math.nan if v is None else float(v)


def _usd(v: float) -> str:
    return "never" if math.isinf(v) else f"{v:,.0f}"


def _clause(name: str, f: Figures) -> str:
    where = "" if math.isnan(f.rms_m) else f"RMS error {f.rms_m:.3g} m, bias {f.bias_m:.3g} m; "
    return (f"{name} places {100 * f.placed:.0f} % of its targets ({where}{f.hours:.3g} ship h and "
            f"{f.attempts:.2f} attempts per target, {_usd(f.cost_usd)} USD per lander): "
            f"{_usd(f.per_placed_usd)} USD per placed lander")


def explain_flip(a: str, b: str, setting_a: str, setting_b: str, figs: dict[tuple[str, str], Figures]) -> str:
    """Why ``a`` is best in ``setting_a`` and ``b`` in ``setting_b``: each one's figures in both settings, and
    whether placement or ship time moved the ratio of their costs per placed lander.

    ``figs[(concept, setting)]``. With P the placed fraction and C the cost per lander, the ratio
    (C_a / P_a) / (C_b / P_b) changes between the settings by F = F_P F_C, F_P = (P_b'/P_a') / (P_b/P_a)
    (placement) and F_C = (C_a'/C_b') / (C_a/C_b) (ship time, retries and expendables per lander).
    """
    fa, fb, ga, gb = figs[(a, setting_a)], figs[(b, setting_a)], figs[(a, setting_b)], figs[(b, setting_b)]
    text = (f"{a} is best {setting_a} and {b} {setting_b}. {setting_a.capitalize()}: {_clause(a, fa)}; "
            f"{_clause(b, fb)}. {setting_b.capitalize()}: {_clause(a, ga)}; {_clause(b, gb)}.")  # fmt: skip
    if min(fa.placed, fb.placed, ga.placed, gb.placed) <= 0.0:
        gone = [f"{n} {w}" for n, w, f in ((a, setting_a, fa), (b, setting_a, fb), (a, setting_b, ga),
                                            (b, setting_b, gb)) if f.placed <= 0.0]  # fmt: skip
        return text + f" The flip is placement: {' and '.join(gone)} placed none."
    placement = (gb.placed / ga.placed) / (fb.placed / fa.placed)
    ship = (ga.cost_usd / gb.cost_usd) / (fa.cost_usd / fb.cost_usd)
    r0, r1 = fa.per_placed_usd / fb.per_placed_usd, ga.per_placed_usd / gb.per_placed_usd
    main = "placement" if abs(math.log(placement)) >= abs(math.log(ship)) else "ship time per lander"
    text += (f" The ratio of {a}'s cost per placed lander to {b}'s goes from {r0:.3g} to {r1:.3g}: a factor "
             f"{placement:.3g} from the placed fractions and {ship:.3g} from the cost per lander (ship time, "
             f"retries and expendables), so the flip is mostly {main}.")  # fmt: skip
    if ga.placed == gb.placed:
        text += (f" {setting_b.capitalize()} both place the same fraction, so the cost per lander alone decides "
                 f"({_usd(gb.cost_usd)} against {_usd(ga.cost_usd)} USD: {gb.hours:.3g} against {ga.hours:.3g} "
                 "ship h).")  # fmt: skip
    if abs(r1 - 1.0) < CLOSE:
        text += (f" {setting_b.capitalize()} the two are within {100 * CLOSE:g} % of each other: a tie in all but "
                 "the last digits, not a difference this trade resolves.")  # fmt: skip
    return text


def legged_twin(name: str, cells) -> str | None:
    """The trade's concept with legs that is otherwise ``name``'s vehicle (same motion model, law, dive rate,
    sway and lateral limit), or None."""
    def vehicle(sc):
        return tuple((g.model, g.control.law, g.dive_rate_mps, g.sway_sigma_m_per_sqrt_s, g.max_lateral_speed_mps)
                     for g in sc.fleet.values())  # fmt: skip

    def legged(sc):
        return all(g.body.kind == "lander_legs" for g in sc.fleet.values())

    scenarios = {c.concept: c.cell.scenario for c in cells}
    if name not in scenarios or legged(scenarios[name]):
        return None
    want = vehicle(scenarios[name])
    return next((c for c, sc in scenarios.items() if c != name and legged(sc) and vehicle(sc) == want), None)


def caveats(cells, frame) -> list[str]:
    """The report's section on P(upright) and impact energy: what the landing model assumes, the ground it was
    measured on (the slopes under the targets and where the bodies came to rest, from ``frame``: the trade
    table), and each concept's mass, added mass (fleet.physics.vehicles.bodies.added_mass_kg) and the share of
    its impact energy the added mass carries."""
    from fleet.physics.vehicles.bodies import added_mass_kg

    first: dict[str, tuple] = {}  # each concept's first cell: (its scenario, its sea)
    for c in cells:
        first.setdefault(c.concept, (c.cell.scenario, c.sea))
    sc0 = next(iter(first.values()))[0]
    floor = sc0.ocean.seafloor
    ground = (f"a {floor.kind} seafloor of {floor.rms_height_m:g} m RMS height and {floor.correlation_length_m:g} m "
              f"correlation length (seed {floor.seed})" if floor.kind == "fractal" else f"a {floor.kind} seafloor")  # fmt: skip
    row = {(r.concept, r.sea): r for r in frame.itertuples()}
    slopes = list(row.values())  # the slopes under the targets: 0 on a flat floor, never missing
    spread = sc0.deployment.targets.origin_spread_m
    if max(r.row_placements for r in slopes) > 1:
        where = (f"each trial placed the row elsewhere on it (`deployment.targets.origin_spread_m`: within "
                 f"+/- {spread:g} m east and north; {slopes[0].row_placements} placements per cell, the same ones "
                 "in every concept of a seed), and the slopes under the targets had a median of "
                 f"{slopes[0].target_slope_median_deg:.1f} and a 90th percentile of "
                 f"{slopes[0].target_slope_p90_deg:.1f} degrees. It is the vehicle's on that kind of ground; its "
                 "Wilson interval counts bodies, and the bodies of one trial share the row's place, so it is "
                 "somewhat narrower than the uncertainty of the rate")  # fmt: skip
    else:
        where = (f"this trade's targets, the same spots in every trial (slopes under them: median "
                 f"{slopes[0].target_slope_median_deg:.1f}, 90th percentile {slopes[0].target_slope_p90_deg:.1f} "
                 "degrees): it is the vehicle's on those spots, and its Wilson interval counts bodies, not "
                 "independent patches of seafloor, so it is narrower than the uncertainty of the vehicle's rate "
                 "on other ground")  # fmt: skip
    lines = ["## What P(upright) and impact energy rest on", "",
             f"- **P(upright)** counts bodies at rest tilted at most {sc0.scoring.max_tilt_deg:g} degrees "
             "(`scoring.max_tilt_deg`) as the landing model computes the rest (fleet.physics.landing: how a body "
             "sits on the terrain under its footprint, what its legs level, whether a tilted pose stands). Those "
             "are the model's assumptions, not measurements; legs' levelling and failure rates are the concept "
             f"files' stated assumptions. It is measured on {ground}: {where}. Where each concept's bodies came "
             "to rest, the slope there is in the table below (on the first sea).",
             "- **Impact energy** is 1/2 (m + m_a,axial) w^2 + 1/2 (m + m_a,lateral) u^2 at touchdown (w the dive "
             "rate, u the resolved lateral speed; the white part of the current has no finite velocity and is "
             "left out). Its added masses are those below, from each body's mesh by the panel method "
             "(fleet.physics.vehicles.added_mass; within 1 % of the sphere's and Lamb's spheroids' and 5 % of a "
             "published cylinder's). For a bluff frame the water it carries is the least certain input: the mesh "
             "is the frame's solid envelope and an open frame carries less than it, and the panel method takes "
             "the flow as ideal (no separation), so a frame's impact energy is an upper estimate (by how much is not known here); "
             "a slender body's axial added mass is a fifth of its mass or less, so its energy is "
             "close to m w^2 / 2.", "",
             "| concept | body | mass (kg) | added mass axial / lateral (kg) | dive rate (m/s) | added mass's "
             "share of the vertical energy | slope at rest, median / 90th percentile (deg) |",
             "|---|---|---|---|---|---|---|"]  # fmt: skip
    for name, (sc, sea) in first.items():
        r = row[(name, sea)]
        rest = f"{r.landing_slope_median_deg:.1f} / {r.landing_slope_p90_deg:.1f}"
        for g in sc.fleet.values():
            ax, lat = added_mass_kg(g.body, sc.ocean.density_kg_per_m3)
            lines.append(f"| {name} | {g.body.kind} | {g.body.mass_kg:g} | {ax:.3g} / {lat:.3g} | "
                         f"{g.dive_rate_mps:g} | {100 * ax / (g.body.mass_kg + ax):.0f} % | {rest} |")  # fmt: skip
            break
    return lines + [""]
