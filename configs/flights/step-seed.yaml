# The seed's Fig. 6.3 step flown with Table 4.1 exactly as published (the built-in `seed`
# profile, configs/one-seed.yaml): what our station does with the unstable Z loop.
#
# ki 15000 breaks the Routh bound ki < kp·kd·S/m ≈ 5050 (sim.md §4). The take-off to 0.5 m
# overshoots to 0.97 m (t ≈ 5.3 s) and the vehicle falls back into the floor; at 6.75 s it is
# more than flight.max_tracking_error_m (0.5 m) from its setpoint and the tracking-error guard
# stops its motors (EMERGENCY). With the guards off it would bounce on the floor for good: a
# 1.46 m peak-to-peak limit cycle with a 3.5 s period (docs/seed-gains.md).
description: seed step with the published Table 4.1 gains (unstable Z)
config: ../one-seed.yaml
duration_s: 14
seed: 1
steps:
  - {at: 2.5, takeoff: all}
  - {at: 6, goto: [-0.475, 0.340, 0.750], vehicle: cf1}
expect:
  - {state_change: EMERGENCY, vehicle: cf1, from: 6.5, until: 7.0}   # measured 6.75 s
  - {final_state: EMERGENCY}
  - {stopped_before_exit: true}
