"""Interoperability: the soft-PLC served to other stacks than the bench's own.

node-opcua (the stack behind Node-RED and many HMIs; it names its application certificate
even on an unsecured channel) and mbpoll (a C Modbus master) each read the PLC heartbeat,
write an input tag, and are refused an output write. What they wrote is read back through
the other protocol, so the soft-PLC's one image is what is checked. ``.ci/run`` installs
both; elsewhere the tests skip, saying what is missing.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hil_bench.local_plc import free_port, softplc, wait_for_port
from hil_bench.probe import probe
from plc.tags import TO_PLC, TagRoles, load_tags

pytestmark = pytest.mark.network

INTEROP = Path(__file__).resolve().parents[1] / "interop"
NODE_CLIENT = INTEROP / "opcua_client.js"
TAGS = load_tags()
HEARTBEAT = next(t for t in TAGS if t.tag == TagRoles.of(TAGS).plc_heartbeat)
INPUT = next(t for t in TAGS if t.direction == TO_PLC and t.iec_type == "REAL")


def _missing_node() -> str | None:
    if shutil.which("node") is None:
        return "node is not installed"
    if not (INTEROP / "node_modules" / "node-opcua-client").is_dir():
        return "node-opcua is not installed: run `npm ci --prefix tests/interop`"
    return None


@pytest.fixture(scope="module")
def plc():
    with softplc() as running:
        yield running


def _read_back(plc: dict, protocol: str) -> dict[str, float]:
    url = {
        "modbus": f"modbus://127.0.0.1:{plc['modbus']}",
        "opcua": f"opc.tcp://127.0.0.1:{plc['opcua']}/dp",
    }[protocol]
    return probe(url, TAGS)[0]


@pytest.mark.slow
@pytest.mark.skipif(_missing_node() is not None, reason=str(_missing_node()))
def test_node_opcua_reads_the_heartbeat_writes_an_input_and_is_refused_an_output(plc, tmp_path):
    url = f"opc.tcp://127.0.0.1:{plc['opcua']}/dp"
    cmd = ["node", str(NODE_CLIENT), url, HEARTBEAT.opcua, INPUT.opcua, "12.5", HEARTBEAT.opcua,
           str(tmp_path / "pki")]  # fmt: skip
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    said = json.loads(out.stdout.strip().splitlines()[-1])
    first, second = said["beats"]
    assert second > first  # the PLC scans on between the two reads, 0.5 s apart
    assert said["input_write"] == "Good"
    assert said["output_write"].startswith("Bad")
    seen = _read_back(plc, "modbus")  # through the other protocol: the image itself
    assert seen[INPUT.tag] == 12.5
    assert seen[HEARTBEAT.tag] >= second  # the refused 0 never landed (a busy PLC may not count on)


def _mbpoll(plc: dict, register: int, kind: str, *values: str) -> subprocess.CompletedProcess:
    """mbpoll once at ``register`` (PDU address), 32-bit ``kind`` (int, float), big endian
    word order as the tag file's AC500 map; writes ``values`` if given."""
    cmd = ["mbpoll", "-m", "tcp", "-0", "-1", "-B", "-a", "1", "-o", "5", "-r", str(register),
           "-t", f"4:{kind}", "-p", str(plc["modbus"]), "127.0.0.1", *values]  # fmt: skip
    return subprocess.run(cmd, capture_output=True, text=True, timeout=60)


def _polled(out: subprocess.CompletedProcess, register: int) -> float:
    assert out.returncode == 0, out.stderr
    found = re.search(rf"^\[{register}\]:\s+(\S+)", out.stdout, flags=re.M)
    assert found, out.stdout
    return float(found.group(1))


def _need_mbpoll() -> None:
    """Skip without mbpoll, except in CI, which installs it: there its absence fails."""
    if shutil.which("mbpoll") is None:
        if os.environ.get("CI"):
            pytest.fail("mbpoll is not installed, and .ci/run installs it (apt mbpoll)")
        pytest.skip("mbpoll is not installed (apt mbpoll)")


def test_mbpoll_reads_the_heartbeat_writes_an_input_and_is_refused_an_output(plc):
    _need_mbpoll()
    first = _polled(_mbpoll(plc, HEARTBEAT.modbus, "int"), HEARTBEAT.modbus)
    time.sleep(0.5)
    second = _polled(_mbpoll(plc, HEARTBEAT.modbus, "int"), HEARTBEAT.modbus)
    assert second > first  # the PLC scans on between the two polls

    wrote = _mbpoll(plc, INPUT.modbus, "float", "7.25")
    assert wrote.returncode == 0 and "Written 1 references" in wrote.stdout, wrote.stderr
    refused = _mbpoll(plc, HEARTBEAT.modbus, "int", "0")
    assert refused.returncode != 0 and "Illegal data address" in refused.stderr

    seen = _read_back(plc, "opcua")  # through the other protocol: the image itself
    assert seen[INPUT.tag] == 7.25
    assert seen[HEARTBEAT.tag] >= second  # the refused 0 never landed (a busy PLC may not count on)


def test_mbpoll_against_hil_bench_plc_on_the_installed_pymodbus(tmp_path):
    """The soft-PLC as a user starts it (the ``hil-bench plc`` command of this install):
    mbpoll reads the heartbeat counting, writes a set-point and reads it back, and the
    soft-PLC logs no failure. On pymodbus 3.16.3 every request died inside the old server,
    which kept scanning: mbpoll timed out."""
    _need_mbpoll()
    sp = next(t for t in TAGS if t.tag == "GVL_IO.rSpNorth")
    port = free_port()
    exe = Path(sys.executable).with_name("hil-bench")
    log = tmp_path / "plc.log"
    with open(log, "wb") as out:
        proc = subprocess.Popen(
            [str(exe), "plc", "--modbus", f"127.0.0.1:{port}", "--opcua", "off",
             "--backend", "python", "--report-s", "0.5"],
            stdout=out, stderr=subprocess.STDOUT,
        )  # fmt: skip
        try:
            wait_for_port(port, 120.0, proc)
            served = {"modbus": port}
            first = _polled(_mbpoll(served, HEARTBEAT.modbus, "int"), HEARTBEAT.modbus)
            time.sleep(0.5)
            second = _polled(_mbpoll(served, HEARTBEAT.modbus, "int"), HEARTBEAT.modbus)
            wrote = _mbpoll(served, sp.modbus, "float", "13.75")
            assert wrote.returncode == 0 and "Written 1 references" in wrote.stdout, wrote.stderr
            back = _polled(_mbpoll(served, sp.modbus, "float"), sp.modbus)
            time.sleep(1.0)  # a status line or two
        finally:
            proc.terminate()
            proc.wait(timeout=30)
    assert second > first >= 0
    assert back == 13.75
    said = log.read_text()
    assert "failed inside the server" not in said and "Traceback" not in said, said[-3000:]
    assert "never retrieved" not in said, said[-3000:]
