# swarmctl station configuration: 49 Crazyflies in a 7 x 7 grid, flying onboard.
#
# Three Crazyradio PA dongles, 17 + 16 + 16 vehicles, each dongle on its own channel. In onboard
# mode (control.mode: onboard) each Crazyflie runs its own position controller on the poses
# the station broadcasts — packed, four per packet, one broadcast per dongle per mocap frame —
# and flies high-level commands: a swarm-wide take-off, land or trajectory start is one
# broadcast per channel. The station arms every vehicle's e-stop watchdog and kicks it while
# it runs; a vehicle it no longer reaches stops by itself within 1 s.
#
#   swarmctl config check configs/swarm49.yaml     # validate and show the radio budget
#   swarmctl fly --sim --lockstep --script configs/flights/figure8-49.yaml
#
# Every key is described in docs/configuration.md. The grid is 0.6 m apart: vehicles flying the
# same trajectory relative to their own starts keep that distance all the way.

radios:
  - {index: 0, arc: 3, power: 3}
  - {index: 1, arc: 3, power: 3}
  - {index: 2, arc: 3, power: 3}

mocap:
  server: tcp://127.0.0.1:3883
  up_axis: z
  # 50 Hz, not 100: a PA sending 17 vehicles' packed positions at 100 Hz spends 80 % of its air
  # time on them (swarmctl config check), leaving too little for trajectory uploads and
  # telemetry; at 50 Hz it keeps more than half. The vehicles' own estimators fuse 50 Hz fine.
  rate_hz: 50
  stale_after_s: 0.1
  body_mode: trackers

control:
  profile: default
  mode: onboard
  broadcast: positions
  # The Mellinger controller flies the high-level planner's whole setpoint (position, velocity
  # and acceleration): the firmware's default PID trails a moving setpoint by about 0.5 s.
  firmware_params: {stabilizer.controller: 2}

