# swarmctl station configuration: the gesture demo (configs/four-onboard.yaml) in onboard mode.
#
# Four Crazyflies on two Crazyradio dongles, two per dongle, each with its own rigid body, plus
# a "hand" rigid body that leads them: raise the hand above 1.6 m and all take off, lower it
# below 0.4 m and they land.
#
#   swarmctl config check configs/four-onboard.yaml     # validate and show the radio budget
#   swarmctl fly configs/four-onboard.yaml --sim        # fly it against the simulated hardware
#
# Every key is described in docs/configuration.md. Units are in the key names (_m, _s, _hz,
# _deg, _v); positions are metres in the world frame, z up.

# --- Radios -------------------------------------------------------------------------------
# One entry per Crazyradio dongle. "index" is the number vehicle URIs use (radio://<index>/…)
# and, for real hardware, the dongle's position in USB enumeration order. With several dongles
# plugged in, that order can change between boots: give each dongle its serial as well (the
# iSerial line of `lsusb -v -d 1915:7777`), e.g.
#     - index: 0
#       serial: "E7E7E7E7E7"
radios:
  - index: 0
    arc: 3          # auto-retransmits per packet, 0-15 (cflib uses 3; the seed flew with 1)
    power: 3        # 0-3 = -18/-12/-6/0 dBm
    # ard_us: 500   # fixed retransmit delay, 250-4000 µs in steps of 250; leave it out to let
                    # the dongle size it for a full 32-byte ack
  - index: 1
    arc: 3

# --- Motion capture -----------------------------------------------------------------------
# A VRPN server. For the simulator it is a server on this machine; for a lab, write the
# address of the Motive/Vicon Tracker PC, e.g. tcp://192.168.1.5:3883 (TCP only, no firewall
# trouble) or 192.168.1.5:3883 (classic VRPN: UDP request, then TCP).
mocap:
  server: tcp://127.0.0.1:3883
  up_axis: z          # Motive streams y-up by default: write "y" (or give axes: [x, -z, y])
  rate_hz: 100        # the rate your mocap streams; the controllers run at this rate
  stale_after_s: 0.1  # a pose older than this counts as lost
  body_mode: trackers # one VRPN tracker per rigid body, named as in Motive (the usual setup)

# --- Controller gains -----------------------------------------------------------------------
# "default" is tuned to fly (see docs/configuration.md); "seed" is Table 4.1 of the thesis as
# published (its Z loop oscillates). Custom profiles start from a base and change some values:
#   profiles:
#     stiff: {base: default, z: {kp: 12000}, hover_thrust: 40000}
control:
  profile: default
  mode: onboard       # each Crazyflie flies its own controller; the station broadcasts poses
  broadcast: positions

# --- Vehicles -------------------------------------------------------------------------------
# uri: radio://<radio index or serial>/<channel 0-125>/<250K|1M|2M>/<address, 10 hex digits>.
# Vehicles sharing a dongle should share its channel and differ in address: a dongle then
# changes only the address between them (one USB transfer instead of two, see the budget that
# `config check` prints). For real Crazyflies, set the same channel and address on each one
# (cfclient: Connect > Configure 2.x). Keep neighbouring dongles at least 2 channels apart at 2M.
# body: the rigid-body name in the mocap system (defaults to the vehicle name).
# start: where the vehicle sits before takeoff; it takes off to start + takeoff_height_m.
vehicles:
  - name: cf1
    uri: radio://0/80/2M/E7E7E7E701
    body: cf1
    start: [-0.5, -0.5, 0.0]
    yaw_deg: 0
  - name: cf2
    uri: radio://0/80/2M/E7E7E7E702
    body: cf2
    start: [0.5, -0.5, 0.0]
    yaw_deg: 0
  - name: cf3
    uri: radio://1/90/2M/E7E7E7E703
    body: cf3
    start: [-0.5, 0.5, 0.0]
    yaw_deg: 0
  - name: cf4
    uri: radio://1/90/2M/E7E7E7E704
    body: cf4
    start: [0.5, 0.5, 0.0]
    yaw_deg: 0
    # Per-vehicle retune on top of the chosen profile, e.g. a heavier frame:
    # gains: {hover_thrust: 41000, z: {ki: 1500}}

# --- Flight ---------------------------------------------------------------------------------
flight:
  takeoff_height_m: 0.5
  landing_speed_mps: 0.3
  # Leaving this box makes a vehicle land; shrink it to fit your flight area with a margin.
  geofence: {min: [-2.0, -2.0, -0.1], max: [2.0, 2.0, 2.0]}
  # The seed's gesture mode: the leader body must be a separate rigid body (a hand or wand).
  gesture: {body: hand, takeoff_above_m: 1.6, land_below_m: 0.4}

logging:
  directory: logs     # one CSV per flight, relative to where swarmctl runs

# --- Simulator (used only with --sim) -------------------------------------------------------
sim:
  seed: 1
  dongle_model: PA    # PA = Crazyradio PA; CR2 = Crazyradio 2.0 (inline mode, no 250K)
  # Rigid bodies that are not vehicles; the hand starts at chest height in front of the swarm.
  bodies:
    - {name: hand, position: [0.0, -1.5, 1.0]}
  # Faults to inject, e.g.:
  #   - {kind: uplink_loss, vehicle: cf2, percent: 30}
  #   - {kind: mocap_dropout, body: cf3, at_s: 8, duration_s: 0.5}
  faults: []
