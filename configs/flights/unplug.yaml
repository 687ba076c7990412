# Dongle 1 (cf3 and cf4) is unplugged mid-hover: dongle 0 switches to their channel and stops
# them at once (acked), so they are on the floor with their motors off within a second, while
# cf1 and cf2 on dongle 0 keep hovering and land on command.
description: one dongle unplugged mid-hover
config: ../four.yaml
duration_s: 14
seed: 4
steps:
  - {at: 2.5, takeoff: all}
  - {at: 7, unplug: 1}
  - {at: 10, land: all}
expect:
  - {state_change: EMERGENCY, vehicles: [cf3, cf4], from: 7, until: 7.5}
  - {stop_confirmed: true, vehicles: [cf3, cf4], from: 7, until: 7.2}
  - {on_floor: true, vehicles: [cf3, cf4], from: 7, until: 7.8}
  - {no_crash: true, vehicles: [cf1, cf2]}
  - {max_tracking_error_below: 0.10, vehicles: [cf1, cf2], from: 6.5, until: 10}
  - {state_change: LANDING, vehicles: [cf1, cf2], from: 10, until: 10.2}
  - {all_landed: true, vehicles: [cf1, cf2]}
  - {stopped_before_exit: true}
