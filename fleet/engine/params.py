"""The numbers the kernel needs, derived once from a validated scenario, as records.

:func:`build_params` flattens the scenario's groups into per-vehicle arrays,
adds the drop plan, the channel, the seafloor, the currents and the bodies,
and returns :class:`Params`: the compiled kernel's records
(:class:`KernelParams`, each None when the scenario does not use it, so the
kernel is compiled without it) and what the Python side of a run needs
(meshes for the narrow phase, group names, what ``start`` draws).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any, NamedTuple

import numpy as np

from fleet.engine.state import record_dtype
from fleet.guidance.control import Law, filter_coefficient, filter_tau
from fleet.physics.acoustics.calibration import calibration_record
from fleet.physics.acoustics.channel import ChannelParams, Timing, channel_params, inflight_capacity
from fleet.physics.acoustics.errors import error_record
from fleet.physics.acoustics.presets import clock_drift_ppm, resolve_usbl
from fleet.physics.acoustics.rays import build_rays
from fleet.physics.contact import BodyParams, Outcome
from fleet.physics.faults import fault_record
from fleet.physics.landing import Shapes, build_shapes
from fleet.physics.ocean.currents import CurrentKind, OuParams, Profile
from fleet.physics.ocean.seafloor import Floor, Heightfield, build_heightfield
from fleet.physics.ocean.site_data import sea_record
from fleet.physics.ship import build_plan
from fleet.physics.vehicles.bodies import (
    added_mass_kg,
    body_mesh,
    bounding_radius,
    obstacle_mesh_of,
)
from fleet.physics.vehicles.dynamic_setup import dynamic_record
from fleet.physics.vehicles.kinematic import Model
from fleet.scenario.schema import Scenario


class Config(NamedTuple):
    """Scalars of the run."""

    dt_s: float
    depth_m: float  # nominal water depth (the flat seafloor)
    sound_speed_mps: float
    bearing_sigma_rad: float  # thesis_hold bearing noise per axis
    first_fix_s: float  # thesis_hold: first fix opportunity after the drop
    max_steps: int


#: Per-vehicle constants, a structured array (v,) of these records: model (:class:`Model`),
#: law (:class:`Law`), gain (1/rad), kf (low-pass coefficient), vmax_mps (inf when
#: unsaturated), noise_m_per_sqrt_s (white current plus own sway, a diffusion
#: strength), target_m and release_m (2), drop_s (non-decreasing: vehicles drop in
#: index order), mass_kg, added_axial_kg, added_lateral_kg, legs (a body with
#: legs), leg_travel_m (how far each leg extends to level the frame; 0: rigid), plan_dive_mps (the group's planned dive rate: what the ship assumes and the
#: study's law uses as zdot_ref), commanded (the law's commands come into the step: Law.source is not
#: 'kernel').
VEHICLE_PARAMS = record_dtype(
    ("model", "i8"), ("law", "i8"), ("gain", "f8"), ("kf", "f8"), ("vmax_mps", "f8"), ("noise_m_per_sqrt_s", "f8"),
    ("target_m", "f8", (2,)), ("release_m", "f8", (2,)), ("drop_s", "f8"), ("mass_kg", "f8"),
    ("added_axial_kg", "f8"), ("added_lateral_kg", "f8"), ("leg_travel_m", "f8"), ("plan_dive_mps", "f8"),
    ("legs", "?"), ("commanded", "?"),
)


class ShipParams(NamedTuple):
    """The ship's track (waypoints (w, 2) and the times it reaches them (w,)), its heading from each (w,)
    (rad from north, clockwise: the frame of its transducer's and attitude sensor's errors) and its
    station-keeping wander."""

    track_m: np.ndarray
    track_s: np.ndarray
    heading_rad: np.ndarray
    wander_sigma_m: float
    wander_tau_s: float


class KernelParams(NamedTuple):
    """The compiled step's constant records; None where the scenario does not use a feature."""

    config: Config
    vehicles: np.ndarray  # (v,) VEHICLE_PARAMS records
    ship: ShipParams
    channel: Any  # ChannelParams | None: None for thesis_hold timing
    floor: Any  # Floor | None: None for a flat seafloor
    shapes: Any  # Shapes | None: landing geometry (with floor)
    ou: Any  # OuParams | None: the shared current field
    profile: Any  # Profile | None: the depth profile current
    bodies: Any  # BodyParams | None: None without collision checks
    previous: Any  # True | None: keep each step's start positions (for the channel and the broad phase)
    faults: Any  # Faults | None: injected fix and fin faults (fleet.physics.faults)
    nav: Any  # NavErrors | None: systematic USBL errors (fleet.physics.acoustics.errors)
    rays: Any  # Rays | None: eigenray tables of a sound-speed profile (fleet.physics.acoustics.rays)
    dynamic: Any  # (v,) DYNAMIC_PARAMS | None: the dynamic model's bodies (fleet.physics.vehicles.dynamic)
    calibration: Any  # Calibration | None: a seabed reference (fleet.physics.acoustics.calibration)
    sea: Any  # Sea | None: a current field and the tide, in time (fleet.physics.ocean.currents, site_data)


