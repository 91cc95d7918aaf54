# Concept 4a: heavier, falls faster (docs/concepts.md). The reference frame
# with four times its submerged weight falls twice as fast (terminal speed
# grows as the square root of the weight: v = sqrt(2 W' / (rho Cd A))):
# 2.0 m/s, so a white drift of the same strength spreads it by sqrt(2) less
# (sigma = sigma_w sqrt(D / v)). Adding 1450 N of submerged weight takes
# about 170 kg of steel: mass 290 kg. The impact energy grows with the mass
# and the square of the speed (at least 4x the reference).
# Assumption: the falling-leaf sway has the same diffusion strength as the
# reference frame's (0.79 m/sqrt(s)); no tracking, no control.
base: 00_reference_lander.yaml
name: concept-04a-heavier
description: Reference frame ballasted to four times its submerged weight, falling at 2 m/s.
fleet:
  lander:
    dive_rate_mps: 2.0
    body:
      mass_kg: 290.0
