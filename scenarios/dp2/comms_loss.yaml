# DP-2 single failure: the link between bench and PLC is lost for 5 s. The PLC sees the
# bench heartbeat stand still and raises its watchdog alarm after 2 s, holding the
# last set-points (the thrusters hold theirs too); position is kept through the gap.
extends: ../paper_beam_sea.yaml
name: dp2_comms_loss
description: >
  The paper's beam-sea case; no exchange between bench and PLC from 600 s to 605 s.
target: softplc
initial: {state: settled, north_m: 0.0, east_m: 0.0, heading_deg: 0.0}  # on DP at t = 0
timeline:
  - {at_s: 600, event: comms_loss, duration_s: 5}
criteria:
  settle_s: 0                    # settled at t = 0: the whole run is graded
  no_watchdog_trip: false        # the watchdog is meant to trip here
  expected_alarms: [watchdog]
