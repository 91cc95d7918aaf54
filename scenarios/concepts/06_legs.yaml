# Concept 6: retractable legs (docs/concepts.md). The reference lander with
# three legs folded against the frame in the descent and deployed on landing:
# rated to level the frame on slopes up to 25 degrees (legs_max_slope_deg),
# so it stands upright on the site's rough ground where a plain frame tilts
# with the local slope. Legs fail to deploy with probability 0.02 (moving
# parts can fail; an assumption). Mass 130 kg (the legs add 10 kg).
base: 00_reference_lander.yaml
name: concept-06-legs
description: Reference lander with retractable legs on rough ground.
fleet:
  lander:
    body:
      kind: lander_legs
      mass_kg: 130.0
      legs_max_slope_deg: 25.0
      leg_failure_probability: 0.02
