"""Currents behind one interface: per-vehicle white noise, a shared OU field, a depth profile.

* white: the reference study's process noise, independent per vehicle (in the
  engine's move step, with the vehicle's own sway);
* ou: a current that belongs to the water. Each trial holds a random Fourier
  field u(p, t) = sqrt(2 / M) sum_m a_m(t) cos(k_m . p + phi_m), with wave
  vectors k_m ~ N(0, I / L^2) over p = (x, y, depth), phases uniform and each
  mode's amplitude a_m (2-D) an Ornstein-Uhlenbeck process of standard
  deviation sigma and correlation time tau. Then E[u] = 0, the variance per
  axis is sigma^2, and Cov(u(p), u(p')) = sigma^2 exp(-|p - p'|^2 / (2 L^2))
  in expectation over the field (Rahimi and Recht 2007, random features for
  a Gaussian kernel): vehicles at one place feel one current, and the
  correlation falls off with separation over L;
* profile: a mean current interpolated in depth from a table.

Compiled helpers are called per vehicle from the engine's step.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(inline="always", cache=True)
def field_velocity(kvec, phase, amp, i, x, y, d):
    """The shared field's velocity (u east, v north) in trial i at (x, y, depth d)."""
    m = phase.shape[1]
    u = 0.0
    v = 0.0
    for q in range(m):
        c = math.cos(kvec[i, q, 0] * x + kvec[i, q, 1] * y + kvec[i, q, 2] * d + phase[i, q])
        u += amp[i, q, 0] * c
        v += amp[i, q, 1] * c
    norm = math.sqrt(2.0 / m)
    return u * norm, v * norm


@njit(inline="always", cache=True)
def profile_velocity(depths, east, north, d):
    """The table's current at depth d (linear, held beyond the ends)."""
    n = depths.shape[0]
    if d <= depths[0]:
        return east[0], north[0]
    for q in range(1, n):
        if d <= depths[q]:
            f = (d - depths[q - 1]) / (depths[q] - depths[q - 1])
            return east[q - 1] + f * (east[q] - east[q - 1]), north[q - 1] + f * (north[q] - north[q - 1])
    return east[n - 1], north[n - 1]


def init_field(n: int, modes: int, sigma: float, length: float, g: np.random.Generator):
    """(kvec (n, M, 3), phase (n, M), amp (n, M, 2)) of a trial's field, amplitudes stationary."""
    kvec = g.standard_normal((n, modes, 3)) / length
    phase = g.uniform(0.0, 2 * np.pi, (n, modes))
    amp = sigma * g.standard_normal((n, modes, 2))
    return kvec, phase, amp
