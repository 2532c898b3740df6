"""docker/: what can be checked without a Docker engine.

The Dockerfile's sources exist and its entry point is the product's command; every command
the compose file names is a real `hil-bench` command line; and the services' commands run
here as they would in their containers: the soft-PLC, its health check (`probe`), and the
bench's suite against it over OPC UA, with the container paths and host names mapped to
this machine.
"""

from __future__ import annotations

import shlex
import subprocess
import sys
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml
from clirun import hil_bench

from hil_bench.cli import build_parser
from hil_bench.local_plc import free_port, wait_for_port

pytestmark = [pytest.mark.network, pytest.mark.wallclock]

ROOT = Path(__file__).resolve().parents[2]
DOCKER = ROOT / "docker"
IMAGE_SCENARIOS = "/opt/dp-hil-bench/scenarios"


def _instructions() -> list[tuple[str, str]]:
    """(INSTRUCTION, arguments) of the Dockerfile, continuation lines joined."""
    text = (DOCKER / "Dockerfile").read_text().replace("\\\n", " ")
    out = []
    for line in text.splitlines():
        line = line.strip()
        if line and not line.startswith("#"):
            word, _, rest = line.partition(" ")
            out.append((word.upper(), rest.strip()))
    return out


@pytest.fixture(scope="module")
def compose() -> dict:
    return yaml.safe_load((DOCKER / "compose.yaml").read_text())


def test_dockerfile_copies_only_what_exists_and_runs_the_product():
    steps = _instructions()
    copies = [args.split() for word, args in steps if word == "COPY"]
    for parts in copies:
        if parts[0].startswith("--from="):
            continue  # from the build stage
        for source in parts[:-1]:
            assert (ROOT / source).exists(), f"Dockerfile copies {source}, which is not there"
    stages = [args for word, args in steps if word == "FROM"]
    assert len(stages) == 2  # a build stage, and a final image without the build tools
    users = [args for word, args in steps if word == "USER"]
    assert users and users[-1] not in ("root", "0")
    entry = next(args for word, args in steps if word == "ENTRYPOINT")
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert yaml.safe_load(entry) == ["hil-bench"] and "hil-bench" in scripts


def test_every_compose_command_is_a_hil_bench_command_line(compose):
    services = compose["services"]
    assert set(services) == {"softplc", "bench"}
    assert (ROOT / "docker" / services["softplc"]["build"]["dockerfile"].split("/")[-1]).exists()
    parser = build_parser()
    health = services["softplc"]["healthcheck"]["test"]
    assert health[:3] == ["CMD", "hil-bench", "probe"]
    for argv in (services["softplc"]["command"], services["bench"]["command"], health[2:]):
        parser.parse_args(argv)  # argparse exits (a failure here) on anything unknown
    assert services["bench"]["depends_on"]["softplc"]["condition"] == "service_healthy"
    assert "ports" not in services["softplc"]  # the compose network only, nothing on the host


def _local(argv: list[str], opcua_port: int, modbus_port: int, out: Path) -> list[str]:
    """A container's command line with its paths and host names mapped to this machine."""
    mapped = []
    for arg in argv:
        arg = arg.replace(IMAGE_SCENARIOS, str(ROOT / "scenarios"))
        arg = arg.replace("opc.tcp://0.0.0.0:4840", f"opc.tcp://127.0.0.1:{opcua_port}")
        arg = arg.replace("opc.tcp://127.0.0.1:4840", f"opc.tcp://127.0.0.1:{opcua_port}")
        arg = arg.replace("opc.tcp://softplc:4840", f"opc.tcp://127.0.0.1:{opcua_port}")
        arg = arg.replace("0.0.0.0:5020", f"127.0.0.1:{modbus_port}")
        mapped.append(arg.replace("/results", str(out)))
    return mapped


@pytest.mark.slow
def test_the_services_run_here_as_in_their_containers(compose, tmp_path):
    """The soft-PLC's command, its health check, then the bench's suite against it over OPC
    UA, shortened to 60 simulated seconds (6 s of wall time at the compose file's 10x)."""
    services = compose["services"]
    opcua, modbus = free_port(), free_port()
    plc_argv = _local(services["softplc"]["command"], opcua, modbus, tmp_path)
    proc = subprocess.Popen(
        [sys.executable, "-m", "hil_bench.cli", *plc_argv],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        cwd=ROOT,
    )
    try:
        wait_for_port(opcua)
        health = _local(services["softplc"]["healthcheck"]["test"][2:], opcua, modbus, tmp_path)
        probe = hil_bench(*health, timeout=60)
        assert probe.returncode == 0, probe.stdout + probe.stderr
        bench = _local(services["bench"]["command"], opcua, modbus, tmp_path)
        out = hil_bench(*bench, "--duration-s", "60", timeout=240)
    finally:
        proc.terminate()
        proc.wait(timeout=10)
    assert out.returncode in (0, 1), shlex.join(bench) + "\n" + out.stdout + out.stderr
    junit = ET.parse(tmp_path / "junit.xml").getroot()
    assert junit.get("tests") == "1" and junit.get("errors") == "0"
    runs = list(tmp_path.glob("*/summary.json"))
    assert len(runs) == 1 and '"mode": "HIL"' in runs[0].read_text()
