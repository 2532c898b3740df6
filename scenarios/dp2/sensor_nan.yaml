# DP-2 single failure: gyro 1 reads NaN for 5 s while its valid flag stays good, as a
# faulty driver or fieldbus can deliver. The PLC checks every REAL input for being a
# number: gyro 1 is rejected like a failed sensor, the heading comes from gyro 2, and
# gyro 1 is re-admitted after its recovery time of good readings.
extends: ../paper_beam_sea.yaml
name: dp2_sensor_nan
description: >
  The paper's beam-sea case; gyro 1 reads NaN, flagged valid, from 600 s for 5 s.
target: softplc
initial: {state: settled, north_m: 0.0, east_m: 0.0, heading_deg: 0.0}  # on DP at t = 0
timeline:
  - {at_s: 600, event: sensor_nan, sensor: gyro1, value: nan, duration_s: 5}
criteria:
  settle_s: 0                    # settled at t = 0: the whole run is graded
  expected_alarms: [gyro1]
