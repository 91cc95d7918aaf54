"""Control laws of the reference study (MODELS.md 3.1, 3.2, 5).

Compiled helpers called per vehicle and axis from the engine kernel.
"""

from __future__ import annotations

import math

from numba import njit

from fleet.guidance import LAW_PROPORTIONAL_ANGLE


@njit(inline="always", cache=True)
def low_pass(filtered: float, measured: float, kf: float) -> float:
    """First-order filter, Eq. 3.14: (1 - Kf) a_f + Kf a_m (Kf = 1: no filter)."""
    return (1.0 - kf) * filtered + kf * measured


def filter_coefficient(tau_s: float, dt_s: float) -> float:
    """Kf = dt / (tau + dt); 1 when tau = 0 (filter off)."""
    return dt_s / (tau_s + dt_s)


@njit(inline="always", cache=True)
def command(law: int, gain: float, angle_rad: float, ref_speed_mps: float) -> float:
    """Commanded lateral velocity on one axis (m/s).

    proportional_angle: -K * alpha * zdot_ref (Eq. 3.6); none: 0.
    """
    if law == LAW_PROPORTIONAL_ANGLE:
        return -gain * angle_rad * ref_speed_mps
    return 0.0


@njit(inline="always", cache=True)
def saturate(vx: float, vy: float, vmax: float) -> tuple[float, float, float]:
    """Limit the horizontal speed's magnitude to ``vmax``; return (vx, vy, speed^2).

    The square root is taken only when the speed saturates (hot path).
    """
    speed2 = vx * vx + vy * vy
    if speed2 > vmax * vmax:
        s = vmax / math.sqrt(speed2)
        return vx * s, vy * s, vmax * vmax
    return vx, vy, speed2
