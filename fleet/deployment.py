"""The drop plan and the ship's track.

Targets are laid out as a point, a line or a grid; vehicles (in group order)
take them in drop order, one drop every ``drop_interval_s``. Positions are in
the local metric frame: x east, y north, metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fleet.scenario.schema import Scenario


@dataclass(frozen=True)
class Plan:
    """Per-vehicle drop plan, arrays of shape (v,) or (v, 2)."""

    target_m: np.ndarray  # (v, 2)
    release_m: np.ndarray  # (v, 2)
    drop_s: np.ndarray  # (v,)
    track_m: np.ndarray  # (w, 2) ship waypoints (one row when holding station)
    track_s: np.ndarray  # (w,) time at each waypoint


def target_layout(scenario: Scenario, n: int) -> np.ndarray:
    """(n, 2) target positions in layout order."""
    t = scenario.deployment.targets
    origin = np.asarray(t.origin_m, dtype=float)
    if t.layout == "point":
        return np.tile(origin, (n, 1))
    h = math.radians(t.heading_deg)
    along = np.array([math.sin(h), math.cos(h)])  # heading from north
    across = np.array([along[1], -along[0]])  # 90 degrees clockwise: the next row
    if t.layout == "line":
        k = np.arange(n)[:, None]
        return origin + k * t.spacing_m * along
    cols = t.columns or math.ceil(math.sqrt(n))
    k = np.arange(n)
    return origin + t.spacing_m * ((k % cols)[:, None] * along + (k // cols)[:, None] * across)


def ship_track(scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """Waypoints (w, 2) and the time the ship reaches each (w,), from time 0."""
    ship = scenario.ship
    if ship.mode == "station":
        return np.asarray([ship.station_m], dtype=float), np.zeros(1)
    pts = np.asarray(ship.waypoints_m, dtype=float)
    legs = np.hypot(*np.diff(pts, axis=0).T)
    return pts, np.concatenate([[0.0], np.cumsum(legs) / ship.speed_mps])


def ship_position(track_m: np.ndarray, track_s: np.ndarray, t_s: float) -> np.ndarray:
    """Where the track puts the ship at time t (holds at the last waypoint)."""
    return np.array([np.interp(t_s, track_s, track_m[:, a]) for a in (0, 1)])


def build_plan(scenario: Scenario) -> Plan:
    d = scenario.deployment
    n = scenario.vehicles_per_trial
    targets = target_layout(scenario, n)
    if d.order == "reverse":
        targets = targets[::-1].copy()
    drop = d.drop_interval_s * np.arange(n, dtype=float)
    track_m, track_s = ship_track(scenario)
    if d.release == "over_target":
        release = targets.copy()
    elif d.release == "aim_point":
        release = targets + np.asarray(d.aim_offset_m, dtype=float)
    else:
        release = np.array([ship_position(track_m, track_s, t) for t in drop])
    return Plan(targets, release, drop, track_m, track_s)
