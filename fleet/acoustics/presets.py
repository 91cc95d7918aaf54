"""Presets for USBL systems and vehicle clocks, with their sources.

USBL figures from the reference study's Table 1.1 (Ambler 2010; docs/models.md 4):
accuracy as a fraction of slant range and the maximum range. A fraction f of
range is modelled as range noise f x range and bearing noise f radians per
axis, which gives a horizontal error of about f x range at the steep angles
of a deployment. The cone: Kongsberg HiPAP and iXblue GAPS cover the
hemisphere below the ship; iXblue Posidonia II has a 60 degree opening angle
(vendor manual), a 30 degree half-angle.

Clock drift rates (docs/models.md 4): TCXO about 1 ppm; OCXO about 1 ms per week for
a good one (1.65e-3 ppm); chip-scale atomic clock about 1 microsecond per day
(1.16e-5 ppm).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: name: (fraction of slant range, max range m, cone half-angle deg)
USBL_PRESETS: dict[str, tuple[float, float, float]] = {
    "hipap_100": (0.002, 6500.0, 90.0),  # Kongsberg HiPAP 100 (Table 1.1)
    "hipap_350": (0.003, 3000.0, 90.0),  # Kongsberg HiPAP 350
    "hipap_500": (0.002, 4000.0, 90.0),  # Kongsberg HiPAP 500
    "gaps": (0.002, 4000.0, 90.0),  # iXblue GAPS (Table 1.1; the vendor now quotes 0.06 %)
    "posidonia": (0.003, 8000.0, 30.0),  # iXblue Posidonia (Table 1.1; 60 deg opening angle)
}

#: clock preset: drift rate (ppm)
CLOCK_DRIFT_PPM: dict[str, float] = {
    "perfect": 0.0,
    "tcxo": 1.0,
    "ocxo": 1e-3 / (7 * 86400) * 1e6,
    "csac": 1e-6 / 86400 * 1e6,
}


@dataclass(frozen=True)
class Usbl:
    """Resolved USBL measurement model (preset, then the scenario's own fields)."""

    bearing_sigma_rad: float
    range_sigma_m: float
    range_sigma_fraction: float
    max_range_m: float
    cone_half_angle_rad: float


def resolve_usbl(nav) -> Usbl:
    """Combine ``navigation.preset`` with the fields the scenario sets."""
    frac, max_range, cone = USBL_PRESETS.get(nav.preset, (0.0, math.inf, 90.0))
    bearing_deg = nav.bearing_sigma_deg if nav.bearing_sigma_deg is not None else math.degrees(frac)
    return Usbl(
        bearing_sigma_rad=math.radians(bearing_deg),
        range_sigma_m=nav.range_sigma_m or 0.0,
        range_sigma_fraction=frac if nav.range_sigma_fraction is None else nav.range_sigma_fraction,
        max_range_m=nav.max_range_m or max_range,
        cone_half_angle_rad=math.radians(nav.cone_half_angle_deg or cone),
    )


def clock_drift_ppm(clock) -> float:
    return clock.drift_ppm if clock.drift_ppm is not None else CLOCK_DRIFT_PPM[clock.preset]