@dataclass(frozen=True, eq=False)
class Params:
    """Everything a run derives from its scenario (and seed); see the module docstring."""

    scenario: Scenario
    seed: int
    kernel: KernelParams
    group_names: tuple[str, ...]
    group_index: np.ndarray  # (v,)
    dive_sigma_mps: np.ndarray  # (v,) their ballasting spread
    leg_failure_p: np.ndarray  # (v,)
    clock: tuple[float, bool, float]  # drift (fraction), random sign, sync offset sigma (s)
    ou_modes: int
    ou_length_m: float
    heightfield: Heightfield | None
    damage_speed_mps: float | None  # None: contacts are recorded only

    @property
    def dt_s(self) -> float:
        return self.kernel.config.dt_s

    @property
    def max_steps(self) -> int:
        return self.kernel.config.max_steps

    @property
    def vehicles(self) -> int:
        return len(self.group_index)

    @property
    def plan_dive_mps(self) -> np.ndarray:
        """(v,) each vehicle's planned dive rate: its group's ``dive_rate_mps``."""
        return self.kernel.vehicles["plan_dive_mps"]

    @property
    def target_m(self) -> np.ndarray:
        return self.kernel.vehicles["target_m"]

    @property
    def drop_s(self) -> np.ndarray:
        return self.kernel.vehicles["drop_s"]

    @property
    def collide(self) -> bool:
        return self.kernel.bodies is not None

    @property
    def external(self) -> np.ndarray:
        """(v,) bool: vehicles driven by the caller's commands."""
        return self.kernel.vehicles["law"] == Law.external

    @cached_property
    def command_kind(self) -> np.ndarray:
        """(v,) the :class:`fleet.engine.commands.CommandKind` code each vehicle takes: fin deflections for a
        dynamic body without its inner loop, lateral velocity otherwise."""
        from fleet.engine.commands import CommandKind

        kind = np.full(self.vehicles, int(CommandKind.lateral_velocity), dtype=np.int64)
        dyn = self.kernel.dynamic
        if dyn is not None:
            kind[dyn["dynamic"] & ~dyn["inner_loop"]] = int(CommandKind.fin_deflection)
        return kind

    @property
    def commanded(self) -> np.ndarray:
        """(v,) bool: vehicles whose commands come into the step (the caller's, a policy's, a camera law's)."""
        return self.kernel.vehicles["commanded"]

    @cached_property
    def meshes(self) -> Meshes:
        return build_meshes(self.scenario, self.heightfield)

    def new_judge(self):
        """A narrow phase (:class:`fleet.physics.contact.Contacts`) for these bodies; None without collision checks.

        Each rollout builds its own (its fcl objects are moved per contact, so
        threads do not share one).
        """
        if not self.collide:
            return None
        from fleet.physics.contact import Contacts

        m = self.meshes
        return Contacts(m.meshes, m.folded, m.deployed, m.obstacle, m.lowest_m, self.dt_s, self.damage_speed_mps)

    @cached_property
    def judge(self):
        """The narrow phase :func:`fleet.engine.step` uses, built once (steps are taken one at a time)."""
        return self.new_judge()


@dataclass(frozen=True)
class Meshes:
    """Body meshes (trimesh): folded then deployed per group, then the obstacles'."""

    meshes: tuple
    folded: np.ndarray  # (v,) index of each vehicle's mesh in the water
    deployed: np.ndarray  # (v,) on the bottom
    obstacle: np.ndarray  # (o,)
    lowest_m: np.ndarray  # (meshes,) each mesh's lowest z (a vehicle's reference point)
    radius_m: np.ndarray  # (v,) bounding radius about the reference point, folded or deployed
    obstacles: np.ndarray  # (o, 7) bounding-sphere centre (z up), radius, mesh origin


