# swarmctl station configuration: a ten-Crazyflie test rig on one dongle.
#
# The layout of the swarm test rig cflib's own system tests run against
# (sys_test/swarm_test_rig): ten Crazyflies on one Crazyradio, all on channel 42 at 2M, with
# addresses E7E7E74201 ... E7E7E7420A. Run cflib scripts, or cfclient, on the simulated rig
# before you risk the hardware:
#
#   swarmctl config check configs/rig10.yaml     # validate and show the radio budget
#   swarmctl sim exec configs/rig10.yaml -- python my_cflib_script.py
#
# Every key is described in docs/configuration.md. Units are in the key names.

# --- Radios -------------------------------------------------------------------------------
# One dongle serves all ten: they share its channel and differ only in the address, so the
# dongle switches the address between them and nothing else. This is a rig for cflib scripts,
# not a formation to fly from swarmctl: at 100 Hz setpoints one dongle carries about three
# vehicles, and `config check` says so (see configs/sixteen.yaml for a swarm to fly).
radios:
  - index: 0
    arc: 3          # auto-retransmits per packet, 0-15 (cflib uses 3)
    power: 3        # 0-3 = -18/-12/-6/0 dBm

# --- Motion capture -----------------------------------------------------------------------
# For `sim exec` the simulated VRPN server listens here; in a lab, the Motive/Vicon address.
mocap:
  server: tcp://127.0.0.1:3883
  up_axis: z
  rate_hz: 100
  stale_after_s: 0.1

# --- Controller gains -----------------------------------------------------------------------
control:
  profile: default

# --- Vehicles -------------------------------------------------------------------------------
# Two rows of five, 0.5 m apart; each vehicle's rigid body is named as the vehicle.
vehicles:
  - {name: cf1, uri: radio://0/42/2M/E7E7E74201, start: [-1.00, -0.25, 0.0]}
  - {name: cf2, uri: radio://0/42/2M/E7E7E74202, start: [-0.50, -0.25, 0.0]}
  - {name: cf3, uri: radio://0/42/2M/E7E7E74203, start: [0.00, -0.25, 0.0]}
  - {name: cf4, uri: radio://0/42/2M/E7E7E74204, start: [0.50, -0.25, 0.0]}
  - {name: cf5, uri: radio://0/42/2M/E7E7E74205, start: [1.00, -0.25, 0.0]}
  - {name: cf6, uri: radio://0/42/2M/E7E7E74206, start: [-1.00, 0.25, 0.0]}
  - {name: cf7, uri: radio://0/42/2M/E7E7E74207, start: [-0.50, 0.25, 0.0]}
  - {name: cf8, uri: radio://0/42/2M/E7E7E74208, start: [0.00, 0.25, 0.0]}
  - {name: cf9, uri: radio://0/42/2M/E7E7E74209, start: [0.50, 0.25, 0.0]}
  - {name: cf10, uri: radio://0/42/2M/E7E7E7420A, start: [1.00, 0.25, 0.0]}

# --- Flight ---------------------------------------------------------------------------------
flight:
  takeoff_height_m: 0.5
  landing_speed_mps: 0.3
  geofence: {min: [-2.0, -2.0, -0.1], max: [2.0, 2.0, 2.0]}

logging:
  directory: logs

# --- Simulator (used only with --sim and sim exec) ------------------------------------------
sim:
  seed: 1
  dongle_model: PA    # PA = Crazyradio PA; CR2 = Crazyradio 2.0
  faults: []
