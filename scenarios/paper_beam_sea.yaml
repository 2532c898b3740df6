# The paper's test case (Section 5): wind, current and waves aligned, all from 90° true.
name: paper_beam_sea
description: >
  Wind 20 kn, current 1.5 kn, Hs 6.2 m and Tp 10.4 s, all coming from 90° true, on the
  case-study PSV heading north, so that the weather is on the starboard beam.
vessel: psv
duration_s: 1200
dt_s: 0.05
environment:
  wind: {speed_kn: 20, from_deg: 90}                # 1-h mean at 10 m; NORSOK gusts on
  current: {speed_kn: 1.5, from_deg: 90}
  # The paper's loads are the steady ones (mean wave drift). With Newman's slow
  # drift on (the model's default), this hull cannot hold beam-on in Hs 6.2 m:
  # wave groups push it off by 50-140 m; see the vessel model's README.
  waves: {hs_m: 6.2, tp_s: 10.4, from_deg: 90, gamma: 3.3, slow_drift: false}
  seed: 1
# As the paper ran it: at rest at t = 0, thrusters idle, in full weather (the first
# 300 s, the start-up, are not graded). The DP-2 set starts settled instead.
initial: {state: rest, north_m: 0.0, east_m: 0.0, heading_deg: 0.0}
setpoint: {north_m: 0.0, east_m: 0.0, heading_deg: 0.0}
# No target: the embedded soft-PLC, started as a child process and run over Modbus TCP
# (HIL on loopback; `link: {protocol: opcua}` for OPC UA). `--target softplc` runs the same
# ST in process in fast time (SIL-ST), `--target sil` the Python reference (SIL).
# A PLC on the network (`--target modbus://...`) runs at link.speed, 1 unless stated: an
# AC500 keeps real time. `plc.speed` is only the embedded soft-PLC's.
link:
  protocol: modbus               # a whole-image exchange of 0.76 ms p50 here, OPC UA's 5.3 ms
plc:                             # the emulated AC500 task
  speed: 8                       # the embedded soft-PLC runs 8x faster than the wall clock: a
                                 # 6.25 ms step, which holds real time over Modbus with another
                                 # process busy on one core (over OPC UA, whose exchange
                                 # alone takes most of such a step, 2x is the fastest)
  cycle_ms: 50
  execution: modelled            # operations x PM591 instruction times
  input_delay_ms: 0
  output_delay_ms: 0
