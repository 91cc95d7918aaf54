# The site every concept of the trade study deploys to (docs/concepts.md):
# a row of 8 targets 100 m apart, 4000 m down, on a rough seafloor, from one
# ship that steams along the row and drops over each target every 600 s.
# A fragment: the concepts name it as their `base:` and add their vehicles;
# its own base is the study's sea, which the trade swaps for the others.
#
# Navigation: the study's (thesis_hold, 0.4 deg bearing noise): every body
# is fixed once per round trip of sound, as if it had the transducer to
# itself, with no latency. An idealisation the study made; concepts 2 and 7
# replace it with the shared one-way channel of a real USBL.
#
# Seafloor: a seeded Gaussian random terrain of 4 m RMS height and 40 m
# correlation length (slopes of about 10-15 degrees, rough continental-slope
# ground), the same in every trial and every concept, so upright rates
# compare. The study's sea is flat; the site is not: its roughness changes
# landing depths by metres, not placement.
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
    extent_m: 1200.0
    resolution_m: 4.0
navigation:
  timing: thesis_hold
  bearing_sigma_deg: 0.4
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
