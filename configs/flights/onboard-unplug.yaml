# Onboard mode, dongle 1 (cf3 and cf4) unplugged mid-hover. Those two fly their own
# controllers, so nothing on the ground can stop them any more: their firmware's e-stop
# watchdog, armed by the station and kicked five times a second, stops them by itself 1 s
# after the last keepalive (crtp.md §4.4), and they drop to the floor. cf1 and cf2 on dongle 0
# keep hovering and land on command.
description: onboard, one dongle unplugged mid-hover
config: ../four-onboard.yaml
duration_s: 14
seed: 4
steps:
  - {at: 2.5, takeoff: all}
  - {at: 7, unplug: 1}
  - {at: 10, land: all}
expect:
  - {state_change: EMERGENCY, vehicles: [cf3, cf4], from: 7, until: 7.5}
  # Still flying 0.7 s after the unplug; down within the 1 s watchdog plus a 0.5 m fall.
  - {on_floor: true, vehicles: [cf3, cf4], from: 7.7, until: 8.6}
  - {no_crash: true, vehicles: [cf1, cf2]}
  - {max_tracking_error_below: 0.08, vehicles: [cf1, cf2], from: 6.5, until: 10}
  - {state_change: LANDING, vehicles: [cf1, cf2], from: 10, until: 10.1}
  - {all_landed: true, vehicles: [cf1, cf2]}
  - {stopped_before_exit: true, vehicles: [cf1, cf2]}
