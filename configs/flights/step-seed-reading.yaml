# The seed's Fig. 6.3 step with the reading of Table 4.1 that reproduces it
# (configs/one-seed-reading.yaml): the published gains, Z integral clamped at 0.005 m·s, so
# the Z loop flies as a PD loop (ζ ≈ 0.16) with a 75-count trim. Seed: rise 1-2 s, settling
# 5-10 s. Measured (lockstep, seed 1): rise 1.97 s (z, from the start of the 1.3 s goto
# ramp), settling 5.53 s in a 2 cm band (3.47 s in 5 cm), overshoot 8.6 cm (z).
# See docs/seed-gains.md.
description: seed step, Table 4.1 read with a tight Z integral clamp (reproduces Fig. 6.3)
config: ../one-seed-reading.yaml
duration_s: 14
seed: 1
steps:
  - {at: 2.5, takeoff: all}
  - {at: 6, goto: [-0.475, 0.340, 0.750], vehicle: cf1}
expect:
  - {rise_time_below: 2.0, vehicle: cf1, after: 6}
  - {settling_time_below: 10.0, vehicle: cf1, after: 6, band_m: 0.02}
  - {overshoot_below: 0.10, vehicle: cf1, after: 6}
  - {no_crash: true}
  - {all_landed: true}
  - {stopped_before_exit: true}
