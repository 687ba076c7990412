# 49 vehicles (configs/swarm49.yaml: a 7 x 7 grid, 0.6 m apart, three Crazyradio PA) in onboard
# mode: all take off with one broadcast per channel; the figure-8
# (configs/trajectories/figure8.csv, 1 m x 0.5 m, 8 s, flown at time scale 2: 16 s) is
# uploaded into every vehicle's trajectory memory and started together (one broadcast per
# channel), each vehicle relative to where it hovers, so the grid keeps its spacing; then all
# land. The uploads (about 45 confirmed memory writes per vehicle, four vehicles at a time per
# dongle) take about 8 s; the start waits for the last one.
#
# Tracking: the simulated firmware flies its PID position controller, which (as the
# firmware's) has no velocity feed-forward: it trails a moving setpoint by about 0.3-0.5 s, up
# to 0.5 m at the figure-8's top speed at time scale 1, where the station's tracking-error
# guard (0.5 m for 0.2 s) stops the vehicles; at time scale 2 it is half. The bound below is
# that measured lag with a margin, not 10 cm: holding 10 cm needs a controller with
# feed-forward (the firmware's Mellinger), which the simulator does not model.
description: 49 vehicles, figure-8 together, onboard
config: ../swarm49.yaml
duration_s: 35
seed: 1
steps:
  - {at: 4.5, takeoff: all}
  - {at: 8, trajectory: ../trajectories/figure8.csv, time_scale: 2}
  - {at: 32.5, land: all}
expect:
  - {state_change: TAKEOFF, from: 4.5, until: 4.6}
  - {state_change: TRAJECTORY, from: 8, until: 18}
  - {tracking_error_p95_below: 0.3, from: 8, until: 32.5}
  - {no_crash: true}
  - {all_landed: true}
  - {stopped_before_exit: true}
