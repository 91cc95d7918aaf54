# fleet's built-in default scenario: the reference study's basic kinematic
# glider (Ambler 2010, section 3.1) with moderate current and bearing noise.
schema_version: 2
name: default-basic-glider
description: >
  One glider per trial dropped from a ship holding station above its target,
  4000 m deep, steering with the proportional angle law on USBL fixes.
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
fleet:
  glider:
    count: 1
    model: basic
    dive_rate_mps: 1.0
    control:
      law: proportional_angle
      gain: 1.0
scoring:
  tolerance_m: 5.0
