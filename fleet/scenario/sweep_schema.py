"""Sweep files: a base scenario and axes over any of its fields.

    schema_version: 2
    name: my-sweep
    base: ../thesis/basic_kinematic.yaml     # relative to the sweep file
    trials: 100                              # per cell
    seed: 1
    set: {ocean.depth_m: 4000}               # fixed overrides for every cell
    grid:                                    # every combination (first axis slowest)
      fleet.glider.control.gain: [2, 4, 6, 8]
      ocean.current.sigma_m_per_sqrt_s: {linspace: [0.0125, 0.25, 20]}
    zip:                                     # axes in step, all the same length
      fleet.glider.dive_rate_mps: [0.5, 1.0]
      time.dt_s: [2.0, 1.0]

Cells are the product of the grid's combinations and the zip's rows.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

Scalar = bool | int | float | str


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


class Linspace(_Strict):
    linspace: tuple[float, float, Annotated[int, Field(ge=1, le=100_000)]] = Field(
        strict=False,
        description="[start, stop, num]: num evenly spaced values, both ends included.",
    )

    def values(self) -> list[float]:
        a, b, n = self.linspace
        return [float(v) for v in np.linspace(a, b, n)]


class Logspace(_Strict):
    logspace: tuple[float, float, Annotated[int, Field(ge=1, le=100_000)]] = Field(
        strict=False,
        description="[start, stop, num]: num values from 10**start to 10**stop, log-spaced.",
    )

    def values(self) -> list[float]:
        a, b, n = self.logspace
        return [float(v) for v in np.logspace(a, b, n)]


Axis = Annotated[list[Scalar], Field(min_length=1)] | Linspace | Logspace


def axis_values(axis: Axis) -> list[Any]:
    return list(axis) if isinstance(axis, list) else axis.values()


class Sweep(_Strict):
    """A validated sweep. Axis keys are dotted scenario field paths."""

    schema_version: Literal[2] = Field(
        description="Sweep schema version (2: scenario field paths of scenario schema 2; 1 is migrated as read)."
    )
    name: str = Field(min_length=1, max_length=200, description="Sweep name.")
    description: str = Field("", description="Free text.")
    base: str = Field(description="Base scenario file, relative to the sweep file.")
    trials: int = Field(100, ge=2, le=100_000_000, description="Monte Carlo trials per cell.")
    seed: int = Field(0, ge=0, description="Root seed; each cell's streams are keyed from it.")
    set: dict[str, Scalar] = Field(
        default_factory=dict, description="Overrides applied to every cell (dotted paths)."
    )
    grid: dict[str, Axis] = Field(
        default_factory=dict, description="Axes combined as a full grid (first axis slowest)."
    )
    zip: dict[str, Axis] = Field(
        default_factory=dict, description="Axes varied in step (all the same length)."
    )

    @model_validator(mode="after")
    def _check_axes(self) -> Sweep:
        if not self.grid and not self.zip:
            raise ValueError("a sweep needs at least one axis in 'grid' or 'zip'")
        both = set(self.grid) & set(self.zip)
        if both:
            raise ValueError(f"axis {sorted(both)[0]!r} is in both grid and zip")
        lengths = {k: len(axis_values(v)) for k, v in self.zip.items()}
        if len(set(lengths.values())) > 1:
            raise ValueError(f"zip axes must have the same length, got {lengths}")
        for key in [*self.grid, *self.zip, *self.set]:
            if not key or any(not p for p in key.split(".")):
                raise ValueError(f"bad field path {key!r}")
        return self

    @property
    def axes(self) -> list[str]:
        return [*self.grid, *self.zip]

    def cells(self) -> list[dict[str, Any]]:
        """Every cell's swept values, in order (grid row-major, then zip rows)."""
        import itertools

        grid_vals = [axis_values(v) for v in self.grid.values()]
        zip_vals = [axis_values(v) for v in self.zip.values()]
        zip_rows = list(zip(*zip_vals, strict=True)) if zip_vals else [()]
        out = []
        for combo in itertools.product(*grid_vals):
            for row in zip_rows:
                out.append(dict(zip(self.axes, (*combo, *row), strict=True)))
        return out
