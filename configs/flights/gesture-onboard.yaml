# The gesture demo of gesture.yaml, step for step, in onboard mode (configs/four-onboard.yaml):
# the take-off and the landing are high-level broadcasts, the follow is streamed as 10 Hz
# go-tos. The same expectations as gesture.yaml but one: the tracking bound. The sp_* columns
# are the vehicles' own planners (replayed on the ground), and in follow mode the station
# aims each go-to 0.4 s ahead of the follow setpoint, since a Crazyflie's PID position loop
# trails a moving setpoint by about that much; the vehicle then flies 0.08 m from the follow
# setpoint, but 0.15 m from its planner's point, which runs ahead by design.
description: gesture take-off, follow, land, onboard
config: ../four-onboard.yaml
duration_s: 20
seed: 6
steps:
  - at: 4.5   # after connect: four vehicles download the firmware's whole TOC first
    hand:
      - {after: 0.0, position: [0.0, -1.5, 1.0]}
      - {after: 0.5, position: [0.0, -1.5, 1.8]}
      - {after: 3.0, position: [0.0, -1.5, 1.8]}
      - {after: 3.5, position: [0.0, -1.5, 1.2]}
      - {after: 4.5, position: [0.0, -1.5, 1.2]}
      - {after: 4.7, position: [0.0, -1.5, 1.2], tilt_toward_deg: 80}
      - {after: 6.0, position: [0.0, -1.5, 1.2], tilt_toward_deg: 80}
      - {after: 8.0, position: [0.4, -1.5, 1.2], tilt_toward_deg: 80}
      - {after: 11.0, position: [0.4, -1.5, 1.2], tilt_toward_deg: 80}
      - {after: 11.2, position: [0.4, -1.5, 1.2]}
      - {after: 12.0, position: [0.4, -1.5, 1.2]}
      - {after: 12.5, position: [0.4, -1.5, 0.2]}
  - {at: 16, follow: off}
expect:
  - {state_change: TAKEOFF, from: 4.8, until: 5.2}
  - {state_change: FOLLOW, from: 9, until: 9.3}
  - {overshoot_below: 0.06, after: 10.4}   # seed §5.1: ≈0.05 m; measured 0.053 m
  - {max_tracking_error_below: 0.16, from: 9, until: 16.5}   # offboard: 0.10; see above
  - {state_change: LANDING, from: 16.5, until: 17.2}
  - {no_crash: true}
  - {all_landed: true}
