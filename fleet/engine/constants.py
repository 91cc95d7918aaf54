"""Physical constants, model constants and engine constants, with their sources.

Everything here is a documented default; scenario files override the physical
ones. Engine constants (block size, stream ids) fix the random streams and
must not change between releases without a schema bump, or seeds stop
reproducing old results.
"""

from __future__ import annotations

# --- acoustics -------------------------------------------------------------
#: Nominal speed of sound in sea water (m/s). Ambler (2010), Eq. 2.1 and the
#: thesis simulation listing B.2 use 1500 m/s.
SOUND_SPEED_MPS = 1500.0

#: Time of the first fix in the thesis simulation (s): listing B.2 initialises
#: ``next_update = 1e-4`` so the first measurement is taken at the first step
#: with t >= 1e-4 s (docs/models.md 3.1).
THESIS_FIRST_FIX_S = 1.0e-4

# --- gravity -----------------------------------------------------------------
#: Standard acceleration of gravity (m/s^2), the conventional value (3rd CGPM, 1901; BIPM SI brochure).
#: At the sea surface it ranges 9.780-9.832 m/s^2 from the equator to the poles: weights and buoyancies
#: scale with it together, so a net weight is off by the same 0.3 % at most. The one value fleet uses.
GRAVITY_MPS2 = 9.80665

# --- water -------------------------------------------------------------------
#: Density of sea water (kg/m^3): 1025 is the usual reference value (salinity 35,
#: about 15 degC at the surface; TEOS-10, IOC/SCOR/IAPSO 2010). It grows by about
#: 2 % with the pressure at 4000 m; a scenario sets its own (ocean.density_kg_per_m3).
SEAWATER_DENSITY_KG_PER_M3 = 1025.0

# --- extended kinematic model (Ambler 2010, Eq. 3.8-3.16) ------------------
#: Quadratic fit of lateral speed against dive rate, |xdot| = a zdot^2 + b zdot + c,
#: for the 1 m/s prototype (Eq. 3.9; docs/models.md 3.2). Solving for zdot gives
#: zdot = -(b + sqrt(b^2 - 4 a c + 4 a |xdot|)) / (2 a): 1 m/s at xdot = 0 and
#: 0.55 m/s at the curve's maximum lateral speed of 0.5 m/s.
EXTENDED_A = 2.0 / (-0.81)
EXTENDED_B = -1.1 * EXTENDED_A
EXTENDED_C = 0.1 * EXTENDED_A
#: Lateral speed at the vertex of that curve, as a fraction of the nominal dive
#: rate: the largest lateral speed the glider can reach (0.5 m/s at 1 m/s).
EXTENDED_MAX_LATERAL_FRACTION = -(EXTENDED_B**2) / (4.0 * EXTENDED_A) + EXTENDED_C

#: Low-pass filter time constant of the extended model (s), Eq. 3.14.
THESIS_FILTER_TAU_S = 26.6

# --- passive landers (docs/models.md 3.4) ---------------------------------------
#: White-noise sway strength that gives the reference platform's ~50 m landing
#: error from 4000 m at 1 m/s: 50 / sqrt(4000) (m/s, diffusion strength).
REFERENCE_LANDER_SWAY_MPS = 50.0 / 4000.0**0.5

# --- engine ------------------------------------------------------------------
#: Trials per random-stream block. Each block of trials draws from its own
#: streams, keyed by (seed, block index, subsystem), so results do not depend
#: on how blocks are shared among workers (docs/decisions/0001).
BLOCK_TRIALS = 1000

#: Subsystem ids of the random streams (part of the stream key; never reuse).
STREAM_PROCESS = 0  # ocean current and sway noise
STREAM_MEASUREMENT = 1  # USBL bearing noise (thesis_hold)
STREAM_SHIP = 2  # ship station-keeping wander
STREAM_CHANNEL = 3  # USBL measurement, loss and outliers on the shared channel
STREAM_CLOCK = 4  # vehicle clock offsets and drifts
STREAM_LANDING = 5  # legs failing to deploy
STREAM_COLLISION = 6  # damage from contacts
STREAM_BALLAST = 7  # each vehicle's own nominal dive rate
STREAM_CURRENT = 8  # the shared current field (modes and their OU amplitudes)
STREAM_FAULT = 9  # injected faults: which vehicles fail, the keys of their per-fix draws
STREAM_NAVIGATION = 10  # systematic USBL errors: per-trial mounting, white attitude and heading, jitter
STREAM_CAMERA = 11  # the camera laws' pixel noise (fleet.guidance.camera_law)
STREAM_CALIBRATION = 13  # a seabed reference's survey fixes, per trial (fleet.physics.acoustics.calibration)
STREAM_SITE = 14  # where each trial's row sits on the site (deployment.targets.origin_spread_m)
STREAM_RETRY = 12  # the key of a retry's own streams (fleet.engine.attempts): (RETRY, attempt) after the subsystem

#: Default limit on simulated time, as a multiple of the slowest nominal
#: descent time D / zdot, when the scenario gives none.
DEFAULT_MAX_DURATION_FACTOR = 4.0
