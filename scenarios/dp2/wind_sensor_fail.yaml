# DP-2 single failure: the wind sensor drops out (its valid flag goes false). The wind
# feed-forward is lost; the moving-average environmental estimate takes up the load.
extends: ../paper_beam_sea.yaml
name: dp2_wind_sensor_fail
description: >
  The paper's beam-sea case; the wind sensor fails at 600 s.
target: softplc
initial: {state: settled, north_m: 0.0, east_m: 0.0, heading_deg: 0.0}  # on DP at t = 0
timeline:
  - {at_s: 600, event: sensor_dropout, sensor: wind}
criteria:
  settle_s: 0                    # settled at t = 0: the whole run is graded
  expected_alarms: [wind]
