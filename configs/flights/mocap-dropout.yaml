# One rigid body (cf2) disappears from the mocap for 2 s while four vehicles hover: cf2 must
# fail safe (FAILSAFE once its pose is older than flight.mocap_hold_after_s = 0.1 s, motors off
# once it is older than mocap_land_after_s = 1 s); the others keep hovering and land at the end.
description: mocap dropout of one body
config: ../four.yaml
duration_s: 12
seed: 3
steps:
  - {at: 2.5, takeoff: all}
  - {at: 7, mocap_dropout: cf2, duration_s: 2.0}
expect:
  - {state_change: FAILSAFE, vehicle: cf2, from: 7, until: 7.3}
  - {state_change: EMERGENCY, vehicle: cf2, from: 7.9, until: 8.3}
  - {no_crash: true, vehicles: [cf1, cf3, cf4]}
  - {max_tracking_error_below: 0.10, vehicles: [cf1, cf3, cf4], from: 6.5, until: 12}
  - {no_stale_data: 100}
  - {all_landed: true, vehicles: [cf1, cf3, cf4]}
