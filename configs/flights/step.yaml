# The seed's Fig. 6.3 step response on one Crazyflie with the `default` gains.
#
# The thesis started the step from the ground; our flight states only accept a goto from the
# air, so the vehicle takes off first (at 2.5 s, once the link and TOC are surely up even on a
# fresh TOC cache; to 0.5 m over its start spot) and at t = 6 s is sent to
# X = -0.475, Y = 0.340, Z = 0.750 m. The goto is speed-limited (flight.goto_max_speed_mps),
# so the setpoint ramps over ~1.3 s; rise and settling time are measured from the ramp's start.
# Seed ranges: rise 1-2 s, settling 5-10 s. See docs/scripts.md.
description: single-vehicle step response (seed Fig. 6.3)
config: ../one.yaml
duration_s: 14
seed: 1
steps:
  - {at: 2.5, takeoff: all}
  - {at: 6, goto: [-0.475, 0.340, 0.750], vehicle: cf1}
expect:
  - {rise_time_below: 2.0, vehicle: cf1, after: 6}
  - {settling_time_below: 10.0, vehicle: cf1, after: 6, band_m: 0.05}
  - {overshoot_below: 0.10, vehicle: cf1, after: 6}
  - {max_tracking_error_below: 0.05, from: 10, until: 14}
  - {no_crash: true}
  - {all_landed: true}
  - {stopped_before_exit: true}
