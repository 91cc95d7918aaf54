"""The scenario schema: frozen, strict, typed (pydantic v2).

Units are in the field names. Frames: x east, y north, depth positive down
from the sea surface; the ship is at the origin above the targets.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from fleet import constants as C

SCHEMA_VERSION = 1


class _Strict(BaseModel):
    model_config = ConfigDict(
        extra="forbid",
        frozen=True,
        strict=True,
        allow_inf_nan=False,
        validate_default=True,
    )


PositiveFloat = Annotated[float, Field(gt=0.0)]
NonNegFloat = Annotated[float, Field(ge=0.0)]
#: Group names are identifiers (they become column values and file names).
GroupName = Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*$", max_length=64)]


class TimeConfig(_Strict):
    dt_s: PositiveFloat = Field(1.0, description="Integration time step (s).")
    max_duration_s: PositiveFloat | None = Field(
        None,
        description=(
            "Simulated time after which vehicles still falling are reported as not "
            "landed (s). Default: 4 x depth / slowest nominal dive rate."
        ),
    )


class CurrentConfig(_Strict):
    kind: Literal["white"] = Field(
        "white",
        description=(
            "Current model. 'white': independent white-noise lateral velocity per "
            "vehicle and axis, the reference study's process noise (Eq. 3.5)."
        ),
    )
    sigma_mps: NonNegFloat = Field(
        0.0,
        description=(
            "Process-noise strength sigma_w per horizontal axis: the position "
            "increment per step is sigma_w * sqrt(dt) * N(0, 1) (m/s, a diffusion "
            "strength)."
        ),
    )


class OceanConfig(_Strict):
    depth_m: PositiveFloat = Field(4000.0, description="Water depth D at the site (m).")
    sound_speed_mps: PositiveFloat = Field(
        C.SOUND_SPEED_MPS, description="Speed of sound c, uniform in depth (m/s)."
    )
    current: CurrentConfig = Field(
        default_factory=CurrentConfig, description="Ocean current model."
    )


class NavigationConfig(_Strict):
    timing: Literal["thesis_hold"] = Field(
        "thesis_hold",
        description=(
            "Fix timing. 'thesis_hold': the study's sample-and-hold; a fix of the "
            "true angle (plus noise) is taken at the first step with t >= "
            "next_update, then next_update = t + 2 depth / c (MODELS.md 3.1)."
        ),
    )
    bearing_sigma_deg: NonNegFloat = Field(
        0.0,
        description="USBL bearing noise sigma_alpha per horizontal axis (degrees).",
    )
    first_fix_s: NonNegFloat = Field(
        C.THESIS_FIRST_FIX_S,
        description="Time of the first fix opportunity after the drop (s).",
    )


class ControlConfig(_Strict):
    law: Literal["none", "proportional_angle"] = Field(
        "none",
        description=(
            "Control law. 'none': no steering (tracking only). "
            "'proportional_angle': lateral velocity = -K * alpha * nominal dive "
            "rate, alpha the (filtered) angle from the ship (Eq. 3.6)."
        ),
    )
    gain: NonNegFloat = Field(1.0, description="Control gain K (1/rad).")
    filter_tau_s: NonNegFloat = Field(
        0.0,
        description=(
            "Time constant of the first-order low-pass filter on the measured "
            "angle (s), Eq. 3.14 with Kf = dt / (tau + dt); 0 disables it."
        ),
    )


class GroupConfig(_Strict):
    count: int = Field(1, ge=1, le=100_000, description="Number of identical vehicles.")
    model: Literal["basic", "extended", "passive"] = Field(
        description=(
            "Motion model: 'basic' kinematic (MODELS.md 3.1), 'extended' kinematic "
            "with dive rate falling with lateral speed and saturation (3.2), "
            "'passive' free-fall lander without control (3.4)."
        )
    )
    dive_rate_mps: PositiveFloat = Field(
        1.0, description="Nominal dive rate zdot with no lateral motion (m/s)."
    )
    sway_sigma_mps: NonNegFloat = Field(
        0.0,
        description=(
            "The vehicle's own falling-leaf sway, white noise per axis added to the "
            "current (m/s, diffusion strength as ocean.current.sigma_mps)."
        ),
    )
    max_lateral_speed_mps: PositiveFloat | None = Field(
        None,
        description=(
            "Saturation of the commanded horizontal speed (m/s, applied to the "
            "speed's magnitude). Required by 'extended' (Xmax, at most half the "
            "dive rate); optional for 'basic'."
        ),
    )
    control: ControlConfig = Field(default_factory=ControlConfig, description="Guidance.")

    @model_validator(mode="after")
    def _check_model(self) -> GroupConfig:
        if self.model == "passive" and self.control.law != "none":
            raise ValueError("a passive lander has no control: control.law must be 'none'")
        if self.model == "extended":
            limit = C.EXTENDED_MAX_LATERAL_FRACTION * self.dive_rate_mps
            if self.max_lateral_speed_mps is None:
                raise ValueError("the extended model needs max_lateral_speed_mps (Xmax)")
            if self.max_lateral_speed_mps > limit * (1 + 1e-9):
                raise ValueError(
                    f"max_lateral_speed_mps {self.max_lateral_speed_mps} exceeds the "
                    f"extended model's largest lateral speed {limit:.4g} m/s "
                    f"(half the dive rate)"
                )
        return self


class ScoringConfig(_Strict):
    tolerance_m: PositiveFloat = Field(
        5.0, description="Radius around the target counted as a success (m)."
    )


class Scenario(_Strict):
    """A complete, validated scenario. Derived values are properties."""

    schema_version: Literal[1] = Field(description="Scenario schema version (1).")
    name: str = Field(min_length=1, max_length=200, description="Scenario name.")
    description: str = Field("", description="Free text.")
    seed: int = Field(0, ge=0, description="Root seed of the run's random streams.")
    trials: int = Field(100, ge=1, le=100_000_000, description="Monte Carlo trials.")
    time: TimeConfig = Field(default_factory=TimeConfig, description="Time stepping.")
    ocean: OceanConfig = Field(default_factory=OceanConfig, description="The ocean.")
    navigation: NavigationConfig = Field(
        default_factory=NavigationConfig, description="Acoustic navigation."
    )
    fleet: dict[GroupName, GroupConfig] = Field(
        min_length=1, description="Groups of identical vehicles, by name."
    )
    scoring: ScoringConfig = Field(default_factory=ScoringConfig, description="Scoring.")

    @property
    def vehicles_per_trial(self) -> int:
        return sum(g.count for g in self.fleet.values())

    @property
    def max_duration_s(self) -> float:
        if self.time.max_duration_s is not None:
            return self.time.max_duration_s
        slowest = min(g.dive_rate_mps for g in self.fleet.values())
        return C.DEFAULT_MAX_DURATION_FACTOR * self.ocean.depth_m / slowest

    @property
    def max_steps(self) -> int:
        return int(math.ceil(self.max_duration_s / self.time.dt_s))
