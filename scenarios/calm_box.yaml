# A set-point box manoeuvre in calm water: 10 m north, 10 m east, back, then a 10°
# heading change and back. The reference filter moves the set-point smoothly, so the
# error against the operator's set-point is largest just after each step (10 m, 10°)
# and must stay inside the criteria all the same.
name: calm_box
description: >
  Calm water, no wind, current or waves: the PSV steps its set-point around a 10 m box
  and turns 10° to starboard and back.
vessel: psv
target: softplc
duration_s: 1800
dt_s: 0.05
environment: {seed: 3}
initial: {state: settled, north_m: 0.0, east_m: 0.0, heading_deg: 0.0}
setpoint: {north_m: 0.0, east_m: 0.0, heading_deg: 0.0}
timeline:
  - {at_s: 200, event: setpoint, north_m: 10.0}
  - {at_s: 500, event: setpoint, east_m: 10.0}
  - {at_s: 800, event: setpoint, north_m: 0.0}
  - {at_s: 1100, event: setpoint, east_m: 0.0}
  - {at_s: 1400, event: setpoint, heading_deg: 10.0}
  - {at_s: 1600, event: setpoint, heading_deg: 0.0}
criteria:
  settle_s: 0                    # settled at t = 0: the whole run is graded
  position_max_m: 12.0           # a 10 m step, and some overshoot
  position_p95_m: 10.0
  heading_max_deg: 12.0