def build_meshes(scenario: Scenario, floor: Heightfield | None) -> Meshes:
    """The bodies' and obstacles' meshes; ``floor``: the scenario's heightfield (:func:`build_heightfield`;
    None: flat), which the obstacles stand on."""
    meshes, folded, deployed = [], [], []
    for g in scenario.fleet.values():
        meshes += [body_mesh(g.body, deployed=False), body_mesh(g.body, deployed=True)]
        folded += [len(meshes) - 2] * g.count
        deployed += [len(meshes) - 1] * g.count
    lowest = [float(m.vertices[:, 2].min()) for m in meshes]
    radius = [max(bounding_radius(meshes[a], (0.0, 0.0, lowest[a])), bounding_radius(meshes[b], (0.0, 0.0, lowest[b])))
              for a, b in zip(folded, deployed, strict=True)]  # fmt: skip
    obstacles, obstacle_mesh = [], []
    for ob in scenario.ocean.seafloor.obstacles:
        mesh = obstacle_mesh_of(ob)
        ox, oy = ob.position_m
        ground = float(floor.depth_at(ox, oy)) if floor is not None else scenario.ocean.depth_m
        origin = np.array([ox, oy, -ground])
        centre = origin + mesh.bounds.mean(axis=0)
        r = float(np.max(np.linalg.norm(mesh.vertices - mesh.bounds.mean(axis=0), axis=1)))
        obstacles.append([*centre, r, *origin])
        lowest.append(0.0)  # an obstacle's origin is already its base
        meshes.append(mesh)
        obstacle_mesh.append(len(meshes) - 1)
    return Meshes(tuple(meshes), np.asarray(folded, dtype=np.int64), np.asarray(deployed, dtype=np.int64),
                  np.asarray(obstacle_mesh, dtype=np.int64), np.asarray(lowest, dtype=float),
                  np.asarray(radius, dtype=float), np.asarray(obstacles, dtype=float).reshape(-1, 7))  # fmt: skip


def landing_shapes(scenario: Scenario, meshes: Meshes, max_gradient: float) -> Shapes:
    """The bodies' landing geometry (fleet.physics.landing): each group's folded and deployed meshes (the
    order of ``meshes``), the deployed legs' feet, and the centre of mass
    (fleet.physics.vehicles.dynamic_setup.centre_of_mass_z)."""
    from fleet.physics.vehicles.dynamic_setup import centre_of_mass_z

    groups = list(scenario.fleet.values())
    legs = [deployed and g.body.kind == "lander_legs" for g in groups for deployed in (False, True)]
    cm = [centre_of_mass_z(g.body) for g in groups for _ in (False, True)]
    return build_shapes(list(meshes.meshes[: 2 * len(groups)]), legs, cm, meshes.deployed, meshes.folded,
                        max_gradient)  # fmt: skip


def _per_vehicle(scenario: Scenario, fn, dtype=float) -> np.ndarray:
    return np.asarray([fn(g) for g in scenario.fleet.values() for _ in range(g.count)], dtype=dtype)


def _vehicle_params(scenario: Scenario, plan) -> np.ndarray:
    dt = scenario.time.dt_s
    current = scenario.ocean.current
    sigma_w = current.sigma_m_per_sqrt_s if CurrentKind.white.name in current.kinds else 0.0
    rho = scenario.ocean.density_kg_per_m3
    added = _per_vehicle(scenario, lambda g: added_mass_kg(g.body, rho))
    per = lambda fn, dtype=float: _per_vehicle(scenario, fn, dtype)  # noqa: E731
    vp = np.zeros(scenario.vehicles_per_trial, VEHICLE_PARAMS)
    vp["model"] = per(lambda g: Model.code(g.model), np.int64)
    vp["law"] = per(lambda g: Law.code(g.control.law), np.int64)
    vp["gain"] = per(lambda g: g.control.gain)
    vp["kf"] = per(lambda g: filter_coefficient(filter_tau(g.control), dt))
    vp["vmax_mps"] = per(lambda g: math.inf if g.max_lateral_speed_mps is None else g.max_lateral_speed_mps)
    vp["noise_m_per_sqrt_s"] = per(lambda g: math.hypot(sigma_w, g.sway_sigma_m_per_sqrt_s))
    vp["target_m"], vp["release_m"], vp["drop_s"] = plan.target_m, plan.release_m, plan.drop_s
    vp["mass_kg"] = per(lambda g: g.body.mass_kg)
    vp["added_axial_kg"], vp["added_lateral_kg"] = added[:, 0], added[:, 1]
    vp["legs"] = per(lambda g: g.body.kind == "lander_legs", np.bool_)
    vp["leg_travel_m"] = per(lambda g: g.body.leg_travel_m if g.body.kind == "lander_legs" else 0.0)
    vp["plan_dive_mps"] = per(lambda g: g.dive_rate_mps)
    vp["commanded"] = per(lambda g: Law[g.control.law].source != "kernel", np.bool_)
    return vp


def reach_m(scenario: Scenario, plan) -> float:
    """The farthest horizontal distance between the ship and a vehicle (m), the one reach every consumer
    uses (the channel's listening window, the eigenray tables): the release points from every waypoint
    of the track, plus a margin for the descent's drift (a quarter of the depth, at least 500 m)."""
    rel = plan.release_m[:, None, :] - plan.track_m[None, :, :]
    return float(np.max(np.hypot(rel[..., 0], rel[..., 1]))) + max(0.25 * scenario.ocean.depth_m, 500.0)


