# DP-2 single failure: gyro 1 freezes at its last reading. The freeze check rejects it
# and the heading comes from gyro 2.
extends: ../paper_beam_sea.yaml
name: dp2_gyro_freeze
description: >
  The paper's beam-sea case; gyro 1 freezes at 600 s.
target: softplc
timeline:
  - {at_s: 600, event: sensor_freeze, sensor: gyro1}
criteria:
  expected_alarms: [gyro1]
