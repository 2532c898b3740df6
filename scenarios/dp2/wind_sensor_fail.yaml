# DP-2 single failure: the wind sensor drops out (its valid flag goes false). The wind
# feed-forward is lost; the moving-average environmental estimate takes up the load.
extends: ../paper_beam_sea.yaml
name: dp2_wind_sensor_fail
description: >
  The paper's beam-sea case; the wind sensor fails at 600 s.
target: softplc
timeline:
  - {at_s: 600, event: sensor_dropout, sensor: wind}
criteria:
  expected_alarms: [wind]
