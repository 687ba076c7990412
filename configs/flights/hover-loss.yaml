# Four vehicles hover while 30 % of every vehicle's uplink packets are lost: the station keeps
# sending at 100 Hz (a lost setpoint is replaced by the next one 10 ms later), so every vehicle
# must stay within 0.10 m of its setpoint. See docs/scripts.md.
description: hover with 30 % radio loss on every link
config: ../four.yaml
duration_s: 12
seed: 2
steps:
  - {at: 2.5, takeoff: all}
  - {at: 3, radio_loss: cf1, percent: 30}
  - {at: 3, radio_loss: cf2, percent: 30}
  - {at: 3, radio_loss: cf3, percent: 30}
  - {at: 3, radio_loss: cf4, percent: 30}
expect:
  - {max_tracking_error_below: 0.10, from: 7, until: 12}
  - {no_crash: true}
  - {no_stale_data: 100}
  - {all_landed: true}
  - {stopped_before_exit: true}
