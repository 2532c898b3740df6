# DP-2 single failure: position reference 1 jumps 10 m north. The voting rejects it
# (the jump is far beyond what the predicted motion allows) and keeps to pos2.
extends: ../paper_beam_sea.yaml
name: dp2_posref1_jump
description: >
  The paper's beam-sea case; DGNSS 1 jumps 10 m north at 600 s.
target: softplc
initial: {state: settled, north_m: 0.0, east_m: 0.0, heading_deg: 0.0}  # on DP at t = 0
timeline:
  - {at_s: 600, event: sensor_jump, sensor: pos1, size: {north_m: 10.0}}
criteria:
  settle_s: 0                    # settled at t = 0: the whole run is graded
  expected_alarms: [posref1]
