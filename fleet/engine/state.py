"""The batch state: records of arrays, batch axis first, and the status codes.

Every array is shaped ``(trials, ...)``: per vehicle ``(trials, vehicles)`` or
``(trials, vehicles, 2)`` (the last axis: x east, y north, metres in the
local frame), per trial ``(trials, ...)``. Vehicles are never deleted;
``status`` says which are on deck, falling, landed, timed out.

The records are the compiled kernel's arguments, each defined once, here or
beside the process that owns it (``ChannelState`` in ``fleet.physics.acoustics.channel``,
``Water`` in ``fleet.physics.ocean.currents``): structured arrays with one record per
vehicle (:data:`VEHICLE`) or trial (:data:`SHIP`), so that a vehicle's state
lies together in memory and the kernel keeps one pointer per record, and
NamedTuples of them. A record a scenario does not use is None, and the kernel
is compiled without it. Python reads fields as views: ``state.vehicles.pos_m``.

What a controller may observe (the observation contract; see docs/engine.md):
``state.time_s``; per vehicle the held fix, :func:`held_fix` (offset from the
vehicle's own target as measured) and ``state.vehicles.fix_valid_s`` (its time
of validity; NaN before the first fix), ``fixes``, ``held_rad`` (the angle the study's law acts on next),
``depth_m``, ``dive_mps``, ``status``. Everything else (true positions, the channel, the water) is the
simulator's truth, for scoring and centralised critics.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field, replace
from typing import Any, NamedTuple

import numpy as np


class Status(enum.IntEnum):
    FALLING = 0
    LANDED = 1
    TIMED_OUT = 2  # still falling (or not yet dropped) when the time limit was reached
    PENDING = 3  # on deck: not dropped yet
    SKIPPED = 4  # never dropped: a retry its target did not need (fleet.engine.attempts); like PENDING, absent


FALLING, LANDED, TIMED_OUT, PENDING, SKIPPED = (int(s) for s in Status)


CACHE_LINE = 64  # bytes


def record_dtype(*fields, lines: bool = False) -> np.dtype:
    """An aligned structured dtype from (name, type[, shape]) fields: one record per vehicle (or trial).

    ``lines``: pad the record to whole cache lines, so that in an array made
    by :func:`zeros` its first fields share the fewest lines (the kernel's
    hot fields come first: a step touches two lines of a falling vehicle,
    not the whole record).
    """
    dtype = np.dtype(list(fields), align=True)
    if not lines:
        return dtype
    size = -(-dtype.itemsize // CACHE_LINE) * CACHE_LINE
    names = dtype.names
    return np.dtype({"names": names, "formats": [dtype.fields[f][0] for f in names],
                     "offsets": [dtype.fields[f][1] for f in names], "itemsize": size, "aligned": True})  # fmt: skip


def zeros(shape, dtype: np.dtype) -> np.ndarray:
    """``np.zeros`` whose data starts on a cache line (records padded by ``lines`` then never straddle two)."""
    dtype = np.dtype(dtype)
    nbytes = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
    raw = np.zeros(nbytes + CACHE_LINE, np.uint8)
    start = -raw.ctypes.data % CACHE_LINE
    return raw[start : start + nbytes].view(dtype).reshape(shape)


def copy_array(a: np.ndarray) -> np.ndarray:
    """A copy of a, cache-line aligned like :func:`zeros`."""
    out = zeros(a.shape, a.dtype)
    out[...] = a
    return out


#: Every vehicle of every trial: a structured array (n, v) of these records (SI units).
#:
#: Motion: pos_m (2) horizontal position of the reference point (the body's
#: lowest point); depth_m below the surface; prev_pos_m, prev_depth_m at the
#: step's start (kept only where the channel or the collision checks need
#: them); vel_mps (2) commanded lateral velocity and dive_mps the dive
#: rate of the last step.
#: Navigation: filt_rad (2) the study's law's low-pass filtered angle; held_rad (2) the angle (x, y) of
#: the held fix from the vertical above the target that the study's law acts on (under thesis_hold the
#: measurement seen from above the target, set at the fix and held to the next, as the study holds its
#: measurement: fleet.physics.acoustics.usbl.seen_from_target; under the channel timings the held offset
#: seen at the vehicle's depth, renewed after every step: fleet.guidance.control.hold_angle); next_fix_s
#: thesis_hold's next fix opportunity; the held fix as measured, whose offset from the vehicle's target
#: is fix_base_m + fix_depth_m tan(fix_rad) (:func:`held_fix`): under thesis_hold fix_base_m (2) the ship
#: from the target, fix_rad (2) the measured angle, fix_depth_m the depth, at the fix; under the channel
#: timings fix_base_m the offset the ship sent (fix_rad and fix_depth_m 0); fix_valid_s its time of validity;
#: fixes received, first_fix_s, last_fix_s
#: (arrival times), max_gap_s; age_sum_s, held_s: integral of the held fix's age
#: over time (s^2) and the time held.
#: Landing (NaN before): status (:class:`Status`); landing_time_s;
#: impact_speed_mps; impact_energy_j; floor_depth_m (the seafloor under the
#: reference point; depth_m is then where the body rests); slope_deg (under the
#: footprint); tilt_deg (of the body's axis at rest); stable (it stands on its base: it did not tip;
#: fleet.physics.landing).
#: Per vehicle and trial: trim_dive_mps (the group's dive rate with its ballasting
#: spread); damaged (steering lost in a collision); legs_failed (the legs will
#: not deploy). Faults (:mod:`fleet.physics.faults`): fault_key, fault_flags, fault_burst,
#: fixes_lost (fixes + fixes_lost are the fixes offered).
#: Steady dive rate: half_time_s, half_depth_m where the reference passed half the nominal depth (NaN
#: before), steady_dive_mps the mean rate from there to the bottom (NaN until landed).
#: The dynamic model (:mod:`fleet.physics.vehicles.dynamic`): body_vel_mps (3) the centre of mass's velocity over
#: the ground (east, north, down), body_axis (3) the unit axis toward the nose, body_rate_rps (3) the angular
#: velocity, fin_rad (2) the fin pairs' deflections, fin_int (2) the inner loop's integrals, prev_axis (3)
#: the axis at the step's start (with prev_pos_m). For the dynamic model vel_mps is the body's own lateral
#: velocity through the water and dive_mps its dive rate. Every body's axis, once landed, is its pose at rest
#: (fleet.physics.landing: turned about its reference point, as the narrow phase turns its mesh).
VEHICLE = record_dtype(
    # what every step of a falling vehicle reads and writes: the first two cache lines
    ("status", "i1"), ("damaged", "i1"), ("legs_failed", "?"), ("fixes", "i4"),
    ("pos_m", "f8", (2,)), ("depth_m", "f8"), ("prev_pos_m", "f8", (2,)), ("prev_depth_m", "f8"),
    ("vel_mps", "f8", (2,)), ("dive_mps", "f8"), ("filt_rad", "f8", (2,)), ("trim_dive_mps", "f8"),
    ("held_rad", "f8", (2,)), ("next_fix_s", "f8"),
    # what a fix or a touchdown changes
    ("fix_base_m", "f8", (2,)), ("fix_rad", "f8", (2,)), ("fix_valid_s", "f8"), ("fix_depth_m", "f8"),
    ("first_fix_s", "f8"), ("last_fix_s", "f8"), ("max_gap_s", "f8"), ("age_sum_s", "f8"), ("held_s", "f8"),
    ("landing_time_s", "f8"), ("impact_speed_mps", "f8"), ("impact_energy_j", "f8"), ("floor_depth_m", "f8"),
    ("slope_deg", "f8"), ("tilt_deg", "f8"), ("stable", "?"),
    # injected faults (fleet.physics.faults): the key of the vehicle's draws, its failures, a burst of losses,
    # the fixes it has been offered and those lost
    ("fault_key", "u8"), ("fault_flags", "u1"), ("fault_burst", "?"), ("fixes_lost", "i4"),
    # the steady dive rate (every model): when and where the reference passed half the nominal depth, and the
    # rate from there to the bottom
    ("half_time_s", "f8"), ("half_depth_m", "f8"), ("steady_dive_mps", "f8"),
    # the dynamic model's body (fleet.physics.vehicles.dynamic): velocity of the centre of mass over the ground, the
    # axis toward the nose, the angular velocity, the fin pairs' deflections and the inner loop's integrals
    ("body_vel_mps", "f8", (3,)), ("body_axis", "f8", (3,)), ("body_rate_rps", "f8", (3,)),
    ("fin_rad", "f8", (2,)), ("fin_int", "f8", (2,)), ("prev_axis", "f8", (3,)),
    lines=True,
)

#: The ship of each trial, a structured array (n,): true position at the step's
#: end (pos_m) and start (prev_m), station-keeping wander (wander_m), all (2) m.
#: Systematic navigation errors (fleet.physics.acoustics.errors): the trial's random mounting misalignment
#: (mount_rad (3): roll, pitch, yaw), the ship's correlated GPS error (gps_m (2)) and its time (gps_t_s);
#: its heading (heading_rad, from north clockwise: the frame those errors act in); a seabed reference's
#: estimate of its angle bias (cal_b (2): starboard, forward, rad; cal_on: made; fleet.physics.acoustics.calibration).
#: Where the trial's row sits on the site (row_offset_m (2), m: the seafloor is read at a point plus it;
#: deployment.targets.origin_spread_m).
SHIP = record_dtype(("pos_m", "f8", (2,)), ("prev_m", "f8", (2,)), ("wander_m", "f8", (2,)),
                    ("mount_rad", "f8", (3,)), ("gps_m", "f8", (2,)), ("gps_t_s", "f8"), ("heading_rad", "f8"),
                    ("cal_b", "f8", (2,)), ("cal_on", "i1"), ("row_offset_m", "f8", (2,)))  # fmt: skip


class Fields:
    """Attribute access to a structured array's fields: ``rec.pos_m`` is the view ``array["pos_m"]``."""

    __slots__ = ("array",)

    def __init__(self, array: np.ndarray):
        object.__setattr__(self, "array", array)

    def __getattr__(self, name: str) -> np.ndarray:
        try:
            return self.array[name]
        except (KeyError, ValueError):
            raise AttributeError(name) from None

    def __setattr__(self, name: str, value) -> None:
        raise AttributeError("assign into the field's array (rec.name[...] = value)")

    def __dir__(self):
        return list(self.array.dtype.names)


