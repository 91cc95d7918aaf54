# Concept 5: tracking and active control, the vertical glider (docs/concepts.md,
# docs/models.md 3.1). The study's glider: the basic kinematic model at
# 1 m/s, the proportional angle law with K = 1 on the study's thesis_hold
# fixes, no sway of its own (the study's glider is a stable hull; only the
# sea's white current moves it), the prototype's body (7.96 kg). Its
# sigma_E on the study's sea is that of scenarios/thesis/basic_kinematic.yaml.
base: site.yaml
name: concept-05-glider
description: The study's vertical glider, proportional angle control K = 1.
fleet:
  glider:
    count: 8
    model: basic
    dive_rate_mps: 1.0
    control:
      law: proportional_angle
      gain: 1.0
    body:
      kind: glider
