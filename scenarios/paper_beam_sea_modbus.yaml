# The paper's test case (Section 5), hardware in the loop: start the PLC first, e.g.
#   hil-bench plc --speed 10
name: paper_beam_sea_modbus
description: >
  Wind 20 kn, current 1.5 kn, Hs 6.2 m and Tp 10.4 s, all coming from 90° true, on the
  case-study PSV heading north, so that the weather is on the starboard beam.
vessel: psv
target: modbus://127.0.0.1:5020   # HIL: the PLC on the network
duration_s: 900
dt_s: 0.05
environment:
  wind: {speed_kn: 20, from_deg: 90}                # 1-h mean at 10 m; NORSOK gusts on
  current: {speed_kn: 1.5, from_deg: 90}
  # The paper's loads are the steady ones (mean wave drift). With Newman's slow
  # drift on (the model's default), this hull cannot hold beam-on in Hs 6.2 m:
  # wave groups push it off by 50-140 m; see the vessel model's README.
  waves: {hs_m: 6.2, tp_s: 10.4, from_deg: 90, gamma: 3.3, slow_drift: false}
  seed: 1
initial: {north_m: 0.0, east_m: 0.0, heading_deg: 0.0}
setpoint: {north_m: 0.0, east_m: 0.0, heading_deg: 0.0}
link:
  speed: 10                      # the soft-PLC was started with --speed 10; 1 for an AC500
  word_order: big
  timeout_s: 0.015
