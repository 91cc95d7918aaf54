"""The scenario schema: frozen, strict, typed (pydantic v2), one module per section.

Units are in the field names. Frames: x east, y north, depth positive down
from the sea surface; the ship is at the origin above the targets. The
sections: :mod:`~fleet.scenario.schema.run` (time, collisions, scoring,
faults), :mod:`~fleet.scenario.schema.ocean`,
:mod:`~fleet.scenario.schema.navigation`,
:mod:`~fleet.scenario.schema.deployment` (ship, deployment, operations),
:mod:`~fleet.scenario.schema.vehicles` (the fleet's groups); every name is
importable from here.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field, model_validator

from fleet.engine import constants as C
from fleet.guidance.control import Law
from fleet.scenario.schema.base import (
    FILE_MARK,
    SCHEMA_VERSION,
    GroupName,
    NonNegFloat,
    Point2,
    Point3,
    PositiveFloat,
    ScenarioFile,
    _FileMark,
    _resolve_file,
    _Strict,
)
from fleet.scenario.schema.deployment import (
    AdaptiveConfig,
    CalibrationConfig,
    DeploymentConfig,
    OperationsConfig,
    RetryConfig,
    ShipConfig,
    TargetsConfig,
)
from fleet.scenario.schema.navigation import (
    ClockConfig,
    LinkConfig,
    NavigationConfig,
    NavigationErrorsConfig,
)
from fleet.scenario.schema.ocean import (
    ConstituentConfig,
    CurrentConfig,
    CurrentName,
    FieldCurrentConfig,
    ObstacleConfig,
    OceanConfig,
    OuCurrentConfig,
    ProfileCurrentConfig,
    SeafloorConfig,
    SoundSpeedProfileConfig,
    TideConfig,
)
from fleet.scenario.schema.run import (
    ClockStepConfig,
    CollisionsConfig,
    FaultsConfig,
    ScoringConfig,
    ShipOffStationConfig,
    StuckFinConfig,
    TimeConfig,
    TransponderFailureConfig,
)
from fleet.scenario.schema.site import SiteConfig, SiteProblem
from fleet.scenario.schema.vehicles import (
    BodyConfig,
    CameraConfig,
    ControlConfig,
    DynamicConfig,
    GroupConfig,
)


def _check_spread(sc: Scenario) -> None:
    """``deployment.targets.origin_spread_m`` moves the seafloor under the row: refuse what is fixed in place,
    and a generated grid the moved row would leave."""
    spread, floor = sc.deployment.targets.origin_spread_m, sc.ocean.seafloor
    fixed = [what for what, on in (("ocean.seafloor.obstacles", bool(floor.obstacles)),
                                   ("a netcdf seafloor", floor.kind == "netcdf"),
                                   ("a 'field' current", "field" in sc.ocean.current.kinds)) if on]  # fmt: skip
    if fixed:
        raise ValueError(f"deployment.targets.origin_spread_m moves the row over the seafloor, but {fixed[0]} "
                         "is fixed in place: list the targets across the site instead (targets.points_m, "
                         "lat_lon_deg or file)")  # fmt: skip
    if floor.kind in ("plane", "fractal"):
        from fleet.physics.ship import target_layout

        pts = target_layout(sc, sc.vehicles_per_trial // sc.deployment.per_target)
        reach = float(abs(pts).max()) + spread + 0.05 * sc.ocean.depth_m  # and the descent's drift, 5 % of D
        if reach > floor.extent_m:
            raise ValueError(f"deployment.targets.origin_spread_m {spread:g} m moves the row up to {reach:.0f} m "
                             f"from the origin (with 5 % of the depth for drift), past the seafloor grid's "
                             f"half-width ocean.seafloor.extent_m {floor.extent_m:g} m: raise extent_m or lower "
                             "the spread")  # fmt: skip


class Scenario(_Strict):
    """A complete, validated scenario. Derived values are properties."""

    schema_version: Literal[2] = Field(
        description="Scenario schema version (2; a version-1 file is migrated as it is read, with a warning)."
    )
    name: str = Field(min_length=1, max_length=200, description="Scenario name.")
    description: str = Field("", description="Free text.")
    seed: int = Field(0, ge=0, description="Root seed of the run's random streams.")
    trials: int = Field(100, ge=1, le=100_000_000, description="Monte Carlo trials.")
    site: SiteConfig | None = Field(
        None, description="The site's geographic origin: positions in latitude and longitude, site data files in "
        "their own coordinates, landings.geojson in every run (docs/models/site.md).",
    )
    time: TimeConfig = Field(default_factory=TimeConfig, description="Time stepping.")
    ocean: OceanConfig = Field(default_factory=OceanConfig, description="The ocean.")
    navigation: NavigationConfig = Field(
        default_factory=NavigationConfig, description="Acoustic navigation."
    )
    ship: ShipConfig = Field(default_factory=ShipConfig, description="The ship.")
    deployment: DeploymentConfig = Field(default_factory=DeploymentConfig, description="Drop plan.")
    collisions: CollisionsConfig = Field(default_factory=CollisionsConfig, description="Contacts.")
    fleet: dict[GroupName, GroupConfig] = Field(
        min_length=1, description="Groups of identical vehicles, by name."
    )
    scoring: ScoringConfig = Field(default_factory=ScoringConfig, description="Scoring.")
    operations: OperationsConfig = Field(default_factory=OperationsConfig, description="Ship time and cost.")
    faults: FaultsConfig = Field(
        default_factory=FaultsConfig,
        description="Faults to inject: lost fixes, bursts, a failed transponder, a clock step, stuck fins, the "
        "ship off station (a leg that fails is the body's leg_failure_probability).",
    )

    @model_validator(mode="after")
    def _check_deployment(self) -> Scenario:
        d = self.deployment
        if d.calibration.kind != "none" and self.navigation.timing == "thesis_hold":
            raise ValueError("deployment.calibration needs the shared channel (navigation.timing two_way or "
                             "one_way): thesis_hold has no ship-side fixes to correct")  # fmt: skip
        if self.vehicles_per_trial % d.per_target:
            raise ValueError(f"deployment.per_target {d.per_target} does not divide the "
                             f"{self.vehicles_per_trial} vehicles per trial")  # fmt: skip
        if d.targets.origin_spread_m > 0:
            _check_spread(self)
        if d.release == "adaptive":
            laws = {g.control.law for g in self.fleet.values()} & {Law.pursuit.name, Law.kalman.name, Law.external.name}
            if laws:
                who = "an outside policy" if sorted(laws)[0] == Law.external.name else f"the {sorted(laws)[0]} law"
                raise ValueError(f"release 'adaptive' moves the release point per trial, which {who} does not "
                                 "follow yet: use proportional_angle, filtered or none")  # fmt: skip
        return self

    @model_validator(mode="after")
    def _resolve_site(self) -> Scenario:
        """Latitudes and longitudes into the local frame, site data fitted to the deployment (schema/site.py)."""
        from fleet.scenario.schema.site import resolve

        resolve(self)
        return self

    @property
    def vehicles_per_trial(self) -> int:
        return sum(g.count for g in self.fleet.values())

    @property
    def max_duration_s(self) -> float:
        if self.time.max_duration_s is not None:
            return self.time.max_duration_s
        slowest = min(g.dive_rate_mps for g in self.fleet.values())
        last_drop = self.deployment.drop_interval_s * (self.vehicles_per_trial - 1)
        return last_drop + C.DEFAULT_MAX_DURATION_FACTOR * self.ocean.depth_m / slowest

    @property
    def max_steps(self) -> int:
        return int(math.ceil(self.max_duration_s / self.time.dt_s))


__all__ = ["AdaptiveConfig", "CalibrationConfig", "ConstituentConfig", "FieldCurrentConfig", "TideConfig", "BodyConfig", "CameraConfig", "ClockConfig", "ClockStepConfig", "CollisionsConfig", "ControlConfig", "CurrentConfig", "CurrentName", "DeploymentConfig", "DynamicConfig", "FILE_MARK", "FaultsConfig", "GroupConfig", "GroupName", "LinkConfig", "NavigationConfig", "NavigationErrorsConfig", "NonNegFloat", "ObstacleConfig", "OceanConfig", "OperationsConfig", "OuCurrentConfig", "Point2", "Point3", "PositiveFloat", "ProfileCurrentConfig", "RetryConfig", "SCHEMA_VERSION", "Scenario", "ScenarioFile", "ScoringConfig", "SeafloorConfig", "ShipConfig", "ShipOffStationConfig", "SiteConfig", "SiteProblem", "SoundSpeedProfileConfig", "StuckFinConfig", "TargetsConfig", "TimeConfig", "TransponderFailureConfig", "_FileMark", "_Strict", "_resolve_file"]
