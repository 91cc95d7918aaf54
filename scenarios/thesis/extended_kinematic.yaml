# The reference study's extended kinematic model (Ambler 2010, Eq. 3.8-3.16;
# docs/models.md 3.2): dive rate falls with lateral speed (1 m/s at rest, 0.55 m/s
# at 0.5 m/s), lateral speed saturated at Xmax = 0.5 m/s, and a first-order
# low-pass filter (tau = 26.6 s) on the measured angle. Otherwise as the
# basic model: D = 4000 m, c = 1500 m/s, dt = 1 s, K = 1, ship above target.
# Note: the published extended table does not follow from these equations
# (see `fleet reproduce` and docs/models.md 3.2).
schema_version: 2
name: thesis-extended-kinematic
description: Extended kinematic vertical glider, filtered proportional angle control, K = 1.
seed: 1
trials: 10000
time:
  dt_s: 1.0
ocean:
  depth_m: 4000.0
  sound_speed_mps: 1500.0
  current:
    kind: white
    sigma_m_per_sqrt_s: 0.1
navigation:
  timing: thesis_hold
  bearing_sigma_deg: 0.4
  first_fix_s: 1.0e-4
fleet:
  glider:
    count: 1
    model: extended
    dive_rate_mps: 1.0
    max_lateral_speed_mps: 0.5
    control:
      law: proportional_angle
      gain: 1.0
      filter_tau_s: 26.6
scoring:
  tolerance_m: 5.0
