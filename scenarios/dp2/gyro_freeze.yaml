# DP-2 single failure: gyro 1 freezes at its last reading. The freeze check rejects it
# and the heading comes from gyro 2.
extends: ../paper_beam_sea.yaml
name: dp2_gyro_freeze
description: >
  The paper's beam-sea case; gyro 1 freezes at 600 s.
target: softplc
initial: {state: settled, north_m: 0.0, east_m: 0.0, heading_deg: 0.0}  # on DP at t = 0
timeline:
  - {at_s: 600, event: sensor_freeze, sensor: gyro1}
criteria:
  settle_s: 0                    # settled at t = 0: the whole run is graded
  expected_alarms: [gyro1]
