# A strong-current sea: the edge of a western boundary current or a large
# eddy (surface speeds of 0.5-2 m/s; e.g. the Gulf Stream and the Loop
# Current, whose cores exceed 1.5 m/s), here 0.6 m/s east at the surface
# decaying over 500 m, 0.2 m/s north, and 0.05 m/s east at depth. A passive
# body falling at 1 m/s drifts about 500 m east and 100 m north. The same
# mesoscale OU part and small-scale white noise as the deep-ocean sea
# (deep_ocean.yaml). A glider limited to 0.5 m/s cannot hold station
# against the surface layer: it must make up the drift lower down.
ocean:
  depth_m: 4000.0
  sound_speed_mps: 1500.0
  current:
    kind: [white, profile, ou]
    sigma_m_per_sqrt_s: 0.1
    profile:
      depths_m: [0, 100, 250, 500, 750, 1000, 1500, 2000, 3000, 4000, 6000]
      east_mps: [0.650, 0.541, 0.414, 0.271, 0.184, 0.131, 0.080, 0.061, 0.051, 0.050, 0.050]
      north_mps: [0.200, 0.164, 0.121, 0.074, 0.045, 0.027, 0.010, 0.004, 0.000, 0.000, 0.000]
    ou:
      sigma_mps: 0.03
      tau_s: 172800.0
      correlation_length_m: 2000.0
      modes: 16
