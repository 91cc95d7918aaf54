"""What a controller observes, one vector per vehicle, and what it may know before the drop.

:func:`observe` turns the engine's state into the observation of the
multi-agent environment and of every policy (``fleet.guidance.policies``):
an array ``(trials, vehicles, OBS_DIM + 3 k)``, the fields of
:data:`OBS_FIELDS` in that order, then, with ``neighbours = k``, the last
fixes of the k nearest neighbours as the ship broadcasts them
(:data:`NEIGHBOUR_FIELDS` each). Everything in it is what the vehicle knows
on board: its held fix (offset from its own target as measured, and its time
of validity, and the angle the study's law acts on), its fix count, its depth and dive rate from its pressure
sensor, its altitude from an altimeter once the seafloor is within range,
and its clock. True positions and the water are not in it (docs/engine.md).

:class:`PolicySpec` holds what a controller may know before the drop: the
plan (targets, release points, drop times, the ship's planned position at
each drop), the vehicles' limits, and the scenario's stated noise levels
(the process model a filter assumes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fleet.engine.state import FALLING, PENDING, held_fix
from fleet.physics.ocean.currents import CurrentKind

#: The observation's fields, in order (SI units). Before a vehicle's first
#: fix the offset is 0 and the fix age is the time since the drop.
OBS_FIELDS = (
    "offset_east_m",  # held fix: offset from the vehicle's own target as measured
    "offset_north_m",
    "fix_age_s",  # time since the held fix's time of validity
    "fixes",  # fixes received so far
    "depth_m",  # pressure sensor
    "altitude_m",  # altimeter: height above the seafloor, -1 when it is out of range
    "dive_rate_mps",  # dive rate over the last step
    "time_since_drop_s",  # negative while the vehicle is still on deck
    "angle_east_rad",  # the held fix's angle from the vertical above the target, the study's law's alpha:
    "angle_north_rad",  # thesis_hold: measured at the fix and held; the channel timings: seen at the depth now
)
OBS_DIM = len(OBS_FIELDS)
#: Each field's column in an observation, from :data:`OBS_FIELDS` (the one place the order is written):
#: ``obs[..., FIX_AGE]`` and so on, in the policies' compiled code and the environments alike.
OFFSET_EAST, OFFSET_NORTH, FIX_AGE, FIXES, DEPTH, ALTITUDE, DIVE_RATE, SINCE_DROP, ANGLE_EAST, ANGLE_NORTH = (
    OBS_FIELDS.index(f) for f in ("offset_east_m", "offset_north_m", "fix_age_s", "fixes", "depth_m", "altitude_m",
                                  "dive_rate_mps", "time_since_drop_s", "angle_east_rad",
                                  "angle_north_rad"))  # fmt: skip
#: Per neighbour (nearest first, by the distance between the held fixes):
#: its fix relative to the vehicle's own (east, north, m) and its age (s);
#: all -1 for a missing neighbour, or one without a fix yet.
NEIGHBOUR_FIELDS = ("neighbour_east_m", "neighbour_north_m", "neighbour_fix_age_s")
#: An altimeter's range (m): Valeport's VA500 (500 kHz) reads 0.1-100 m.
ALTIMETER_RANGE_M = 100.0


def obs_fields(neighbours: int = 0) -> tuple[str, ...]:
    """The names of an observation's entries with ``neighbours`` neighbours."""
    return OBS_FIELDS + tuple(f"{f}_{k}" for k in range(neighbours) for f in NEIGHBOUR_FIELDS)


