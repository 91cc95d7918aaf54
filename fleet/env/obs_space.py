"""The observation's finite, physical bounds, and its normalised form (``normalize_obs=True``).

:func:`bounds` gives (low, high) per field of
:func:`fleet.guidance.observation.obs_fields` from the scenario's own
figures (docs/env.md, Observation):

- offsets (and a neighbour's relative fix, twice as far): the widest release
  offset, plus what the time limit T allows at the fastest lateral speed
  (the action bound, or the dive rate for fin-commanded gliders) and the
  strongest mean current (a profile's largest speed plus three standard
  deviations of the shared OU current), plus five standard deviations of the
  white drift, sigma_w sqrt(T), all times 1.5;
- fix age and time since the drop: the time limit; before the drop, minus the
  last drop time; fixes: one per step at most;
- depth: the deepest point of the seafloor (the time limit can stop a
  vehicle above it); altitude: -1 (out of range) to that depth;
- dive rate: plus or minus four times the fastest nominal dive rate plus
  1 m/s (the dynamic model's bodies can overshoot, pitch and swing);
- the held angles: plus or minus pi (a measured angle at the surface is an atan2).

Values outside the bounds are clipped into them (a vehicle drifting farther
than that is off the scale, not an error).

:class:`Normaliser` maps an observation to numbers of order one, each
field by a fixed, documented transform (never statistics of the data, so two
envs of one scenario normalise alike): offsets and fix ages by the signed
logarithm sign(x) log(1 + |x| / s) (s = 1 m and 10 s: a metre stays
visible at 1000 m), fixes by log(1 + n), depth by the water depth, altitude
by the altimeter's range, capped at 1 (-1, out of range, stays -1; above 1
is only a vehicle that timed out above the range), dive rate by the fastest nominal dive
rate, time since the drop by the nominal descent time (depth over dive
rate), and the held angles left in radians (already of order 0.1). The transforms are monotone, so the normalised space's bounds are
the transformed bounds.
"""

from __future__ import annotations

import math

import numpy as np

from fleet.guidance.observation import (
    ALTITUDE,
    ANGLE_EAST,
    ANGLE_NORTH,
    DEPTH,
    DIVE_RATE,
    FIX_AGE,
    FIXES,
    NEIGHBOUR_FIELDS,
    OBS_DIM,
    OFFSET_EAST,
    OFFSET_NORTH,
    SINCE_DROP,
)
from fleet.physics.ocean.currents import CurrentKind

#: the signed-logarithm scales (m for offsets, s for ages)
OFFSET_SCALE_M = 1.0
AGE_SCALE_S = 10.0
#: the margin on the drift a time limit allows
MARGIN = 1.5


def reach_m(params, speed_mps: float) -> float:
    """The farthest (m) a vehicle can be from its target within the time limit (see the module's docstring)."""
    sc = params.scenario
    t = params.max_steps * params.dt_s
    vp = params.kernel.vehicles
    spread = float(np.max(np.hypot(*(vp["release_m"] - vp["target_m"]).T))) if len(vp) else 0.0
    cur = sc.ocean.current
    mean = 0.0
    if CurrentKind.profile.name in cur.kinds:
        pr = cur.profile
        mean += float(np.max(np.hypot(np.asarray(pr.east_mps), np.asarray(pr.north_mps))))
    if CurrentKind.ou.name in cur.kinds:
        mean += 3.0 * cur.ou.sigma_mps
    white = float(np.max(vp["noise_m_per_sqrt_s"])) if len(vp) else 0.0
    return MARGIN * (spread + t * (speed_mps + mean) + 5.0 * white * math.sqrt(t))


def floor_depth_m(params) -> float:
    """The deepest point of the seafloor (m)."""
    if params.heightfield is None:
        return float(params.scenario.ocean.depth_m)
    return float(max(np.max(params.heightfield.depth_m), params.scenario.ocean.depth_m))


