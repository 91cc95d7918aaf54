"""The ship, deployment and operations sections of a scenario."""

from __future__ import annotations

from datetime import UTC
from typing import Literal

from pydantic import (
    Field,
    model_validator,
)

from fleet.scenario.schema.base import (
    NonNegFloat,
    Point2,
    PositiveFloat,
    ScenarioFile,
    _Strict,
)


class ShipConfig(_Strict):
    mode: Literal["station", "track"] = Field(
        "station", description="'station': hold station at station_m; 'track': follow waypoints_m at speed_mps."
    )
    station_m: Point2 = Field((0.0, 0.0), description="Station position (x east, y north, m).")
    waypoints_m: list[Point2] = Field(
        default_factory=list, description="Track waypoints (m), followed from the first drop."
    )
    waypoints_lat_lon_deg: list[Point2] | None = Field(
        None, description="Track waypoints as [latitude, longitude] (degrees, WGS 84) instead of waypoints_m: "
        "needs a `site`; converted into waypoints_m in the site's local frame when the scenario is read.",
    )
    station_lat_lon_deg: Point2 | None = Field(
        None, description="The station as [latitude, longitude] (degrees) instead of station_m (needs a `site`)."
    )
    speed_mps: PositiveFloat = Field(1.0, description="Speed along the track (m/s).")
    heading_deg: float | None = Field(
        None, description="The ship's heading (degrees from north, clockwise; the frame in which the "
        "transducer's mounting and the attitude and heading sensors' errors act): on a track, its course unless "
        "set; on station, north (0) unless set.",
    )
    wander_sigma_m: NonNegFloat = Field(
        0.0, description="Station-keeping error: Ornstein-Uhlenbeck wander, standard deviation per axis (m)."
    )
    wander_tau_s: PositiveFloat = Field(300.0, description="Correlation time of the wander (s).")
    gps_sigma_m: NonNegFloat = Field(0.0, description="Ship GPS error per axis at each fix (m).")
    gps_tau_s: NonNegFloat = Field(
        0.0, description="Correlation time of the GPS error (s): an Ornstein-Uhlenbeck process; 0: white, an "
        "idealisation (real GPS errors wander over minutes).",
    )

    @model_validator(mode="after")
    def _check_track(self) -> ShipConfig:
        if self.mode == "track" and len(self.waypoints_lat_lon_deg or self.waypoints_m) < 2:
            raise ValueError("a track needs at least two waypoints_m")
        return self


class TargetsConfig(_Strict):
    layout: Literal["point", "line", "grid"] = Field(
        "point", description="'point': every target at origin_m; 'line' or 'grid' with spacing_m."
    )
    spacing_m: PositiveFloat = Field(100.0, description="Distance between neighbouring targets (m).")
    columns: int | None = Field(None, ge=1, description="Grid: targets per row (default: square-ish).")
    heading_deg: float = Field(90.0, description="Direction of the line / rows (degrees from north, 90 = east).")
    origin_m: Point2 = Field((0.0, 0.0), description="First target (m).")
    origin_spread_m: NonNegFloat = Field(
        0.0, description="Targets across the site: each trial places the row (targets, release points and the "
        "ship's track together) at an offset drawn uniformly within +/- this (m, east and north) over the "
        "seafloor, so landing figures such as P(upright) are the vehicle's on that kind of floor, not on the "
        "spots under one fixed row (0: the row where it is in every trial). Done as the seafloor translated "
        "under the row: positions stay in the row's frame; the landings table gives each trial's offset "
        "(row_offset_x_m, row_offset_y_m) and the slope under each target (target_slope_deg). A sea that is "
        "the same everywhere (uniform, profile, white and OU currents; the sound-speed profile) is unchanged; "
        "not with obstacles, a NetCDF bathymetry or a current field, which are fixed in place.",
    )
    points_m: list[Point2] | None = Field(
        None, description="The targets one by one (x east, y north, m), in drop order, instead of a layout: one "
        "per target slot (vehicles / per_target).",
    )
    lat_lon_deg: list[Point2] | None = Field(
        None, description="The targets as [latitude, longitude] pairs (degrees, WGS 84) instead of a layout: "
        "needs a `site`; converted into points_m in the site's local frame when the scenario is read.",
    )
    file: ScenarioFile | None = Field(
        None, description="The targets from a file instead of a layout: CSV with latitude and longitude columns "
        "(lat/latitude, lon/longitude) or GeoJSON Point features; needs a `site`.",
    )

    @model_validator(mode="after")
    def _check_list(self) -> TargetsConfig:
        given = [n for n in ("points_m", "lat_lon_deg", "file") if getattr(self, n) is not None]
        if self.lat_lon_deg is not None and self.file is not None:
            raise ValueError("give the targets one way: lat_lon_deg or file, not both")
        if given and "layout" in self.model_fields_set and self.layout != "point":
            raise ValueError(f"a list of targets ({given[0]}) replaces the layout: drop layout '{self.layout}'")
        for name in ("points_m", "lat_lon_deg"):
            if getattr(self, name) is not None and not getattr(self, name):
                raise ValueError(f"{name} lists no target")
        return self

    @property
    def listed(self) -> bool:
        """The targets are listed one by one (points_m, filled from lat_lon_deg or file), not laid out."""
        return self.points_m is not None