vehicles:
  - {name: cf01, uri: radio://0/20/2M/E7E7E7E701, start: [-1.8, -1.8, 0.0]}
  - {name: cf02, uri: radio://0/20/2M/E7E7E7E702, start: [-1.2, -1.8, 0.0]}
  - {name: cf03, uri: radio://0/20/2M/E7E7E7E703, start: [-0.6, -1.8, 0.0]}
  - {name: cf04, uri: radio://0/20/2M/E7E7E7E704, start: [-0.0, -1.8, 0.0]}
  - {name: cf05, uri: radio://0/20/2M/E7E7E7E705, start: [0.6, -1.8, 0.0]}
  - {name: cf06, uri: radio://0/20/2M/E7E7E7E706, start: [1.2, -1.8, 0.0]}
  - {name: cf07, uri: radio://0/20/2M/E7E7E7E707, start: [1.8, -1.8, 0.0]}
  - {name: cf08, uri: radio://0/20/2M/E7E7E7E708, start: [-1.8, -1.2, 0.0]}
  - {name: cf09, uri: radio://0/20/2M/E7E7E7E709, start: [-1.2, -1.2, 0.0]}
  - {name: cf10, uri: radio://0/20/2M/E7E7E7E70A, start: [-0.6, -1.2, 0.0]}
  - {name: cf11, uri: radio://0/20/2M/E7E7E7E70B, start: [-0.0, -1.2, 0.0]}
  - {name: cf12, uri: radio://0/20/2M/E7E7E7E70C, start: [0.6, -1.2, 0.0]}
  - {name: cf13, uri: radio://0/20/2M/E7E7E7E70D, start: [1.2, -1.2, 0.0]}
  - {name: cf14, uri: radio://0/20/2M/E7E7E7E70E, start: [1.8, -1.2, 0.0]}
  - {name: cf15, uri: radio://0/20/2M/E7E7E7E70F, start: [-1.8, -0.6, 0.0]}
  - {name: cf16, uri: radio://0/20/2M/E7E7E7E710, start: [-1.2, -0.6, 0.0]}
  - {name: cf17, uri: radio://0/20/2M/E7E7E7E711, start: [-0.6, -0.6, 0.0]}
  - {name: cf18, uri: radio://1/50/2M/E7E7E7E712, start: [-0.0, -0.6, 0.0]}
  - {name: cf19, uri: radio://1/50/2M/E7E7E7E713, start: [0.6, -0.6, 0.0]}
  - {name: cf20, uri: radio://1/50/2M/E7E7E7E714, start: [1.2, -0.6, 0.0]}
  - {name: cf21, uri: radio://1/50/2M/E7E7E7E715, start: [1.8, -0.6, 0.0]}
  - {name: cf22, uri: radio://1/50/2M/E7E7E7E716, start: [-1.8, -0.0, 0.0]}
  - {name: cf23, uri: radio://1/50/2M/E7E7E7E717, start: [-1.2, -0.0, 0.0]}
  - {name: cf24, uri: radio://1/50/2M/E7E7E7E718, start: [-0.6, -0.0, 0.0]}
  - {name: cf25, uri: radio://1/50/2M/E7E7E7E719, start: [-0.0, -0.0, 0.0]}
  - {name: cf26, uri: radio://1/50/2M/E7E7E7E71A, start: [0.6, -0.0, 0.0]}
  - {name: cf27, uri: radio://1/50/2M/E7E7E7E71B, start: [1.2, -0.0, 0.0]}
  - {name: cf28, uri: radio://1/50/2M/E7E7E7E71C, start: [1.8, -0.0, 0.0]}
  - {name: cf29, uri: radio://1/50/2M/E7E7E7E71D, start: [-1.8, 0.6, 0.0]}
  - {name: cf30, uri: radio://1/50/2M/E7E7E7E71E, start: [-1.2, 0.6, 0.0]}
  - {name: cf31, uri: radio://1/50/2M/E7E7E7E71F, start: [-0.6, 0.6, 0.0]}
  - {name: cf32, uri: radio://1/50/2M/E7E7E7E720, start: [-0.0, 0.6, 0.0]}
  - {name: cf33, uri: radio://1/50/2M/E7E7E7E721, start: [0.6, 0.6, 0.0]}
  - {name: cf34, uri: radio://2/80/2M/E7E7E7E722, start: [1.2, 0.6, 0.0]}
  - {name: cf35, uri: radio://2/80/2M/E7E7E7E723, start: [1.8, 0.6, 0.0]}
  - {name: cf36, uri: radio://2/80/2M/E7E7E7E724, start: [-1.8, 1.2, 0.0]}
  - {name: cf37, uri: radio://2/80/2M/E7E7E7E725, start: [-1.2, 1.2, 0.0]}
  - {name: cf38, uri: radio://2/80/2M/E7E7E7E726, start: [-0.6, 1.2, 0.0]}
  - {name: cf39, uri: radio://2/80/2M/E7E7E7E727, start: [-0.0, 1.2, 0.0]}
  - {name: cf40, uri: radio://2/80/2M/E7E7E7E728, start: [0.6, 1.2, 0.0]}
  - {name: cf41, uri: radio://2/80/2M/E7E7E7E729, start: [1.2, 1.2, 0.0]}
  - {name: cf42, uri: radio://2/80/2M/E7E7E7E72A, start: [1.8, 1.2, 0.0]}
  - {name: cf43, uri: radio://2/80/2M/E7E7E7E72B, start: [-1.8, 1.8, 0.0]}
  - {name: cf44, uri: radio://2/80/2M/E7E7E7E72C, start: [-1.2, 1.8, 0.0]}
  - {name: cf45, uri: radio://2/80/2M/E7E7E7E72D, start: [-0.6, 1.8, 0.0]}
  - {name: cf46, uri: radio://2/80/2M/E7E7E7E72E, start: [-0.0, 1.8, 0.0]}
  - {name: cf47, uri: radio://2/80/2M/E7E7E7E72F, start: [0.6, 1.8, 0.0]}
  - {name: cf48, uri: radio://2/80/2M/E7E7E7E730, start: [1.2, 1.8, 0.0]}
  - {name: cf49, uri: radio://2/80/2M/E7E7E7E731, start: [1.8, 1.8, 0.0]}

flight:
  takeoff_height_m: 0.5
  landing_speed_mps: 0.3
  geofence: {min: [-3.0, -3.0, -0.1], max: [3.0, 3.0, 2.0]}

logging:
  directory: logs

sim:
  seed: 1
  dongle_model: PA
  mocap_rate_hz: 50
  faults: []
