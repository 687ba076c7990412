# swarmctl station configuration: configs/one.yaml with a Flow deck v2 fitted to cf1 (in the
# simulator: `sim.decks`). The deck's range and optical-flow sensors feed the onboard Kalman
# estimate, so cflib's MotionCommander flies it without a mocap system:
#
#   swarmctl sim exec configs/one-flow.yaml --no-vrpn -- python my_motion_commander_script.py
#
# The rest is configs/one.yaml: one Crazyflie, the seed thesis's single-vehicle step test.
#
# In the thesis (Fig. 6.3) the vehicle starts on the ground at the origin and at t = 4 s is
# commanded to X = -0.475, Y = 0.340, Z = 0.750 m; it should rise in 1-2 s and settle in
# 5-10 s. The geofence below leaves room around that point.
#
#   swarmctl config check configs/one.yaml
#
# Every key is described in docs/configuration.md.

radios:
  - index: 0        # the first Crazyradio found; or serial: "…" to pick one dongle for sure
    arc: 3

mocap:
  # The simulator's VRPN server. For a lab: tcp://<Motive or Vicon PC>:3883, or the classic
  # <host>:3883 form (UDP request, then TCP).
  server: tcp://127.0.0.1:3883
  up_axis: z        # "y" for Motive's default streaming frame
  rate_hz: 100
  stale_after_s: 0.1

control:
  profile: default  # "seed" reproduces Table 4.1 exactly (its Z loop oscillates, see docs)

vehicles:
  # The factory radio settings of a Crazyflie: channel 80, 2M, address E7E7E7E7E7.
  - name: cf1
    uri: radio://0/80/2M/E7E7E7E7E7
    body: cf1        # the rigid body's name in Motive/Vicon
    start: [0.0, 0.0, 0.0]
    yaw_deg: 0

flight:
  takeoff_height_m: 0.5
  landing_speed_mps: 0.3
  geofence: {min: [-1.5, -1.5, -0.1], max: [1.5, 1.5, 1.8]}

logging:
  directory: logs

sim:
  seed: 1
  dongle_model: PA
  decks:
    cf1: [flow2]     # the Flow deck v2: deck.bcFlow2 = 1, a 1-wire memory, motion.* and range.*
