# 49 vehicles (configs/swarm49.yaml: a 7 x 7 grid, 0.6 m apart, three Crazyradio PA, the
# Mellinger controller via control.firmware_params) in onboard mode: all take off with one
# broadcast per channel; the figure-8 (configs/trajectories/figure8.csv, 1 m x 0.5 m, 8 s) is
# uploaded into every vehicle's trajectory memory and started together (one broadcast per
# channel), each vehicle relative to where it hovers, so the grid keeps its spacing; then all
# land. The uploads (about 45 confirmed memory writes per vehicle, four vehicles at a time per
# dongle) take about 8 s; the start waits for the last one. Every vehicle must stay within
# 10 cm (p95) of what its own planner commands (sp_*, replayed on the ground).
description: 49 vehicles, figure-8 together, onboard
config: ../swarm49.yaml
duration_s: 30
seed: 1
steps:
  - {at: 4.5, takeoff: all}
  - {at: 8, trajectory: ../trajectories/figure8.csv}
  - {at: 26, land: all}
expect:
  - {state_change: TAKEOFF, from: 4.5, until: 4.6}
  - {state_change: TRAJECTORY, from: 8, until: 18}
  - {tracking_error_p95_below: 0.10, from: 8, until: 26}
  - {no_crash: true}
  - {all_landed: true}
  - {stopped_before_exit: true}
