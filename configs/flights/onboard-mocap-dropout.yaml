# Onboard mode, one rigid body (cf2) hidden from the mocap for 2 s while four vehicles hover.
# Its pose is no longer broadcast once it is older than mocap.stale_after_s, and the station
# sends cf2 a high-level land (FAILSAFE: it descends on its own estimate, blind); once the
# pose is older than flight.mocap_land_after_s = 1 s its motors are stopped (EMERGENCY, HL
# stop). The others keep hovering on their own broadcast poses and land at the end.
description: onboard, mocap dropout of one body
config: ../four-onboard.yaml
duration_s: 15
seed: 3
steps:
  - {at: 4.5, takeoff: all}   # after connect: four vehicles download the whole TOC first
  - {at: 9, mocap_dropout: cf2, duration_s: 2.0}
expect:
  - {state_change: FAILSAFE, vehicle: cf2, from: 9, until: 9.3}
  - {state_change: EMERGENCY, vehicle: cf2, from: 9.9, until: 10.3}
  # Hidden until 11 s: on the floor (not flying) as soon as it is seen again.
  - {on_floor: true, vehicle: cf2, from: 9.1, until: 11.1}
  - {no_crash: true, vehicles: [cf1, cf3, cf4]}
  - {max_tracking_error_below: 0.08, vehicles: [cf1, cf3, cf4], from: 8.5, until: 14}
  - {all_landed: true, vehicles: [cf1, cf3, cf4]}