class RetryConfig(_Strict):
    max_attempts: int = Field(
        1, ge=1, le=20,
        description=(
            "Attempts per target: a lander landing outside scoring.tolerance_m drops its weights, is "
            "recovered and redeployed, up to this many attempts in all (1: no retry). Each attempt is an "
            "independent draw of the same scenario (successive trials), so a persistent sea that sent the "
            "first attempt astray sends the next one the same way only through its statistics, not its "
            "realisation: optimistic where the sea is steady over hours."
        ),
    )
    recovery_s: NonNegFloat = Field(
        5400.0,
        description=(
            "Ship time to recover one body from the seafloor (s): the acoustic release, the ascent "
            "(4000 m at about 1 m/s: 4000 s) and the pick-up on deck (about 1400 s). An assumption."
        ),
    )
    redeploy_s: NonNegFloat = Field(
        1800.0, description="Ship time to fit new drop weights and redeploy a recovered body (s). An assumption."
    )


class CalibrationConfig(_Strict):
    """A seabed reference (fleet.physics.acoustics.calibration): the first landed body calibrates the ship's
    USBL angle bias for the later fixes."""

    kind: Literal["none", "first_lander"] = Field(
        "none", description="'none': the USBL's residual misalignment stays; 'first_lander': when the row's first "
        "body is down, the ship compares its USBL fixes of it with an independent survey of it and corrects "
        "every later fix by the angle bias that shows (needs the shared channel: two_way or one_way).",
    )
    survey_sigma_m: NonNegFloat = Field(
        0.2, description="The independent survey's position error per axis (m): how well the landed body's position "
        "is known without the USBL's angle. Default: a range-only box-in of its transponder from four ship "
        "positions (ranges to 0.02 m, HiPAP 502's range accuracy; the ship's 0.5 m GPS averaged over 100 ranges, "
        "0.05 m; a uniform sound-speed error scales the box without moving its centre), rounded up to 0.2 m for "
        "the transponder's place on the body. State the method when it differs.",
    )
    fixes: int = Field(
        400, ge=1, le=100_000, description="USBL fixes of the landed body the ship averages (400 at a 6 s cycle: "
        "40 minutes; a HiPAP 502's 0.06 deg at 4000 m, 4.2 m per fix, averages to 0.21 m).",
    )
    survey_s: NonNegFloat = Field(
        3600.0, description="Ship time of the calibration (s), counted once per deployment.",
    )


