# The seed's gesture emergency stop (§5.1): the hand takes the swarm off, then tilts sideways
# (toward +y, past flight.gesture.tilt_threshold_deg) → every vehicle's motors stop at once.
description: gesture emergency stop
config: ../four.yaml
duration_s: 12
seed: 7
steps:
  - at: 4.5   # after connect: four vehicles download the firmware's whole TOC first
    hand:
      - {after: 0.0, position: [0.0, -1.5, 1.0]}
      - {after: 0.5, position: [0.0, -1.5, 1.8]}
      - {after: 4.5, position: [0.0, -1.5, 1.8]}
      - {after: 4.7, position: [0.0, -1.5, 1.5], tilt_side_deg: 80}
expect:
  - {state_change: TAKEOFF, from: 4.8, until: 5.2}
  - {state_change: EMERGENCY, from: 9, until: 9.3}
  - {final_state: EMERGENCY}
  - {stopped_before_exit: true}
