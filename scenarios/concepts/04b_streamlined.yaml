# Concept 4b: streamlined, falls straighter (docs/concepts.md). A slender,
# fin-stabilised body (2.0 m long, 0.35 m in diameter, frontal area
# 0.096 m^2, drag coefficient about 0.3 on it) instead of the frame. Fins
# keep it pointing down, so the falling-leaf oscillation that drives the
# frame's sway is suppressed: sway one third of the frame's, 0.26 m/sqrt(s)
# (an assumption, not a measurement: sweep it). It is trimmed to fall at
# 2.0 m/s (a submerged weight of 1/2 rho Cd A v^2 = 59 N); untrimmed at the
# frame's weight it would fall at 5.7 m/s and strike far harder.
# No tracking, no control; its position on the bottom is surveyed.
base: 00_reference_lander.yaml
name: concept-04b-streamlined
description: Slender fin-stabilised body, less sway, falling at 2 m/s.
fleet:
  lander:
    dive_rate_mps: 2.0
    sway_sigma_m_per_sqrt_s: 0.26
    body:
      kind: glider
      mass_kg: 120.0
      length_m: 2.0
      diameter_m: 0.35
      span_m: 0.8
