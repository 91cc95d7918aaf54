# The reference study's sea (docs/models.md 3.1, Table 3.5): 4000 m of water
# whose only motion is a white, zero-mean "current", a diffusion strength of
# 0.1 m/sqrt(s) per horizontal axis (one cell of Table 3.5), uniform sound
# speed 1500 m/s and a flat seafloor. It has no persistent current: a steady
# drift, a depth profile or a mesoscale eddy cannot appear in it, which is
# why the study's control law looks better here than in the other seas
# (docs/concepts.md, seas).
#
# A sea is a fragment of a scenario: only `ocean` (and no seafloor, which
# belongs to the site). Use it as a `base:` of a concept, or name it in a
# trade file; `fleet run` needs a full scenario.
ocean:
  depth_m: 4000.0
  sound_speed_mps: 1500.0
  current:
    kind: white
    sigma_m_per_sqrt_s: 0.1