def bounds(params, neighbours: int, speed_mps: float) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) float32 of the raw observation, OBS_DIM + 3 ``neighbours`` entries (module docstring)."""
    t = params.max_steps * params.dt_s
    far = reach_m(params, speed_mps)
    floor = floor_depth_m(params)
    dive = 4.0 * float(np.max(params.plan_dive_mps)) + 1.0
    low, high = np.empty(OBS_DIM), np.empty(OBS_DIM)
    low[[OFFSET_EAST, OFFSET_NORTH]], high[[OFFSET_EAST, OFFSET_NORTH]] = -far, far
    low[FIX_AGE], high[FIX_AGE] = 0.0, t
    low[FIXES], high[FIXES] = 0.0, float(params.max_steps)
    low[DEPTH], high[DEPTH] = 0.0, floor
    low[ALTITUDE], high[ALTITUDE] = -1.0, floor
    low[DIVE_RATE], high[DIVE_RATE] = -dive, dive
    low[SINCE_DROP], high[SINCE_DROP] = -float(np.max(params.drop_s)) - params.dt_s, t
    low[[ANGLE_EAST, ANGLE_NORTH]], high[[ANGLE_EAST, ANGLE_NORTH]] = -math.pi, math.pi
    per_low = np.array([-2 * far, -2 * far, -1.0])
    per_high = np.array([2 * far, 2 * far, t])
    assert len(NEIGHBOUR_FIELDS) == 3
    low = np.concatenate([low, np.tile(per_low, neighbours)])
    high = np.concatenate([high, np.tile(per_high, neighbours)])
    return low.astype(np.float32), high.astype(np.float32)


def _symlog(x: np.ndarray, scale: float) -> np.ndarray:
    return np.sign(x) * np.log1p(np.abs(x) / scale)


class Normaliser:
    """The fixed transform of ``normalize_obs=True`` (the module's docstring), for one scenario's observations."""

    def __init__(self, params, neighbours: int, altimeter_range_m: float):
        self.neighbours = int(neighbours)
        self.depth_m = float(params.scenario.ocean.depth_m)
        self.altimeter_m = float(altimeter_range_m)
        self.dive_mps = float(np.max(params.plan_dive_mps))
        self.descent_s = self.depth_m / self.dive_mps

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """(..., D) raw observations (already clipped into :func:`bounds`) -> the normalised (..., D), float64."""
        x = np.asarray(obs, dtype=np.float64)
        out = np.empty_like(x)
        out[..., OFFSET_EAST] = _symlog(x[..., OFFSET_EAST], OFFSET_SCALE_M)
        out[..., OFFSET_NORTH] = _symlog(x[..., OFFSET_NORTH], OFFSET_SCALE_M)
        out[..., FIX_AGE] = _symlog(x[..., FIX_AGE], AGE_SCALE_S)
        out[..., FIXES] = np.log1p(np.maximum(x[..., FIXES], 0.0))
        out[..., DEPTH] = x[..., DEPTH] / self.depth_m
        alt = x[..., ALTITUDE]
        out[..., ALTITUDE] = np.where(alt < 0.0, -1.0, np.minimum(alt / self.altimeter_m, 1.0))
        out[..., DIVE_RATE] = x[..., DIVE_RATE] / self.dive_mps
        out[..., SINCE_DROP] = x[..., SINCE_DROP] / self.descent_s
        out[..., [ANGLE_EAST, ANGLE_NORTH]] = x[..., [ANGLE_EAST, ANGLE_NORTH]]
        if self.neighbours:
            nb = x[..., OBS_DIM:].reshape(*x.shape[:-1], self.neighbours, 3)
            rel = _symlog(nb[..., :2], OFFSET_SCALE_M)
            age = np.where(nb[..., 2] < 0.0, -1.0, _symlog(nb[..., 2], AGE_SCALE_S))
            out[..., OBS_DIM:] = np.concatenate([rel, age[..., None]], axis=-1).reshape(*x.shape[:-1], -1)
        return out

    def bounds(self, low: np.ndarray, high: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The normalised space's (low, high) from the raw bounds (the transforms are monotone)."""
        return self(low[None])[0].astype(np.float32), self(high[None])[0].astype(np.float32)
