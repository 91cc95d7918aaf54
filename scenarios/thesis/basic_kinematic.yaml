# The reference study's basic kinematic model (Ambler 2010, section 3.1,
# listing B.2; docs/models.md 3.1), set up exactly as the study did: D = 4000 m,
# dive rate 1 m/s, c = 1500 m/s, dt = 1 s, K = 1, one vehicle per trial,
# ship directly above the target. Noise levels are one cell of Table 3.5;
# sweep them with --set ocean.current.sigma_m_per_sqrt_s=... navigation.bearing_sigma_deg=...
schema_version: 2
name: thesis-basic-kinematic
description: Basic kinematic vertical glider, proportional angle control, K = 1.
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
    model: basic
    dive_rate_mps: 1.0
    control:
      law: proportional_angle
      gain: 1.0
      filter_tau_s: 0.0
scoring:
  tolerance_m: 5.0
