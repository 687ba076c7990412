# configs/flights/step-tuned.yaml with 30 % of cf1's uplink packets lost from t = 3 s: the
# tuned gains must keep their step figures (the station sends at 100 Hz, so a lost setpoint is
# replaced 10 ms later). Measured (lockstep, seed 2): settling 1.34 s (5 cm; 1.43 s in 2 cm),
# overshoot 1.3 cm, the same as without loss. See docs/seed-gains.md.
description: seed step with the tuned gains and 30 % uplink loss
config: ../one-tuned.yaml
duration_s: 14
seed: 2
steps:
  - {at: 2.5, takeoff: all}
  - {at: 3, radio_loss: cf1, percent: 30}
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
