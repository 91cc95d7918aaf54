# The reference free-fall platform of the study (docs/models.md 1 and 3.4): an
# unguided lander sinking at 1 m/s through 4000 m lands within about 50 m of
# its aim point. Its falling-leaf sway is modelled as white noise per axis of
# strength 50 / sqrt(4000) = 0.79 m/s (diffusion strength), which gives
# sigma = 50 m per axis (Eq. 2.2: sigma_E = sigma_w sqrt(T)). The ship tracks
# it (fixes are counted) but it cannot steer: deployment concept 1.
schema_version: 2
name: passive-reference-lander
description: Unguided free-fall reference platform, ~50 m landing error from 4000 m.
seed: 1
trials: 10000
time:
  dt_s: 1.0
ocean:
  depth_m: 4000.0
  sound_speed_mps: 1500.0
  current:
    kind: white
    sigma_m_per_sqrt_s: 0.0
navigation:
  timing: thesis_hold
  bearing_sigma_deg: 0.4
fleet:
  lander:
    count: 1
    model: passive
    dive_rate_mps: 1.0
    sway_sigma_m_per_sqrt_s: 0.7905694150420949
    control:
      law: none
scoring:
  tolerance_m: 50.0
