# Concept 1: tracking during descent (docs/concepts.md). The reference lander,
# pinged by the ship from the drop to the landing; the ship estimates where
# it landed from the time-stamped fixes (deployment.tracking: the kalman
# filter run on the ship), so no bottom survey is needed (the study: about
# 30 min per lander saved), and the ship learns the current for later drops
# (the trade's adaptive row sets deployment.release: adaptive).
# Assumptions: as concept 0; the ship stays on site until the last landing;
# the filter's current random walk of 0.002 m/s/sqrt(s) lets it follow a depth
# profile (the scenario's sea states none; a tuning knob).
base: 00_reference_lander.yaml
name: concept-01-tracking
description: Reference lander tracked by USBL during descent; landing position estimated from the fixes.
deployment:
  tracking: true
fleet:
  lander:
    control:
      current_walk_mps_per_sqrt_s: 0.002
