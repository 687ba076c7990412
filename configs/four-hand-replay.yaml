# swarmctl station configuration: the gesture demo of configs/four.yaml, led by a recorded hand.
#
# The same four Crazyflies on two dongles, but the simulated "hand" body follows a VRPN
# recording (recordings/hand-gesture.vrpn, made with tools/record_hand_gesture.py; record your
# own with `swarmctl mocap --server ADDRESS --body hand --record hand.vrpn`): it rises above
# 1.6 m at 4.5-5 s, so the swarm takes off, and drops below 0.4 m at 11-11.5 s, so it lands.
#
#   swarmctl fly configs/four-hand-replay.yaml --sim --lockstep --duration 18
#   swarmctl fly --sim --lockstep --script configs/flights/gesture-replay.yaml
#
# Every key is described in docs/configuration.md.

radios:
  - {index: 0, arc: 3, power: 3}
  - {index: 1, arc: 3}

mocap:
  server: tcp://127.0.0.1:3883
  up_axis: z          # the recording is z-up, like this configuration's mocap frame
  rate_hz: 100
  stale_after_s: 0.1
  body_mode: trackers

control:
  profile: default

vehicles:
  - {name: cf1, uri: radio://0/80/2M/E7E7E7E701, body: cf1, start: [-0.5, -0.5, 0.0]}
  - {name: cf2, uri: radio://0/80/2M/E7E7E7E702, body: cf2, start: [0.5, -0.5, 0.0]}
  - {name: cf3, uri: radio://1/90/2M/E7E7E7E703, body: cf3, start: [-0.5, 0.5, 0.0]}
  - {name: cf4, uri: radio://1/90/2M/E7E7E7E704, body: cf4, start: [0.5, 0.5, 0.0]}

flight:
  takeoff_height_m: 0.5
  landing_speed_mps: 0.3
  geofence: {min: [-2.0, -2.0, -0.1], max: [2.0, 2.0, 2.0]}
  gesture: {body: hand, takeoff_above_m: 1.6, land_below_m: 0.4}

logging:
  directory: logs

sim:
  seed: 1
  dongle_model: PA
  # The hand plays its recording from the moment the simulated world starts; relative paths
  # are relative to this file.
  bodies:
    - {name: hand, replay: recordings/hand-gesture.vrpn}
  faults: []
