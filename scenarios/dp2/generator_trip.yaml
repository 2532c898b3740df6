# DP-2 single failure: one of the four diesel generators trips. The three left
# (8.4 MW over a closed bus tie) carry the DP load of about 2-3 MW with margin.
extends: ../paper_beam_sea.yaml
name: dp2_generator_trip
description: >
  The paper's beam-sea case; generator DG1 on bus A trips at 600 s.
target: softplc
initial: {state: settled, north_m: 0.0, east_m: 0.0, heading_deg: 0.0}  # on DP at t = 0
timeline:
  - {at_s: 600, event: generator_trip, generator: DG1}
criteria:
  settle_s: 0                    # settled at t = 0: the whole run is graded
