# The paper's test case (Section 5) against a PLC on the network over OPC UA.
# Start the PLC first, e.g. `hil-bench plc --speed 10`; for an AC500 set speed 1.
extends: paper_beam_sea.yaml
name: paper_beam_sea_opcua
target: opc.tcp://127.0.0.1:4840/dp
duration_s: 900
link:
  speed: 10                      # the soft-PLC was started with --speed 10; 1 for an AC500
  timeout_s: 0.015
  # security: Basic256Sha256,SignAndEncrypt
  # certificate: pki/bench-cert.der
  # private_key: pki/bench-key.pem
  # username: operator
  # password: change-me
