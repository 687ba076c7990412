# The gesture demo led by a hand recorded on mocap (configs/four-hand-replay.yaml): no hand
# steps here — the simulated hand body replays configs/recordings/hand-gesture.vrpn, which
# rises above 1.6 m at 4.5-5 s (all take off) and drops below 0.4 m at 11-11.5 s (all land).
description: gesture take-off and landing from a recorded hand
config: ../four-hand-replay.yaml
duration_s: 18
seed: 6
steps: []
expect:
  - {state_change: TAKEOFF, from: 4.6, until: 5.2}   # measured 4.91 s
  - {state_change: LANDING, from: 11.1, until: 11.7}  # measured 11.43 s
  - {no_crash: true}
  - {all_landed: true}