def observe(state, params, neighbours: int = 0, altimeter_range_m: float = ALTIMETER_RANGE_M) -> np.ndarray:
    """(trials, vehicles, OBS_DIM + 3 neighbours) float64: every vehicle's observation (:data:`OBS_FIELDS`)."""
    veh = state.vehicles
    n, v = state.trials_shape
    t = state.time_s
    out = np.empty((n, v, OBS_DIM + 3 * neighbours))
    off = held_fix(veh)
    since_drop = t - params.drop_s
    valid = veh.fix_valid_s
    has = ~np.isnan(valid)
    out[..., OFFSET_EAST] = off[..., 0]
    out[..., OFFSET_NORTH] = off[..., 1]
    out[..., FIX_AGE] = np.where(has, t - valid, np.maximum(since_drop, 0.0))
    out[..., FIXES] = veh.fixes
    out[..., DEPTH] = veh.depth_m
    out[..., ALTITUDE] = _altitude(veh, state.ship.row_offset_m, params, altimeter_range_m)
    out[..., DIVE_RATE] = veh.dive_mps
    out[..., SINCE_DROP] = since_drop
    out[..., ANGLE_EAST] = veh.held_rad[..., 0]  # what the built-in law acts on next (fleet.guidance.control)
    out[..., ANGLE_NORTH] = veh.held_rad[..., 1]
    if neighbours:
        out[..., OBS_DIM:] = _neighbours(off + params.target_m, has, out[..., FIX_AGE], neighbours)
    return out


def _altitude(veh, row_offset_m, params, range_m: float) -> np.ndarray:
    status = veh.status
    depth = veh.depth_m
    if range_m <= 0.0:  # no altimeter: -1 until the body rests (then 0)
        return np.where(status == FALLING, -1.0, np.where(status == PENDING, -1.0, 0.0))
    if params.heightfield is None:
        floor = np.full(depth.shape, params.scenario.ocean.depth_m)
    else:
        pos = veh.pos_m + row_offset_m[:, None, :]  # the seafloor under the trial's row
        floor = params.heightfield.depth_at(pos[..., 0], pos[..., 1])
    alt = np.maximum(floor - depth, 0.0)
    alt = np.where(status == PENDING, -1.0, alt)
    return np.where((alt <= range_m) | (status != FALLING), alt, -1.0)


def _neighbours(fix_pos: np.ndarray, has: np.ndarray, age: np.ndarray, k: int) -> np.ndarray:
    n, v = has.shape
    out = np.full((n, v, k, 3), -1.0)
    if v < 2:
        return out.reshape(n, v, 3 * k)
    rel = fix_pos[:, None, :, :] - fix_pos[:, :, None, :]  # (n, me, other, 2)
    dist = np.hypot(rel[..., 0], rel[..., 1])
    usable = has[:, None, :] & has[:, :, None] & ~np.eye(v, dtype=bool)[None]
    dist = np.where(usable, dist, np.inf)
    take = min(k, v - 1)
    order = np.argsort(dist, axis=2, kind="stable")[:, :, :take]
    d = np.take_along_axis(dist, order, axis=2)
    found = np.isfinite(d)
    r = np.take_along_axis(rel, order[..., None], axis=2)
    a = np.take_along_axis(np.broadcast_to(age[:, None, :], (n, v, v)), order, axis=2)
    out[:, :, :take, 0] = np.where(found, r[..., 0], -1.0)
    out[:, :, :take, 1] = np.where(found, r[..., 1], -1.0)
    out[:, :, :take, 2] = np.where(found, a, -1.0)
    return out.reshape(n, v, 3 * k)


