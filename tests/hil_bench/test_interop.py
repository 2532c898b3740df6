"""Interoperability: the soft-PLC served to other stacks than the bench's own.

node-opcua (the stack behind Node-RED and many HMIs; it names its application certificate
even on an unsecured channel) and mbpoll (a C Modbus master) each read the PLC heartbeat,
write an input tag, and are refused an output write. What they wrote is read back through
the other protocol, so the soft-PLC's one image is what is checked. ``.ci/run`` installs
both; elsewhere the tests skip, saying what is missing.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import time
from pathlib import Path

import pytest

from hil_bench.local_plc import softplc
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
    assert seen[HEARTBEAT.tag] > second  # the refused write of 0 changed nothing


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


@pytest.mark.skipif(shutil.which("mbpoll") is None, reason="mbpoll is not installed (apt mbpoll)")
def test_mbpoll_reads_the_heartbeat_writes_an_input_and_is_refused_an_output(plc):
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
    assert seen[HEARTBEAT.tag] > second  # the refused write of 0 changed nothing
