# Concept 2: one-way travel time positioning (docs/concepts.md, docs/models.md 4).
# As concept 1, but the bodies carry synchronised clocks and transmit on a
# schedule (one 0.5 s slot each on the ship's one transducer), so the ship
# ranges them by one-way travel time: about twice the update rate of two-way
# interrogation, at the price of clock error (1 ms is 1.5 m of range).
# Assumptions: HiPAP 500-class accuracy (preset hipap_500); a TCXO clock
# (1 ppm drift, preset tcxo) synchronised on deck to 0.1 ms; fixes reach the
# ship as the signal arrives; the ship's GPS 0.5 m and station wander 2 m.
# Caveat (tests/concepts): against concept 1's idealised thesis_hold fixes (one per
# round trip, as if each body had the transducer to itself) it fixes less often
# (every 4 s); the twice-the-rate gain is against a shared two-way channel. Its
# smaller knowledge error in the trade is the HiPAP 500 accuracy it assumes:
# concept 1 with the same accuracy knows as well.
base: 01_tracking.yaml
name: concept-02-owtt
description: Tracked reference lander, one-way travel time fixes on synchronised clocks.
navigation:
  timing: one_way
  scheduler: slots
  preset: hipap_500
  bearing_sigma_deg: null
  max_range_m: 6000.0
  slot_s: 0.5
  clock:
    preset: tcxo
    sync_offset_sigma_s: 1.0e-4
ship:
  wander_sigma_m: 2.0
  gps_sigma_m: 0.5
