# swarmctl station configuration: configs/one.yaml with the `tuned` gain profile, found by a
# coordinate search over the seed's Fig. 6.3 step in lockstep (tools/tune_gains.py,
# docs/seed-gains.md). On the step: settling 1.35 s (5 cm band; 1.44 s in 2 cm), overshoot
# 1.3 cm, take-off overshoot 1.0 cm; the same with 30 % uplink loss. The `default` profile:
# 2.23 s and 7.9 cm; Table 4.1 read with a tight Z clamp (Fig. 6.3): 3.47 s and 8.6 cm.
#
# Tuned on the simulated 29 g Crazyflie (sim.md §5), not yet on hardware: a heavier vehicle
# needs its hover_thrust (docs/configuration.md), and the gains are a starting point there.
#
#   swarmctl config check configs/one-tuned.yaml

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
  profile: tuned
  profiles:
    tuned:
      base: default
      # Softer, better damped X/Y (the seed's kp 20 / kd 22 / ki 10 overshoot 28 %, sim.md §4):
      # less integral means less wind-up while the goto ramps. i_limit keeps 5° of trim.
      xy: {kp: 6.0, kd: 35.0, ki: 1.3, i_limit: 3.8}
      # Z: the search's Z loop (kp 9600, kd 15000, ki 1100) is the default's own now.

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
