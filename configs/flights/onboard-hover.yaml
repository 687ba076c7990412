# Onboard mode (configs/four-onboard.yaml): the station broadcasts the mocap poses, packed, and
# sends high-level commands; each Crazyflie flies its own controller. One broadcast take-off per
# channel, a go-to of cf1 alone (unicast), then land all: each vehicle lands, its motors are
# stopped (HL stop), and the safety stop reaches every one.
description: onboard take-off, hover, go-to, land
config: ../four-onboard.yaml
duration_s: 16
seed: 4
steps:
  - {at: 4.5, takeoff: all}   # after connect: four vehicles download the whole TOC first
  - {at: 8, goto: [0.0, 0.0, 0.8], vehicle: cf1}
  - {at: 12, land: all}
expect:
  - {state_change: TAKEOFF, from: 4.5, until: 4.6}
  - {state_change: GOTO, vehicle: cf1, from: 8, until: 8.1}
  - {max_tracking_error_below: 0.08, vehicles: [cf2, cf3, cf4], from: 7, until: 12}
  - {max_tracking_error_below: 0.08, vehicle: cf1, from: 10.5, until: 12}
  - {no_crash: true}
  - {state_change: LANDING, from: 12, until: 12.1}
  - {all_landed: true}
  - {stopped_before_exit: true}
