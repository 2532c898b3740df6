# The soft-PLC and a bench that tests it over OPC UA, on the compose network only.
#   docker compose -f docker/compose.yaml up --build --abort-on-container-exit
# The results (run folders, report.html, junit.xml) land in docker/results/.
services:
  softplc:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: dp-hil-bench
    # All interfaces of the container, which compose attaches to its own network only:
    # nothing is published on the host. 2x faster than real time, as the bench below.
    command: ["plc", "--speed", "2", "--opcua", "opc.tcp://0.0.0.0:4840/dp",
              "--modbus", "0.0.0.0:5020"]
    expose: ["4840", "5020"]
    healthcheck:
      test: ["CMD", "hil-bench", "probe", "opc.tcp://127.0.0.1:4840/dp", "--speed", "2"]
      interval: 5s
      timeout: 10s
      retries: 12
      start_period: 10s
  bench:
    image: dp-hil-bench
    depends_on:
      softplc:
        condition: service_healthy
    command: ["suite", "/opt/dp-hil-bench/scenarios/paper_beam_sea.yaml",
              "--target", "opc.tcp://softplc:4840/dp", "--speed", "2",
              "--out", "/results", "--junit", "/results/junit.xml"]
    volumes:
      - ./results:/results
