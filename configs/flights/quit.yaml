# `q` during a hover: the station lands everything, exits once all are on the floor, and its
# safety stop sends every vehicle stop setpoints (and the e-stop broadcast) before the radios
# close.
description: quit key during flight
config: ../four.yaml
duration_s: 16
seed: 5
steps:
  - {at: 2.5, takeoff: all}
  - {at: 7, key: q}
expect:
  - {state_change: LANDING, from: 7, until: 7.2}
  - {all_landed: true}
  - {no_crash: true}
  - {stopped_before_exit: true}
