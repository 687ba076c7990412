# Onboard mode, dongle 1 (cf3 and cf4) unplugged mid-hover. Those two fly their own
# controllers: dongle 0 switches to their channel and stops them at once (acked, as offboard:
# radio/takeover.py), and they drop to the floor. Had that stop not got through, their
# firmware's e-stop watchdog, armed by the station and kicked five times a second, would have
# stopped them 1 s after the last keepalive (crtp.md §4.4). cf1 and cf2 on dongle 0 keep
# hovering and land on command.
description: onboard, one dongle unplugged mid-hover
config: ../four-onboard.yaml
duration_s: 16
seed: 4
steps:
  - {at: 4.5, takeoff: all}   # after connect: four vehicles download the whole TOC first
  - {at: 9, unplug: 1}
  - {at: 12, land: all}
expect:
  - {state_change: EMERGENCY, vehicles: [cf3, cf4], from: 9, until: 9.5}
  # Stopped by dongle 0 within 0.2 s, on the floor within 0.8 s of the unplug.
  - {stop_confirmed: true, vehicles: [cf3, cf4], from: 9, until: 9.2}
  - {on_floor: true, vehicles: [cf3, cf4], from: 9, until: 9.8}
  - {no_crash: true, vehicles: [cf1, cf2]}
  - {max_tracking_error_below: 0.08, vehicles: [cf1, cf2], from: 8.5, until: 12}
  - {state_change: LANDING, vehicles: [cf1, cf2], from: 12, until: 12.1}
  - {all_landed: true, vehicles: [cf1, cf2]}
  - {stopped_before_exit: true, vehicles: [cf1, cf2]}