@dataclass(frozen=True)
class PolicySpec:
    """What a controller may know before the drop, per vehicle (v,) unless said (SI units).

    ``vmax_mps``: the speed a command is saturated to (inf: none);
    ``process_sigma_m_per_sqrt_s``: white drift strength (current and sway);
    ``current_sigma_mps`` / ``current_tau_s`` / ``current_length_m``: the
    scenario's shared Ornstein-Uhlenbeck current (0 / inf without one); ``depth_m``: the
    nominal water depth; ``ship_at_drop_m`` (v, 2): the ship's planned
    position at each drop; the USBL's stated accuracy; the groups' laws.
    """

    dt_s: float
    depth_m: float
    vmax_mps: np.ndarray
    plan_dive_mps: np.ndarray
    process_sigma_m_per_sqrt_s: np.ndarray
    current_sigma_mps: float
    current_tau_s: float
    current_length_m: float
    target_m: np.ndarray
    release_m: np.ndarray
    drop_s: np.ndarray
    ship_at_drop_m: np.ndarray
    bearing_sigma_rad: float
    range_sigma_m: float
    range_sigma_fraction: float
    gps_sigma_m: float
    group_names: tuple[str, ...]
    group_index: np.ndarray
    controls: tuple  # each vehicle's group ControlConfig

    @property
    def vehicles(self) -> int:
        return len(self.group_index)

    @property
    def nominal_dive_mps(self) -> np.ndarray:
        """The old name of :attr:`plan_dive_mps` (until fleet 0.3)."""
        import warnings

        warnings.warn("PolicySpec.nominal_dive_mps is now plan_dive_mps (the old name goes in fleet 0.3)",
                      FutureWarning, stacklevel=2)  # fmt: skip
        return self.plan_dive_mps

    def subset(self, index: np.ndarray, vmax_mps: np.ndarray | None = None) -> PolicySpec:
        """The spec of the vehicles ``index`` only (the agents of an environment), in that order."""
        index = np.asarray(index)
        per = {}
        for name, value in self.__dict__.items():
            if isinstance(value, np.ndarray) and value.shape[:1] == (self.vehicles,):
                per[name] = value[index]
        per["controls"] = tuple(self.controls[j] for j in index)
        if vmax_mps is not None:
            per["vmax_mps"] = np.asarray(vmax_mps, dtype=float)
        return type(self)(**{**self.__dict__, **per})

    @classmethod
    def from_params(cls, params, vmax_mps: np.ndarray | None = None) -> PolicySpec:
        """The spec of ``params``' scenario; ``vmax_mps`` overrides the saturation (the env's action bounds)."""
        sc = params.scenario
        kp = params.kernel
        vp = kp.vehicles
        current = sc.ocean.current
        ou = CurrentKind.ou.name in current.kinds
        ship = np.stack([np.interp(vp["drop_s"], kp.ship.track_s, kp.ship.track_m[:, a]) for a in (0, 1)], axis=1) \
            if len(kp.ship.track_s) > 1 else np.broadcast_to(kp.ship.track_m[0], (len(vp), 2)).copy()  # fmt: skip
        if kp.channel is not None:
            ch = kp.channel
            bearing, r0, rf, gps = ch.bearing_sigma_rad, ch.range_sigma_m, ch.range_sigma_fraction, ch.gps_sigma_m
        else:
            bearing, r0, rf, gps = kp.config.bearing_sigma_rad, 0.0, 0.0, 0.0
        groups = list(sc.fleet.values())
        return cls(
            dt_s=params.dt_s, depth_m=sc.ocean.depth_m,
            vmax_mps=np.array(vp["vmax_mps"] if vmax_mps is None else vmax_mps, dtype=float),
            plan_dive_mps=np.array(params.plan_dive_mps, dtype=float),
            process_sigma_m_per_sqrt_s=np.array(vp["noise_m_per_sqrt_s"], dtype=float),
            current_sigma_mps=current.ou.sigma_mps if ou else 0.0,
            current_tau_s=current.ou.tau_s if ou else math.inf,
            current_length_m=current.ou.correlation_length_m if ou else math.inf,
            target_m=np.array(vp["target_m"]), release_m=np.array(vp["release_m"]), drop_s=np.array(vp["drop_s"]),
            ship_at_drop_m=ship, bearing_sigma_rad=float(bearing), range_sigma_m=float(r0),
            range_sigma_fraction=float(rf), gps_sigma_m=float(gps), group_names=params.group_names,
            group_index=np.array(params.group_index), controls=tuple(groups[g].control for g in params.group_index),
        )  # fmt: skip
