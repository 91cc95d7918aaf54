# Concept 3: simultaneous deployment (docs/concepts.md; the study's Figure 2-4).
# Three reference landers per target leave the ship together, 3 m apart on
# deck (per_target_spread_m); the ship tracks them, keeps the one that landed
# closest and recovers the other two (deployment.retry.recovery_s each).
# P(at least one of N within r) = 1 - (1 - p)^N for independent drops, with
# p = 1 - exp(-r^2 / (2 sigma^2)) on the seafloor (2-D). The N fall together
# and can touch in the water and on landing: contacts are counted.
# Assumptions: as concept 1 (tracking tells which one is closest).
base: 01_tracking.yaml
name: concept-03-simultaneous
description: Three reference landers per target released together; the closest is kept.
deployment:
  per_target: 3
  per_target_spread_m: 3.0
fleet:
  lander:
    count: 24
