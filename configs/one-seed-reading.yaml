# swarmctl station configuration: configs/one.yaml flown with the reading of the seed thesis's
# Table 4.1 that reproduces its Fig. 6.3 (docs/seed-gains.md): the published gains, with the Z
# integral clamped at 0.005 m·s, so the integral term adds at most ki × i_limit = 75 thrust
# counts and the Z loop flies as the PD loop kp 10000, kd 2000 (ζ ≈ 0.16, sim.md §4).
#
#   swarmctl config check configs/one-seed-reading.yaml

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
  profile: seed-reading
  profiles:
    seed-reading:
      base: seed
      # The thesis does not list its iLimit constants (seed.md, Appendix A).
      z: {i_limit: 0.005}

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
