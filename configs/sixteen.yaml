# swarmctl station configuration: sixteen Crazyflies on four Crazyradio 2.0 dongles.
#
# Four per dongle, each dongle on its own channel (20 apart), the vehicles on a 4 x 4 grid
# 0.5 m apart. A Crazyradio 2.0 in inline mode carries four vehicles at 100 Hz with room to
# spare; `config check` shows the budget.
#
#   swarmctl config check configs/sixteen.yaml
#   swarmctl fly configs/sixteen.yaml --sim          # then t to take off, l to land
#
# Every key is described in docs/configuration.md.

# --- Radios -------------------------------------------------------------------------------
radios:
  - {index: 0, arc: 3}
  - {index: 1, arc: 3}
  - {index: 2, arc: 3}
  - {index: 3, arc: 3}

# --- Motion capture -----------------------------------------------------------------------
mocap:
  server: tcp://127.0.0.1:3883
  up_axis: z
  rate_hz: 100
  stale_after_s: 0.1

# --- Controller gains -----------------------------------------------------------------------
control:
  profile: default

# --- Vehicles -------------------------------------------------------------------------------
# Radio n serves cf(4n+1)..cf(4n+4) on channel 20(n+1); the addresses differ in the last byte.
vehicles:
  - {name: cf1, uri: radio://0/20/2M/E7E7E7E701, start: [-0.75, -0.75, 0.0]}
  - {name: cf2, uri: radio://0/20/2M/E7E7E7E702, start: [-0.25, -0.75, 0.0]}
  - {name: cf3, uri: radio://0/20/2M/E7E7E7E703, start: [0.25, -0.75, 0.0]}
  - {name: cf4, uri: radio://0/20/2M/E7E7E7E704, start: [0.75, -0.75, 0.0]}
  - {name: cf5, uri: radio://1/40/2M/E7E7E7E705, start: [-0.75, -0.25, 0.0]}
  - {name: cf6, uri: radio://1/40/2M/E7E7E7E706, start: [-0.25, -0.25, 0.0]}
  - {name: cf7, uri: radio://1/40/2M/E7E7E7E707, start: [0.25, -0.25, 0.0]}
  - {name: cf8, uri: radio://1/40/2M/E7E7E7E708, start: [0.75, -0.25, 0.0]}
  - {name: cf9, uri: radio://2/60/2M/E7E7E7E709, start: [-0.75, 0.25, 0.0]}
  - {name: cf10, uri: radio://2/60/2M/E7E7E7E70A, start: [-0.25, 0.25, 0.0]}
  - {name: cf11, uri: radio://2/60/2M/E7E7E7E70B, start: [0.25, 0.25, 0.0]}
  - {name: cf12, uri: radio://2/60/2M/E7E7E7E70C, start: [0.75, 0.25, 0.0]}
  - {name: cf13, uri: radio://3/80/2M/E7E7E7E70D, start: [-0.75, 0.75, 0.0]}
  - {name: cf14, uri: radio://3/80/2M/E7E7E7E70E, start: [-0.25, 0.75, 0.0]}
  - {name: cf15, uri: radio://3/80/2M/E7E7E7E70F, start: [0.25, 0.75, 0.0]}
  - {name: cf16, uri: radio://3/80/2M/E7E7E7E710, start: [0.75, 0.75, 0.0]}

# --- Flight ---------------------------------------------------------------------------------
flight:
  takeoff_height_m: 0.5
  landing_speed_mps: 0.3
  geofence: {min: [-2.0, -2.0, -0.1], max: [2.0, 2.0, 2.0]}

logging:
  directory: logs

# --- Simulator (used only with --sim) -------------------------------------------------------
sim:
  seed: 1
  dongle_model: CR2   # Crazyradio 2.0 (inline mode); PA would carry about three each
  faults: []
