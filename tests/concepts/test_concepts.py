"""The concept presets against analytic values and the study's figures (docs/concepts.md, acceptance).

Every scenario here is a cell of the shipped trade (concept file + sea, as
``fleet trade`` builds it), run at fixed seeds; the bounds are stated
intervals, not tuned tolerances.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import fleet
from fleet.metrics.scoring import wilson
from fleet.studies.trade import build_trade_cells, load_trade
from tests.conftest import SCENARIOS

TRADE = SCENARIOS / "trade" / "table_2_1.yaml"
#: the study's navigation (the trade's +study_idealisation variants): no channel, no systematic error, straight rays
STUDY_NAVIGATION = {"navigation.timing": "thesis_hold", "navigation.preset": "none", "navigation.lockout_s": 0.0,
                    "navigation.ray_bending_correction": False, "navigation.errors.mounting_sigma_deg": 0.0,
                    "navigation.errors.attitude_sigma_deg": 0.0, "navigation.errors.heading_sigma_deg": 0.0,
                    "ocean.sound_speed_profile.kind": "constant"}  # fmt: skip


@pytest.fixture(scope="module")
def cells():
    trade = load_trade(TRADE)
    return {(c.concept, c.sea): c.cell.scenario for c in build_trade_cells(trade, TRADE)}


def _run(sc, trials, seed=1):
    return fleet.simulate(sc, trials=trials, seed=seed, workers=2)


def _analytic_sigma(sc) -> float:
    """sigma = sigma_w sqrt(T): the sea's white drift and the body's sway over the descent D / w (Eq. 2.2)."""
    g = next(iter(sc.fleet.values()))
    w = math.hypot(sc.ocean.current.sigma_m_per_sqrt_s, g.sway_sigma_m_per_sqrt_s)
    return w * math.sqrt(sc.ocean.depth_m / g.dive_rate_mps)


def test_reference_lander_on_the_study_sea_is_50_m_per_axis(cells):
    sc = cells[("00_reference_lander", "study")]
    s = _run(sc, 200).summary  # 1,600 landers: the chi-square interval is +-3.5 %
    assert abs(s["sigma_e_m"] / 50.0 - 1.0) < 0.05
    lo, hi = s["sigma_e_ci95_m"]
    assert lo < _analytic_sigma(sc) < hi
    assert abs(s["bias_m"]) < 3 * s["spread_m"] / math.sqrt(s["landed"])  # the study's sea has no bias


def test_heavier_lander_sways_as_its_speed_and_strikes_4x_harder(cells):
    """Concept 4a, sway's lateral speed proportional to the fall speed: its own scatter is the frame's 50 m at
    2 m/s too (only the sea's white drift shrinks); the variant with a fixed diffusion strength spreads by
    sqrt(2) less."""
    ref = _run(cells[("00_reference_lander", "study")], 200).summary
    heavy = _run(cells[("04a_heavier", "study")], 200).summary
    fixed = _run(cells[("04a_heavier+sway_fixed", "study")], 200).summary
    for name, s in (("04a_heavier", heavy), ("04a_heavier+sway_fixed", fixed)):
        lo, hi = s["sigma_e_ci95_m"]
        assert lo < _analytic_sigma(cells[(name, "study")]) < hi, name
    assert heavy["sigma_e_m"] == pytest.approx(ref["sigma_e_m"], rel=0.10)
    assert fixed["sigma_e_m"] == pytest.approx(ref["sigma_e_m"] / math.sqrt(2), rel=0.10)
    assert heavy["mean_impact_energy_j"] >= 4.0 * ref["mean_impact_energy_j"]


def test_radial_reading_puts_68_percent_within_50_m(cells):
    """The two readings of the study's "68 % within 50 m": per axis (the reference: 68 % of each axis's errors
    within 50 m) and radial (the variant: P(r <= 50 m) = 0.68, the sea's white 0.1 m/sqrt(s) included)."""
    sc = cells[("00_reference_lander+radial68", "study")]
    land = _run(sc, 200).landings
    sigma = _analytic_sigma(sc)
    # 0.667 with the sea's drift (33.7 m per axis)
    want = 1.0 - math.exp(-(50.0**2) / (2 * sigma**2))
    k = int((land["error_m"] <= 50.0).sum())
    lo, hi = wilson(k, len(land))
    assert lo < want < hi and lo < 0.68 < hi
    ref = _run(cells[("00_reference_lander", "study")], 200).landings
    per_axis = np.abs(np.concatenate([ref["error_x_m"], ref["error_y_m"]]))
    lo, hi = wilson(int((per_axis <= 50.0).sum()), per_axis.size)
    sigma_ref = _analytic_sigma(cells[("00_reference_lander", "study")])
    assert lo < math.erf(50.0 / (sigma_ref * math.sqrt(2))) < hi


def test_figure_2_4_at_least_one_of_n_within_r(cells):
    """Concept 3: the closest of N independent drops, against 1 - (1 - p)^N with the 2-D (Rayleigh) p."""
    sc = cells[("03_simultaneous", "study")]
    n_per = sc.deployment.per_target
    land = _run(sc, 200).landings
    land = land.assign(target=land["vehicle"] // n_per)
    closest = land.groupby(["trial", "target"])["error_m"].min().to_numpy()  # the truly closest of the N
    assert closest.size == 200 * sc.vehicles_per_trial // n_per
    sigma = _analytic_sigma(sc)
    # three radii, one 95 % statement: each interval at 1 - 0.05 / 3 (Bonferroni, two-sided z = 2.394)
    z = 2.3939797998185104
    for r in (25.0, 50.0, 100.0):
        p = 1.0 - math.exp(-(r**2) / (2 * sigma**2))
        want = 1.0 - (1.0 - p) ** n_per
        k = int((closest <= r).sum())
        lo, hi = wilson(k, closest.size, z)
        assert lo < want < hi, (r, k / closest.size, want)
    # the 1-D figure the study used (p = 0.68 within one sigma) would claim 0.967 for N = 3 within sigma:
    k = int((closest <= sigma).sum())
    assert wilson(k, closest.size)[1] < 0.967


def test_simultaneous_bodies_collide_and_the_extras_are_recovered(cells):
    sc = cells[("03_simultaneous", "study")]
    s = _run(_no_retry(sc), 50).summary
    assert s["collisions_per_trial"] > 0  # released 3 m apart, they meet in the water
    assert s["simultaneous"]["bodies_per_target"] == 3
    single = _run(_no_retry(cells[("01_tracking", "study")]), 50).summary
    # without retries, the two recoveries per target are the difference in ship time (the row's last landing
    # differs by the bodies' scatter in descent time, seconds)
    extra_h = s["operations"]["ship_hours_per_lander"] - single["operations"]["ship_hours_per_lander"]
    assert extra_h == pytest.approx(2 * sc.deployment.retry.recovery_s / 3600, abs=0.01)


def _no_retry(sc):
    d = sc.deployment
    return sc.model_copy(update={"deployment": d.model_copy(update={"retry": d.retry.model_copy(
        update={"max_attempts": 1})})})  # fmt: skip


def test_glider_concept_is_the_thesis_scenario_with_its_sway(cells):
    """The sea-scale glider flies the study's basic model and law: on the study's sea it lands as the thesis
    scenario does once that is given the glider's sway (the body changes its impact, not its kinematics)."""
    sc = cells[("05_glider", "study")]
    glider = _run(sc, 200).summary
    sway = sc.fleet["glider"].sway_sigma_m_per_sqrt_s
    thesis = fleet.load_scenario(SCENARIOS / "thesis" / "basic_kinematic.yaml",
                                 overrides={"fleet.glider.sway_sigma_m_per_sqrt_s": sway})  # fmt: skip
    ref = _run(thesis, 200 * 8).summary  # the same number of landings
    assert glider["sigma_e_m"] == pytest.approx(ref["sigma_e_m"], rel=0.10)
    # sigma_alpha = 0 bound: Var = (sigma_w^2 + sway^2) T / (1 + 2K) (docs/models.md 3.1), the bearing noise on top
    floor = math.hypot(0.1, sway) * math.sqrt(4000.0 / 3.0)
    assert floor < glider["sigma_e_ci95_m"][1] and glider["sigma_e_m"] < 1.3 * floor


def test_legs_stand_upright_on_the_rough_site_where_frames_tilt(cells):
    frame = _run(cells[("00_reference_lander", "study")], 50).summary
    legs = _run(cells[("06_legs", "study")], 50).summary
    n = 50 * 8
    assert wilson(round(frame["p_upright"] * n), n)[1] < 0.7
    assert wilson(round(legs["p_upright"] * n), n)[0] > 0.9


def test_tracking_changes_knowledge_not_placement(cells):
    """Tracking is the ship listening: the same draws land the same landers, and the ship knows where."""
    plain = _run(cells[("00_reference_lander", "deep_ocean")], 40)
    tracked = _run(cells[("01_tracking", "deep_ocean")], 40)
    np.testing.assert_array_equal(plain.landings["error_m"], tracked.landings["error_m"])
    s = tracked.summary
    assert math.isnan(plain.summary["knowledge_rmse_m"])
    assert s["knowledge_rmse_m"] < 0.2 * s["radial_rmse_m"]
    assert s["survey_s_saved_per_lander"] == 1800.0
    assert not s["operations"]["survey_needed"] and plain.summary["operations"]["survey_needed"]


def test_owtt_fixes_on_its_slot_cycle_and_knows_better_than_the_round_robin_on_the_same_usbl(cells):
    """Concept 2 fixes each body once per cycle of 8 slots of 0.5 s (4 s); on the same HiPAP 500, concept 1's
    two-way round robin fixes each body once per round trip of every body in the water (about 16 s), and the ship knows
    where concept 2's bodies landed better (the trade's 7.5 against 10.5 m). The study's idealised thesis_hold
    (one fix per round trip, about 2.3 s mean here, as if each body had the transducer to itself) fixes more
    often than either."""
    one_way = _run(cells[("02_owtt", "study")], 40).summary
    assert one_way["mean_fix_interval_s"] == pytest.approx(8 * 0.5, rel=0.01)
    two = cells[("01_tracking", "study")]
    same_usbl = two.model_copy(update={"navigation": two.navigation.model_copy(
        update={"preset": "hipap_500", "bearing_sigma_deg": None})})  # fmt: skip
    matched = _run(same_usbl, 40).summary
    # the round robin waits a round trip (up to 2 x 4000 / 1500 = 5.3 s) for each body in the water (up to 7 at
    # once, drops 600 s apart on a 4000 s descent): 16 s mean
    assert matched["mean_fix_interval_s"] > 2 * one_way["mean_fix_interval_s"]
    assert one_way["knowledge_rmse_ci95_m"][1] < matched["knowledge_rmse_ci95_m"][0]
    ideal = _run(cells[("01_tracking+study_idealisation", "study")], 40).summary
    assert ideal["mean_fix_interval_s"] < one_way["mean_fix_interval_s"]


def _halves(sc, trials):
    s = _run(sc, trials).summary["error_drop_halves_m"]
    return s["first"], s["second"]


def test_adaptive_aiming_learns_a_persistent_current(cells):
    plain = cells[("01_tracking", "deep_ocean")]
    adaptive = plain.model_copy(update={"deployment": plain.deployment.model_copy(update={"release": "adaptive"})})
    first, second = _halves(adaptive, 100)
    _, second_plain = _halves(plain, 100)
    assert second[0] <= 0.7 * first[0]  # drops 5-8 at least 30 % below drops 1-4
    assert second[2] < first[1] and second[2] < second_plain[1]  # and their 95 % intervals are apart


def test_adaptive_aiming_neither_helps_nor_hurts_on_the_white_sea(cells):
    plain = cells[("01_tracking", "study")]
    adaptive = plain.model_copy(update={"deployment": plain.deployment.model_copy(update={"release": "adaptive"})})
    _, second = _halves(adaptive, 100)
    _, second_plain = _halves(plain, 100)
    # the two means agree within the sum of their half-widths, and within 10 % of each other
    assert abs(second[0] - second_plain[0]) < (second[2] - second[1]) / 2 + (second_plain[2] - second_plain[1]) / 2
    assert second[0] == pytest.approx(second_plain[0], rel=0.10)


def test_the_ship_keeps_the_body_it_believes_closest(cells):
    """With tracking, the kept body is the closest by the ship's estimate: sometimes not the truly closest."""
    sc = cells[("03_simultaneous", "study")]
    land = _run(sc, 100).landings
    land = land.assign(target=land["vehicle"] // sc.deployment.per_target)
    by = land.groupby(["trial", "target"])
    kept = land[land["kept"]].set_index(["trial", "target"])
    est = np.hypot(land["estimate_x_m"] - land["target_x_m"], land["estimate_y_m"] - land["target_y_m"])
    believed = land.assign(est=est).loc[lambda f: f.groupby(["trial", "target"])["est"].idxmin()]
    assert (believed["vehicle"].to_numpy() == kept["vehicle"].to_numpy()).all()
    truly = by["error_m"].min().to_numpy()
    assert (kept["error_m"].to_numpy() >= truly).all() and (kept["error_m"].to_numpy() > truly).any()


def test_adaptive_aiming_puts_the_last_drop_on_target_in_a_steady_current():
    """No noise, a steady 0.05 m/s current (200 m of drift): the eighth drop, aimed by seven earlier tracks, lands
    within a metre (the drift below each drop's last depth bin is extrapolated, else half a bin is lost)."""
    over = {"deployment.release": "adaptive", "fleet.lander.sway_sigma_m_per_sqrt_s": 0.0,
            "ocean.current.kind": "profile", "ocean.current.profile.depths_m": [0, 6000],
            "ocean.current.profile.east_mps": [0.05, 0.05], "ocean.current.profile.north_mps": [0.0, 0.0],
            "ocean.seafloor.kind": "flat", **STUDY_NAVIGATION, "navigation.bearing_sigma_deg": 0.0}  # fmt: skip
    sc = fleet.load_scenario(SCENARIOS / "concepts" / "01_tracking.yaml", overrides=over)
    err = _run(sc, 2).landings.groupby("vehicle")["error_m"].mean().to_numpy()
    assert err[0] == pytest.approx(200.0, rel=1e-3)  # the first drop has nothing to learn from
    assert np.all(np.diff(err) < 0) and err[-1] < 1.0, err
