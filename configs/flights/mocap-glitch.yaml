# One rigid body (cf2) is hidden from the mocap for 0.4 s while four vehicles hover — an
# occlusion, or a mocap PC that stalls. cf2 must fail safe (FAILSAFE once its pose is older than
# flight.mocap_hold_after_s = 0.1 s: level attitude, a gentle blind descent), then, when its
# pose is back well before mocap_land_after_s = 1 s, fly back to its hover point (GOTO, then
# HOVER) instead of ending the flight. Everyone lands at the end. See docs/flight-states.md.
description: a short mocap gap of one body, and the flight goes on
config: ../four.yaml
duration_s: 12
seed: 4
steps:
  - {at: 2.5, takeoff: all}
  - {at: 7, mocap_dropout: cf2, duration_s: 0.4}
expect:
  - {state_change: FAILSAFE, vehicle: cf2, from: 7, until: 7.2}
  - {state_change: GOTO, vehicle: cf2, from: 7.35, until: 7.5}
  - {state_change: HOVER, vehicle: cf2, from: 7.4, until: 9.5}
  - {max_tracking_error_below: 0.05, vehicles: [cf2], from: 9.5, until: 12}
  - {max_tracking_error_below: 0.05, vehicles: [cf1, cf3, cf4], from: 6.5, until: 12}
  - {no_crash: true}
  - {no_stale_data: 100}
  - {all_landed: true}
