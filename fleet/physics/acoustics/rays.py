"""Sound that bends: the channel's travel times and arrival angles in a sound-speed profile.

With ``ocean.sound_speed_profile`` other than ``constant``, sound between the
ship's transducer (at the surface) and a vehicle follows the eigenray of the
profile (:func:`fleet.physics.acoustics.propagation.eigenray`), not the straight
line. A scenario's eigenrays are tabulated once on a grid of vehicle depth x
horizontal range (:func:`build_rays`), as their departures from the straight
line at the reference speed c (``ocean.sound_speed_mps``): travel time t -
r / c and depression angle theta - atan2(z, R), both smooth, interpolated
bilinearly in the kernel (:func:`leg_time`, :func:`apparent`).

What the ship makes of it (``navigation.ray_bending_correction``):

* false (the default with a profile): it takes straight rays at its assumed
  speed c' = c + ``sound_speed_error_mps``: the slant range is c' t and the
  direction the eigenray's angle at the transducer, so the fix is off by the
  bending, a bias that grows with the horizontal range;
* true: it traces rays through the true profile and fixes the vehicle where
  it is (the range error is then only that of c' against c).

The sound's own timing (arrival of every reply, the interrogation's leg) is
the eigenray's either way. ``thesis_hold`` has no channel, so no profile.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from fleet.engine.jit import compiled, optional

#: grid of the tables: vehicle depths and horizontal ranges (points per axis)
DEPTH_POINTS = 121
RANGE_POINTS = 121


class Rays(NamedTuple):
    """Eigenray tables: depth step dz and range step dr (m); dt (nz, nr): t - r / c (s); da (nz, nr):
    theta - atan2(z, R) (rad), theta the depression angle at the ship; correct: 1.0 when the ship corrects
    for the bending, else 0.0."""

    dz_m: float
    dr_m: float
    dt_s: np.ndarray
    da_rad: np.ndarray
    correct: float


def profile_arrays(scenario) -> tuple[np.ndarray, np.ndarray] | None:
    """(depths, speeds) of the scenario's profile, None when it is constant."""
    p = scenario.ocean.sound_speed_profile
    if p.kind == "constant":
        return None
    if p.kind == "table":
        depths, speeds = p.table()
        return np.asarray(depths, float), np.asarray(speeds, float)
    if p.kind == "ts":  # a CTD cast through TEOS-10 at the site (fleet/physics/ocean/ctd.py)
        from fleet.physics.ocean.ctd import cast_latitude, ts_profile

        return ts_profile(p, *cast_latitude(scenario))
    from fleet.physics.acoustics.propagation import munk_profile

    z = np.arange(0.0, 1.2 * scenario.ocean.depth_m + 10.0, 10.0)
    return z, np.asarray(munk_profile(z, p.axis_depth_m, p.scale_depth_m, p.axis_speed_mps, p.epsilon), float)


def build_rays(scenario, reach_m: float, types_only: bool = False) -> Rays | None:
    """The scenario's eigenray tables out to ``reach_m`` horizontally and 1.1 x the water depth, or None.

    ``types_only``: a record of the same types with 2 x 2 tables of zeros, not traced (what compiling the
    step needs, fleet.engine.precompile)."""
    prof = profile_arrays(scenario)
    if prof is None:
        return None
    flag = 1.0 if scenario.navigation.ray_bending_correction else 0.0
    if types_only:
        return Rays(1.0, 1.0, np.zeros((2, 2)), np.zeros((2, 2)), flag)
    from fleet.physics.acoustics.propagation import eigenray

    c = scenario.ocean.sound_speed_mps
    zmax = 1.1 * scenario.ocean.depth_m
    z = np.linspace(0.0, zmax, DEPTH_POINTS)
    r = np.linspace(0.0, max(reach_m, 1.0), RANGE_POINTS)
    zz, rr = np.meshgrid(z, r, indexing="ij")
    zq = np.maximum(zz, 1e-3)  # the transducer and a vehicle at the surface: just below it
    t, launch, _ = eigenray(prof[0], prof[1], 0.0, zq, rr, shadow="nan")
    straight_t = np.hypot(rr, zq) / c
    straight_a = np.arctan2(zq, rr)
    dt = t - straight_t
    da = launch - straight_a
    for a in (dt, da):  # shadows (no direct or once-turning ray): the nearest lit value in range
        for k in range(a.shape[0]):
            row = a[k]
            bad = ~np.isfinite(row)
            if bad.all():
                row[:] = 0.0
            elif bad.any():
                good = np.flatnonzero(~bad)
                row[bad] = np.interp(np.flatnonzero(bad), good, row[good])
    return Rays(float(z[1] - z[0]), float(r[1] - r[0]), np.ascontiguousarray(dt), np.ascontiguousarray(da), flag)


@compiled
def _lookup(table, dz, dr, z, h):
    """Bilinear interpolation of table (nz, nr) at depth z and horizontal range h (clamped to the grid)."""
    nz, nr = table.shape
    fz = min(max(z / dz, 0.0), nz - 1.000001)
    fr = min(max(h / dr, 0.0), nr - 1.000001)
    iz, ir = int(fz), int(fr)
    uz, ur = fz - iz, fr - ir
    a = table[iz, ir] * (1.0 - ur) + table[iz, ir + 1] * ur
    b = table[iz + 1, ir] * (1.0 - ur) + table[iz + 1, ir + 1] * ur
    return a * (1.0 - uz) + b * uz


def _straight_time(rays, c, r, dx, dy, z):
    return r / c


@optional(_straight_time)
def leg_time(rays, c, r, dx, dy, z):
    """One-way travel time (s) between the ship and a point (dx, dy, z) from it at slant range r."""
    return r / c + _lookup(rays.dt_s, rays.dz_m, rays.dr_m, z, math.sqrt(dx * dx + dy * dy))


def _straight_direction(rays, dx, dy, z):
    return dx, dy, z


@optional(_straight_direction)
def apparent(rays, dx, dy, z):
    """The direction (a vector) in which the ship hears a point (dx, dy, z): the eigenray's at the
    transducer, or the straight line when the ship corrects for the bending."""
    if rays.correct > 0.0:
        return dx, dy, z
    h = math.sqrt(dx * dx + dy * dy)
    theta = math.atan2(z, h) + _lookup(rays.da_rad, rays.dz_m, rays.dr_m, z, h)
    if h <= 0.0:
        return 0.0, 0.0, 1.0
    return math.cos(theta) * dx / h, math.cos(theta) * dy / h, math.sin(theta)


def _straight_range(rays, cp, r, t):
    return r * cp.c_assumed_mps / cp.c_mps


@optional(_straight_range)
def two_way_range(rays, cp, r, t):
    """The two-way slant range the ship measures (before noise) to a vehicle at true range r, heard after
    the one-way time t: c' t on straight rays, r scaled by c' / c when it corrects for the bending."""
    if rays.correct > 0.0:
        return r * cp.c_assumed_mps / cp.c_mps
    return cp.c_assumed_mps * t


def _straight_one_way(rays, cp, elapsed, r, t):
    return cp.c_assumed_mps * elapsed


@optional(_straight_one_way)
def one_way_range(rays, cp, elapsed, r, t):
    """The one-way slant range the ship measures from the time between schedule and arrival: c' x that time
    on straight rays; through its ray model (true range per second of travel, r / t, scaled by c' / c) when
    it corrects for the bending."""
    if rays.correct > 0.0 and t > 0.0:
        return cp.c_assumed_mps * elapsed * r / (cp.c_mps * t)
    return cp.c_assumed_mps * elapsed
