# The seed's Fig. 6.3 step with the tuned gains (configs/one-tuned.yaml, tools/tune_gains.py):
# settles in under 2 s with under 2 cm of overshoot, where Table 4.1 (as read to reproduce
# Fig. 6.3) takes 3.5 s and overshoots 8.6 cm. Measured (lockstep, seed 1): rise 1.08 s,
# settling 1.35 s (5 cm band; 1.44 s in 2 cm), overshoot 1.3 cm, take-off overshoot 1.0 cm.
# Times count from the start of the 1.3 s goto ramp. See docs/seed-gains.md.
description: seed step with the tuned gains
config: ../one-tuned.yaml
duration_s: 14
seed: 1
steps:
  - {at: 2.5, takeoff: all}
  - {at: 6, goto: [-0.475, 0.340, 0.750], vehicle: cf1}
expect:
  - {overshoot_below: 0.02, vehicle: cf1, after: 2}   # the take-off step
  - {rise_time_below: 2.0, vehicle: cf1, after: 6}
  - {settling_time_below: 2.0, vehicle: cf1, after: 6, band_m: 0.05}
  - {settling_time_below: 2.0, vehicle: cf1, after: 6, band_m: 0.02}
  - {overshoot_below: 0.02, vehicle: cf1, after: 6}
  - {max_tracking_error_below: 0.02, from: 9, until: 14}
  - {no_crash: true}
  - {all_landed: true}
  - {stopped_before_exit: true}