#: The ship listens this much beyond the farthest slant range a vehicle can plausibly be at (without a
#: USBL range limit): a reply from there still comes home before the ship gives up on it.
LISTEN_MARGIN = 1.5


def _channel(scenario: Scenario, plan):
    nav = scenario.navigation
    usbl = resolve_usbl(nav)
    c = scenario.ocean.sound_speed_mps
    far = usbl.max_range_m
    if not math.isfinite(far):
        far = LISTEN_MARGIN * math.hypot(reach_m(scenario, plan), scenario.ocean.depth_m)
    timeout = nav.timeout_s or 2 * far / c + nav.turnaround_s + nav.pulse_s
    if nav.timing == Timing.one_way.name:
        shortest = nav.slot_s * scenario.vehicles_per_trial  # between two transmissions of one vehicle
    else:
        shortest = 2.0 * scenario.ocean.depth_m / c + nav.turnaround_s
    return usbl, channel_params(scenario, usbl, timeout, inflight_capacity(far / c, shortest))


def build_params(scenario: Scenario, seed: int | None = None, types_only: bool = False) -> Params:
    """The kernel's records and the run's Python-side numbers for ``scenario``.

    ``types_only``: records of the types the run's are, for compiling (the eigenray tables not traced:
    :func:`fleet.physics.acoustics.rays.build_rays`); not to be run."""
    plan = build_plan(scenario)
    usbl, chan = _channel(scenario, plan)
    current = scenario.ocean.current
    heights = build_heightfield(scenario.ocean.seafloor, scenario.ocean.depth_m, scenario.site)
    collide = bool(scenario.collisions.enabled and (scenario.vehicles_per_trial > 1 or scenario.ocean.seafloor.obstacles))
    turning = any(g.model == Model.dynamic.name for g in scenario.fleet.values())  # bodies that land turned
    meshes = build_meshes(scenario, heights) if (collide or heights is not None or turning) else None
    shapes: Shapes | None = None
    if heights is not None or turning:
        shapes = landing_shapes(scenario, meshes, 0.0 if heights is None else heights.max_gradient())
    kinds = current.kinds
    profile = None
    if CurrentKind.profile.name in kinds:
        pr = current.profile
        profile = Profile(np.asarray(pr.depths_m, float), np.asarray(pr.east_mps, float), np.asarray(pr.north_mps, float))
    bodies = None
    if collide:
        bodies = BodyParams(meshes.radius_m, 2.0 * float(np.max(meshes.radius_m)), meshes.obstacles)
    clock = scenario.navigation.clock
    kernel = KernelParams(
        config=Config(scenario.time.dt_s, scenario.ocean.depth_m, scenario.ocean.sound_speed_mps,
                      usbl.bearing_sigma_rad, scenario.navigation.first_fix_s, scenario.max_steps),
        vehicles=_vehicle_params(scenario, plan),
        ship=ShipParams(plan.track_m, plan.track_s, plan.heading_rad, scenario.ship.wander_sigma_m,
                        scenario.ship.wander_tau_s),
        channel=chan,
        floor=None if heights is None else heights.record(),
        shapes=shapes,
        ou=OuParams(current.ou.sigma_mps, current.ou.tau_s) if CurrentKind.ou.name in kinds else None,
        profile=profile,
        bodies=bodies,
        previous=True if (chan is not None or bodies is not None) else None,
        faults=fault_record(scenario),
        nav=error_record(scenario),
        rays=None if chan is None else build_rays(scenario, reach_m(scenario, plan), types_only),
        dynamic=dynamic_record(scenario),
        sea=sea_record(scenario),
        calibration=calibration_record(scenario),
    )  # fmt: skip
    p = Params(
        scenario=scenario,
        seed=scenario.seed if seed is None else int(seed),
        kernel=kernel,
        group_names=tuple(scenario.fleet),
        group_index=np.repeat(np.arange(len(scenario.fleet), dtype=np.int64), [g.count for g in scenario.fleet.values()]),
        dive_sigma_mps=_per_vehicle(scenario, lambda g: g.dive_rate_sigma_mps),
        leg_failure_p=_per_vehicle(scenario, lambda g: g.body.leg_failure_probability),
        clock=(clock_drift_ppm(clock) * 1e-6, clock.drift_sign == "random", clock.sync_offset_sigma_s),
        ou_modes=current.ou.modes,
        ou_length_m=current.ou.correlation_length_m,
        heightfield=heights,
        damage_speed_mps=(scenario.collisions.damage_speed_mps
                          if scenario.collisions.outcome == Outcome.damage.name else None),  # fmt: skip
    )
    if meshes is not None:
        object.__setattr__(p, "meshes", meshes)  # already built: cache it
    return p


__all__ = ["VEHICLE_PARAMS", "ChannelParams", "Config", "Floor", "KernelParams", "Params", "ShipParams",
           "build_params"]  # fmt: skip
