# DP-2 single failure: position reference 1 jumps 10 m north. The voting rejects it
# (the jump is far beyond what the predicted motion allows) and keeps to pos2.
extends: ../paper_beam_sea.yaml
name: dp2_posref1_jump
description: >
  The paper's beam-sea case; DGNSS 1 jumps 10 m north at 600 s.
target: softplc
timeline:
  - {at_s: 600, event: sensor_jump, sensor: pos1, size: {north_m: 10.0}}
criteria:
  expected_alarms: [posref1]