class AdaptiveConfig(_Strict):
    bin_m: PositiveFloat = Field(
        100.0, description="adaptive release: depth bins of the drift profile estimated from earlier drops (m)."
    )


class DeploymentConfig(_Strict):
    start_utc: str | None = Field(
        None, description="When the first drop happens (ISO 8601, e.g. 2024-03-01T06:00:00Z; UTC when no offset "
        "is given): time 0 of the run. A current field is read from here on and the tide's astronomical "
        "arguments are taken here.",
    )
    drop_interval_s: NonNegFloat = Field(0.0, description="Time between successive drops (s).")
    order: Literal["as_listed", "reverse"] = Field(
        "as_listed", description="Order of the drops along the target layout."
    )
    release: Literal["over_target", "aim_point", "ship", "adaptive"] = Field(
        "over_target",
        description=(
            "Release point: over the target, at target + aim_offset_m, where the ship is at the drop, or "
            "'adaptive': over the target minus the drift the ship predicts from the earlier drops' fixes "
            "(docs/concepts.md, adaptive aiming)."
        ),
    )
    aim_offset_m: Point2 = Field((0.0, 0.0), description="Offset of the aim point from the target (m).")
    targets: TargetsConfig = Field(default_factory=TargetsConfig, description="Target layout.")
    per_target: int = Field(
        1, ge=1, le=16,
        description=(
            "Simultaneous deployment: bodies released together per target (concept 3). The closest to "
            "the target is kept (the ship's fixes tell which); the others are recovered."
        ),
    )
    per_target_spread_m: NonNegFloat = Field(
        3.0, description="Bodies released together leave the ship on a circle of this radius around the release point (m)."
    )
    tracking: bool = Field(
        False,
        description=(
            "The ship estimates every body's landing position from its time-stamped fixes (a Kalman "
            "filter per axis, the kalman law's, run on the ship: docs/concepts.md), reported as "
            "estimate_x_m/estimate_y_m beside the truth. A tracked lander needs no bottom survey."
        ),
    )
    adaptive: AdaptiveConfig = Field(default_factory=AdaptiveConfig, description="release: adaptive.")
    retry: RetryConfig = Field(default_factory=RetryConfig, description="Recovery and redeployment of misses.")
    calibration: CalibrationConfig = Field(
        default_factory=CalibrationConfig, description="A seabed reference that calibrates the USBL's angle bias."
    )

    @model_validator(mode="after")
    def _check_start(self) -> DeploymentConfig:
        if self.start_utc is not None:
            parse_utc(self.start_utc)
        return self

    @property
    def start(self):
        """``start_utc`` as a timezone-aware datetime (UTC), or None."""
        return None if self.start_utc is None else parse_utc(self.start_utc)


def parse_utc(text: str):
    """An ISO 8601 date and time as an aware UTC datetime (no offset: UTC); ValueError naming the text."""
    from datetime import datetime

    try:
        when = datetime.fromisoformat(text.strip())
    except ValueError:
        raise ValueError(f"start_utc {text!r} is not an ISO 8601 date and time (e.g. 2024-03-01T06:00:00Z)") from None
    if when.tzinfo is None:
        when = when.replace(tzinfo=UTC)
    return when.astimezone(UTC)


class OperationsConfig(_Strict):
    """Ship time and cost (assumptions, stated; the trade study's cost index)."""

    day_rate_usd: PositiveFloat = Field(
        40_000.0,
        description="Ship day rate (USD/day; an assumption of the order of a global-class research vessel).",
    )
    survey_s: NonNegFloat = Field(
        1800.0,
        description=(
            "Bottom survey to find an untracked lander's position after it lands (s per lander; the "
            "reference study: about 30 min)."
        ),
    )
    drop_s: NonNegFloat = Field(600.0, description="Deck time to prepare and release one body (s). An assumption.")
    body_cost_usd: NonNegFloat = Field(
        0.0, description="Expendables per drop (drop weights, burn wire; USD). An assumption."
    )


