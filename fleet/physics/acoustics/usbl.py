"""USBL bearing measurement and the thesis sample-and-hold timing (docs/models.md 3.1).

Compiled helpers called per vehicle from the engine kernel. Angles in
radians; ``depth_m`` positive down from the ship's transducer.
"""

from __future__ import annotations

import math

from fleet.engine.jit import compiled


@compiled
def true_angle(offset_m: float, depth_m: float) -> float:
    """Angle from the vertical under the ship, atan(x / depth) (Eq. 3.3).

    ``atan(x / d)`` equals ``atan2(x, d)`` for d > 0 and is cheaper; at the
    surface (d = 0) the atan2 limit is used.
    """
    if depth_m > 0.0:
        return math.atan(offset_m / depth_m)
    return math.atan2(offset_m, depth_m)


@compiled(inline=True)
def seen_from_target(angle: float, ship_from_target_m: float, depth_m: float) -> float:
    """A thesis_hold fix's measured ``angle`` seen from above the vehicle's target at the fix's depth: the
    angle itself when the ship is over the target, else the angle of the measured offset
    (ship_from_target_m + depth_m tan(angle)) at ``depth_m``."""
    if ship_from_target_m == 0.0:
        return angle
    return true_angle(ship_from_target_m + depth_m * math.tan(angle), depth_m)


@compiled
def thesis_next_fix(t_s: float, depth_m: float, sound_speed_mps: float) -> float:
    """Next fix time after one taken at ``t_s``: the two-way travel time later."""
    return t_s + 2.0 * depth_m / sound_speed_mps
