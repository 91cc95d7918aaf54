# A realistic open-ocean sea away from boundary currents, 4000 m deep.
#
# Persistent part: a depth profile, surface-intensified and decaying with
# depth, u(z) = u0 exp(-z / 700 m) + u_deep: 0.15 m/s east and 0.06 m/s north
# at the surface, 0.02 m/s east below 2 km. Near-surface speeds of
# 0.05-0.2 m/s are typical of the open ocean outside boundary currents
# (drifter climatologies: Lumpkin & Johnson 2013, J. Geophys. Res. Oceans 118,
# 2992-3006), and the decay over the upper kilometre follows the
# surface-intensified first baroclinic mode that carries most of the
# kinetic energy (Wunsch 1997, J. Phys. Oceanogr. 27, 1770-1794); a few cm/s
# of abyssal flow is typical of deep current meters. The numbers are
# representative, not one mooring: a passive body falling at 1 m/s drifts
# about 185 m east and 42 m north through it.
#
# Mesoscale part: an Ornstein-Uhlenbeck field of 0.03 m/s per axis with a
# correlation time of 2 days and a correlation length of 2 km (one length
# for x, y and depth in fleet's field: long enough that a 700 m row sees
# nearly one current, short enough to decorrelate over the water column).
# Every trial draws its own eddy; within a trial it is the same for every
# drop of the row.
#
# Small scales (internal waves, turbulence): the study's white 0.1 m/sqrt(s).
# The falling-leaf sway of a free body is the body's own (each concept's
# sway_sigma_m_per_sqrt_s), not the sea's.
ocean:
  depth_m: 4000.0
  sound_speed_mps: 1500.0
  current:
    kind: [white, profile, ou]
    sigma_m_per_sqrt_s: 0.1
    profile:
      depths_m: [0, 100, 200, 400, 700, 1000, 1500, 2000, 3000, 4000, 6000]
      east_mps: [0.170, 0.150, 0.133, 0.105, 0.075, 0.056, 0.038, 0.029, 0.022, 0.020, 0.020]
      north_mps: [0.060, 0.052, 0.045, 0.034, 0.022, 0.014, 0.007, 0.003, 0.001, 0.000, 0.000]
    ou:
      sigma_mps: 0.03
      tau_s: 172800.0
      correlation_length_m: 2000.0
      modes: 16
