# The paper's test case (Section 5) against a PLC on the network over Modbus TCP.
# Start the PLC first, e.g. `hil-bench plc --speed 10`; for an AC500 set speed 1.
extends: paper_beam_sea.yaml
name: paper_beam_sea_modbus
target: modbus://127.0.0.1:5020
duration_s: 900
link:
  speed: 10                      # the soft-PLC was started with --speed 10; 1 for an AC500
  word_order: big
  timeout_s: 0.015
