# The site every concept of the trade study deploys to (docs/concepts.md):
# a row of 8 targets 100 m apart, 4000 m down, on a rough seafloor, from one
# ship that steams along the row and drops over each target every 600 s.
# A fragment: the concepts name it as their `base:` and add their vehicles;
# its own base is the study's sea, which the trade swaps for the others.
#
# Navigation as fielded: the ship's one transducer interrogates the bodies
# in turn (two_way, round robin) on the shared channel, the fixes reach the
# bodies by a downlink broadcast, and a transponder locks out for 1 s after
# a reply (the schema's "about a second": an assumption, check the
# transponder's manual). Concepts 2 and 7 use one-way slots instead.
#   USBL: Kongsberg HiPAP 502 (preset hipap_502: 0.06 deg angle, 0.02 m
#     range, Kongsberg 400578/D, 2016; fleet/physics/acoustics/presets.py).
#   Mounting residual after calibration: 0.05 deg per axis (one sigma, drawn
#     per trial). We found no published post-calibration residual for these
#     systems; 0.05 deg is an assumption, just below the 0.06 deg accuracy of
#     one fix (a calibration averages many fixes, but its reference
#     position, the sound speed and the motion sensor limit it). At 4000 m
#     it moves a landing by up to beta D = 3.5 m (x K/(K + 1) under the
#     study's law). scenarios/trade/robust.yaml spans 0.01-0.15 deg.
#   Motion sensor: iXblue Octans class (data sheet: roll and pitch 0.01 deg,
#     heading 0.1 deg secant latitude): attitude_sigma_deg 0.01 and
#     heading_sigma_deg 0.1 (the latitude factor is 1 at the equator, 1.41
#     at 45 degrees; a site at high latitude should raise it).
#   Sound speed: Munk's canonical profile (axis 1300 m, 1500 m/s), and the
#     ship corrects its fixes for ray bending (ray_bending_correction).
# The study's own navigation (thesis_hold: every body fixed once per round
# trip as if it had the transducer to itself, no latency, 0.4 deg white
# bearing noise, no bias, straight rays) remains in the trade as the
# +study_idealisation variants.
#
# Seafloor: a seeded Gaussian random terrain of h = 4 m RMS height and
# L = 40 m correlation length (covariance exp(-r^2 / L^2)), rough
# continental-slope ground, the same terrain in every concept. Its gradient
# has sqrt(2) h / L = 0.141 RMS per axis, so the slope under a point is
# Rayleigh-distributed: median atan(0.141 sqrt(2 ln 2)) = 9.4 degrees, mean
# atan(0.141 sqrt(pi / 2)) = 10.0, 90th percentile atan(0.141 sqrt(2 ln 10))
# = 16.9 (tests/unit/test_site_placement.py checks the targets' slopes
# against it). Targets across the site: each trial places the row anywhere
# within +/- 400 m (east and north) of its nominal place
# (deployment.targets.origin_spread_m), so P(upright) is the vehicle's on
# this kind of floor, not on the eight spots under one fixed row (the
# trade's report gives the slopes the targets met). The placements are
# drawn from the trade's seed, so every concept meets the same ones. The
# grid's half-width, 1400 m, holds the moved row: 700 m of row + 400 m +
# 200 m of drift (5 % of the depth) = 1300 m. The study's sea is flat; the
# site is not: its roughness changes landing depths by metres, not placement.
base: ../seas/study.yaml
schema_version: 2
name: trade-site
seed: 1
trials: 200
time:
  dt_s: 1.0
ocean:
  seafloor:
    kind: fractal
    rms_height_m: 4.0
    correlation_length_m: 40.0
    seed: 11
    extent_m: 1400.0
    resolution_m: 4.0
  sound_speed_profile:
    kind: munk
navigation:
  timing: two_way
  preset: hipap_502
  lockout_s: 1.0
  ray_bending_correction: true
  errors:
    mounting_sigma_deg: 0.05
    attitude_sigma_deg: 0.01
    heading_sigma_deg: 0.1
ship:
  mode: track
  waypoints_m: [[0.0, 0.0], [700.0, 0.0]]
  speed_mps: 0.16666666666666666
deployment:
  drop_interval_s: 600.0
  release: over_target
  targets:
    layout: line
    spacing_m: 100.0
    heading_deg: 90.0
    origin_spread_m: 400.0
  retry:
    # a lander outside the tolerance is recovered and redeployed, at most 3 attempts in all
    max_attempts: 3
    recovery_s: 5400.0
    redeploy_s: 1800.0
collisions:
  enabled: true
  outcome: record
scoring:
  # the study's goal: 5 m; its reference platform: about 50 m
  tolerance_m: 5.0
  max_tilt_deg: 10.0
  min_separation_m: 2.0
operations:
  day_rate_usd: 40000.0
  survey_s: 1800.0
  drop_s: 600.0
  body_cost_usd: 500.0
