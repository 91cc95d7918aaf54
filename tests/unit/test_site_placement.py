"""Targets across the site (deployment.targets.origin_spread_m): each trial places the row elsewhere on the
seafloor, and the slopes under the targets follow the terrain's statistics."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fleet
from tests.conftest import SCENARIOS

SLOPE = SCENARIOS / "landing" / "slope20_no_legs.yaml"
BASIC = SCENARIOS / "thesis" / "basic_kinematic.yaml"


def test_the_row_moves_over_the_plane_it_lands_on():
    """On a plane descending east at 20 degrees, a body lands at the plane's depth where the trial's row sits:
    4000 + tan(20) (x + the row's east offset); the offsets are uniform over +/- the spread."""
    sc = fleet.load_scenario(SLOPE, {"deployment.targets.origin_spread_m": 150.0})
    L = fleet.simulate(sc, trials=400).landings
    ox, oy = L["row_offset_x_m"], L["row_offset_y_m"]
    assert np.all(np.abs(ox) <= 150.0) and np.all(np.abs(oy) <= 150.0)
    # uniform on [-150, 150]: standard deviation 150 / sqrt(3) = 86.6 m; 400 draws put it within 10 %
    assert abs(np.std(ox) - 86.6) < 8.7 and abs(np.std(oy) - 86.6) < 8.7
    want = 4000.0 + math.tan(math.radians(20.0)) * (L["x_m"] + ox)
    assert np.all(np.abs(L["seafloor_depth_m"] - want) < 0.01)
    assert np.allclose(L["target_slope_deg"], 20.0, atol=0.01)
    # positions stay in the row's frame: the landings scatter about the target as without a spread
    assert abs(L["error_x_m"].mean()) < 3 * L["error_x_m"].std() / math.sqrt(len(L))
    fixed = fleet.simulate(fleet.load_scenario(SLOPE), trials=50).landings
    assert (fixed["row_offset_x_m"] == 0).all() and (fixed["row_offset_y_m"] == 0).all()


def test_the_row_offsets_are_the_same_on_any_number_of_workers():
    sc = fleet.load_scenario(SLOPE, {"deployment.targets.origin_spread_m": 150.0})
    one = fleet.simulate(sc, trials=1200, workers=1).landings
    two = fleet.simulate(sc, trials=1200, workers=2).landings
    np.testing.assert_array_equal(one["row_offset_x_m"], two["row_offset_x_m"])
    np.testing.assert_array_equal(one["seafloor_depth_m"], two["seafloor_depth_m"])


ROUGH = {"ocean.seafloor.kind": "fractal", "ocean.seafloor.rms_height_m": 4.0,
         "ocean.seafloor.correlation_length_m": 40.0, "ocean.seafloor.seed": 11, "ocean.seafloor.extent_m": 1400.0,
         "ocean.seafloor.resolution_m": 4.0}  # fmt: skip


def test_target_slopes_across_the_site_follow_the_terrains_rayleigh_law():
    """The trade site's terrain (h = 4 m RMS, L = 40 m, covariance exp(-r^2/L^2)): the gradient has
    sqrt(2) h / L = 0.141 RMS per axis, the slope's tangent is Rayleigh, median atan(0.141 sqrt(2 ln 2)) =
    9.40 degrees and 90th percentile atan(0.141 sqrt(2 ln 10)) = 16.9. 2,000 placements of one target: the
    sample median's standard error is about 0.15 degrees (1 / (2 f(m) sqrt(n)), f the Rayleigh density at its
    median), the terrain's own realisation (about (2800 / 40)^2 independent patches) adds as much; 0.6
    degrees is four of them."""
    sigma = math.sqrt(2.0) * 4.0 / 40.0
    median = math.degrees(math.atan(sigma * math.sqrt(2 * math.log(2))))
    p90 = math.degrees(math.atan(sigma * math.sqrt(2 * math.log(10))))
    sc = fleet.load_scenario(BASIC, {**ROUGH, "deployment.targets.origin_spread_m": 900.0})
    summary = fleet.simulate(sc, trials=2000).summary
    s = summary["target_slope_deg"]
    assert summary["row_placements"] == 2000
    assert abs(s["median"] - median) < 0.6
    assert abs(s["p90"] - p90) < 1.2
    # without the spread every trial's target sits on the same spot: one slope, one placement
    fixed = fleet.simulate(fleet.load_scenario(BASIC, ROUGH), trials=50)
    assert fixed.summary["row_placements"] == 1
    assert fixed.landings["target_slope_deg"].nunique() == 1


@pytest.mark.parametrize("overrides, words", [
    ({"ocean.seafloor.extent_m": 300.0}, "past the seafloor grid's half-width"),
    ({"ocean.seafloor.obstacles": [{"kind": "box", "position_m": [50.0, 0.0], "size_m": [2.0, 2.0, 2.0]}]},
     "ocean.seafloor.obstacles is fixed in place"),
])  # fmt: skip
def test_a_spread_the_site_cannot_hold_is_refused_in_one_line(overrides, words):
    with pytest.raises(fleet.InputError) as err:
        fleet.load_scenario(SLOPE, {"deployment.targets.origin_spread_m": 150.0, **overrides})
    text = str(err.value)
    assert words in text and "\n" not in text.strip()