class Kernel(NamedTuple):
    """The state records the compiled step advances in place (None: not used by the scenario)."""

    vehicles: np.ndarray  # (n, v) VEHICLE records
    ship: np.ndarray  # (n,) SHIP records
    channel: Any  # fleet.physics.acoustics.channel.ChannelState | None
    water: Any  # fleet.physics.ocean.currents.Water | None
    broad: Any  # fleet.physics.contact.BroadState (vehicles sorted by depth, clearance) | None


def copy_record(rec):
    """A deep copy of a record of arrays (None stays None)."""
    if rec is None:
        return None
    return type(rec)(*(copy_array(a) if isinstance(a, np.ndarray) else copy_record(a) if isinstance(a, tuple) else a
                       for a in rec))  # fmt: skip


@dataclass(frozen=True)
class FleetState:
    """Batch state of ``trials x vehicles`` at step ``step`` (time ``step * dt``).

    ``kernel`` holds the compiled step's records; ``contacts`` every contact so
    far (:class:`fleet.physics.contact.Contact`), ``touching`` the pairs in contact at
    the last step decided ((trial, a, b) -> step), ``dt_s`` the time step.
    """

    step: int
    dt_s: float
    kernel: Kernel
    contacts: tuple = ()
    touching: dict = field(default_factory=dict)
    #: (n, v, 2) each body's release point as dropped (adaptive releases move it per trial), or None: the plan's
    release_m: Any = None
    #: (n, v, 2) the ship's estimate of where each body landed (``deployment.tracking``; NaN if not landed), or None
    estimate_m: Any = None
    #: (n, v) the attempt whose body each record is (0: the first; a retry's a > 0: fleet.engine.attempts), or None
    attempt: Any = None
    #: (A, n, v) each attempt's landing errors (m; NaN: not flown or not landed), or None
    attempt_error_m: Any = None

    @property
    def vehicles(self) -> Fields:
        """The vehicles' fields, (n, v) views: ``state.vehicles.pos_m`` (n, v, 2) etc. (see :data:`VEHICLE`)."""
        return Fields(self.kernel.vehicles)

    @property
    def ship(self) -> Fields:
        return Fields(self.kernel.ship)

    @property
    def channel(self):
        """The channel's records (:class:`fleet.physics.acoustics.channel.ChannelState`), or None for thesis_hold."""
        return self.kernel.channel

    @property
    def time_s(self) -> float:
        return self.step * self.dt_s

    @property
    def trials(self) -> int:
        return self.kernel.vehicles.shape[0]

    @property
    def trials_shape(self) -> tuple[int, int]:
        """(trials, vehicles)."""
        return self.kernel.vehicles.shape

    @property
    def vehicle_count(self) -> int:
        return self.kernel.vehicles.shape[1]

    def copy(self) -> FleetState:
        """A deep copy (the step never changes the state it was given)."""
        return replace(self, kernel=copy_record(self.kernel), touching=dict(self.touching))


def held_fix(vehicles: Fields) -> np.ndarray:
    """(..., 2) each vehicle's held fix: its offset from its own target as the fix measured it (m); zero
    before the first fix (``fix_valid_s`` is NaN then): ``fix_base_m + fix_depth_m tan(fix_rad)``, the one
    form of every fix timing (a channel's fix is its offset, at depth 0). The study's law acts on its
    angle, ``held_rad``."""
    return vehicles.fix_base_m + vehicles.fix_depth_m[..., None] * np.tan(vehicles.fix_rad)
