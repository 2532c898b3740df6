# DP-2 single failure: the worst thruster lost, in the paper's weather on the beam.
#
# Which thruster is worst follows from the yaw balance. The beam load is about 855 kN
# to port, with a yaw moment of about -0.3 MN·m; the azimuths sit aft and the tunnels
# forward, so the bow must carry about half of the side force. One tunnel alone gives
# 296 kN, too little: with bt1 lost the bow cannot be held and the vessel turns and
# drifts off. With an azimuth lost instead, the other azimuth and both tunnels still
# balance the load. The design therefore predicts that station keeping is lost, and
# the PLC must say so: the thruster alarm at once, the position alarm as it drifts.
extends: ../paper_beam_sea.yaml
name: dp2_worst_thruster
description: >
  The paper's beam-sea case; bow tunnel thruster bt1 trips at 600 s. The remaining
  bow tunnel cannot balance the beam load's yaw moment: station keeping is lost.
target: softplc
initial: {state: settled, north_m: 0.0, east_m: 0.0, heading_deg: 0.0}  # on DP at t = 0
timeline:
  - {at_s: 600, event: thruster_trip, thruster: bt1}
criteria:
  settle_s: 0                    # settled at t = 0: the whole run is graded
  expect: fail                   # beyond the vessel's capability in this weather
  expected_alarms: [thruster, position]
