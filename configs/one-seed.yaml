# swarmctl station configuration: configs/one.yaml flown with the seed thesis's Table 4.1 gains
# exactly as published (the built-in `seed` profile). Its Z loop is unstable on our model
# (ki 15000 breaks the Routh bound ≈ 5050, sim.md §4): the take-off overshoots to ~1 m and the
# vehicle falls into the floor, where the tracking-error guard stops it. Kept to reproduce that;
# see docs/seed-gains.md and configs/flights/step-seed.yaml.
#
#   swarmctl config check configs/one-seed.yaml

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
  profile: seed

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
