# The seed's gesture demo (§5.1) on four vehicles: raise the hand above 1.6 m → all take off;
# tilt it toward the operator → follow it (each vehicle keeps its offset); move it 0.4 m along
# +x; level it, end follow, then lower it below 0.4 m → all land. Between gestures the hand
# rests at 1.2 m, inside the dead band between the land and take-off heights.
description: gesture take-off, follow, land
config: ../four.yaml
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
  - {max_tracking_error_below: 0.10, from: 9, until: 16.5}
  - {state_change: LANDING, from: 16.5, until: 17.2}
  - {no_crash: true}
  - {all_landed: true}
