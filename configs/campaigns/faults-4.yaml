# The four-vehicle swarm hovers and moves while faults are drawn anew for every run: a mocap
# body hidden, the VRPN server restarting, radio loss on every link, wind gusts and a dongle
# unplugged. Whatever is drawn, no vehicle may fly away (leave the geofence by more than 0.3 m,
# or end anywhere but on the floor with its motors off) and every expectation below must hold.
#   swarmctl campaign configs/campaigns/faults-4.yaml --runs 10 --jobs 2
# See docs/campaigns.md for the format of randomize: and the results of a 200-run campaign.
description: four vehicles hover and move under randomized faults
config: ../four.yaml
duration_s: 20
seed: 1
steps:
  - {at: 2.5, takeoff: all}
  - {at: 6, goto: [-0.5, -0.5, 1.0], vehicle: cf1}
  - {at: 6, goto: [0.5, -0.5, 0.8], vehicle: cf2}
  - {at: 6, goto: [-0.5, 0.5, 0.8], vehicle: cf3}
  - {at: 6, goto: [0.5, 0.5, 1.0], vehicle: cf4}
  - {at: 10, goto: [0.0, -0.6, 0.7], vehicle: cf1}
  - {at: 10, goto: [0.6, 0.0, 0.7], vehicle: cf2}
  - {at: 10, goto: [-0.6, 0.0, 0.7], vehicle: cf3}
  - {at: 10, goto: [0.0, 0.6, 0.7], vehicle: cf4}
  - {at: 15, land: all}
# Faults start from 5 s, when every vehicle hovers (the take-off ends at 4.5 s): a vehicle lost
# during its take-off never tracks a setpoint, which the tracking check counts as a failure.
randomize:
  # one body hidden from the mocap, from a glitch the failsafe rides out to a loss it lands on
  - {mocap_dropout: [cf1, cf2, cf3, cf4], at: [5, 14], duration_s: [0.05, 1.5]}
  # the VRPN server stops and restarts, in half of the runs
  - {server_stop: [0.05, 0.6], at: [5, 14], chance: 0.5}
  # every link loses its own share of uplink packets, all flight long
  - {radio_loss: all, percent: [0, 40]}
  # a horizontal gust on each vehicle, in half of the runs
  - {wind: [[-0.03, 0.03], [-0.03, 0.03], 0], vehicle: all, at: [5, 14], duration_s: [0.3, 2.0], chance: 0.5}
  # one dongle unplugged, in a quarter of the runs
  - {unplug: [0, 1], at: [5, 14], chance: 0.25}
expect:
  # gusts reach 0.042 N (15 % of the vehicle's weight) on top of up to 40 % radio loss
  - {max_tracking_error_below: 0.35}
  - {no_stale_data: 100}
