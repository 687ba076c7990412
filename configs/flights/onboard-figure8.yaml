# Onboard mode (configs/four-onboard.yaml): the figure-8 (configs/trajectories/figure8.csv,
# 1 m x 0.5 m, 8 s, flown at time scale 2: 16 s) uploaded into every vehicle's trajectory
# memory and started with one
# broadcast per channel, each vehicle relative to where it hovers; then land all. The sp_*
# columns are the ground replica of each vehicle's planner (flight.hl_planner). The upload
# (about 45 confirmed memory writes per vehicle) takes about 1.2 s before the start.
#
# Tracking: the simulated firmware flies its PID position controller, which, as the
# firmware's, has no velocity feed-forward: it trails a moving setpoint by 0.3-0.5 s. At time
# scale 1 that is up to 0.5 m at the figure-8's top speed, where the station's own
# tracking-error guard (0.5 m for 0.2 s) stops the vehicles; at time scale 2 it is half. The
# bound is that measured lag with a margin.
description: onboard figure-8 trajectory, four vehicles
config: ../four-onboard.yaml
duration_s: 31
seed: 4
steps:
  - {at: 4.5, takeoff: all}   # after connect: four vehicles download the whole TOC first
  - {at: 7.5, trajectory: ../trajectories/figure8.csv, time_scale: 2}
  - {at: 27, land: all}
expect:
  - {state_change: TRAJECTORY, from: 7.5, until: 11.5}
  - {state_change: HOVER, from: 24, until: 26.9}
  - {tracking_error_p95_below: 0.3, from: 7.5, until: 27}
  - {no_crash: true}
  - {all_landed: true}
  - {stopped_before_exit: true}
