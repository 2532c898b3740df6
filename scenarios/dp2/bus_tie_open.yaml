# DP-2 single failure: the bus tie opens and the plant splits into two islands, each
# with two generators (5.6 MW) and one azimuth and one tunnel thruster.
extends: ../paper_beam_sea.yaml
name: dp2_bus_tie_open
description: >
  The paper's beam-sea case; the bus tie between sections A and B opens at 600 s.
target: softplc
initial: {state: settled, north_m: 0.0, east_m: 0.0, heading_deg: 0.0}  # on DP at t = 0
timeline:
  - {at_s: 600, event: bus_tie_open, tie: tie_AB}
criteria:
  settle_s: 0                    # settled at t = 0: the whole run is graded
