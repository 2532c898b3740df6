"""`hil-bench probe`: every tag read once over each protocol, nothing written."""

from __future__ import annotations

import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from pymodbus.client import ModbusTcpClient

from hil_bench.certs import ensure_client_certificate
from hil_bench.local_plc import softplc
from hil_bench.probe import probe
from plc.modbus_codec import to_registers
from plc.tags import load_tags

pytestmark = [pytest.mark.network]

ROOT = Path(__file__).resolve().parents[2]


def test_probe_reads_every_tag_on_both_protocols_and_writes_nothing():
    """A set-point a client wrote is still there after probing; the heartbeat counts on."""
    tags = load_tags()
    sp = next(t for t in tags if t.tag == "GVL_IO.rSpNorth")
    with softplc() as plc:
        writer = ModbusTcpClient("127.0.0.1", port=plc["modbus"])
        writer.connect()
        writer.write_registers(sp.modbus, to_registers("REAL", 12.5, "big"), device_id=1)
        writer.close()
        first, rtt = probe(f"modbus://127.0.0.1:{plc['modbus']}", tags)
        time.sleep(0.2)
        second, _ = probe(f"opc.tcp://127.0.0.1:{plc['opcua']}/dp", tags)
    assert set(first) == set(second) == {t.tag for t in tags}
    assert first["GVL_IO.rSpNorth"] == second["GVL_IO.rSpNorth"] == 12.5
    assert second["GVL_IO.udiPlcHeartbeat"] > first["GVL_IO.udiPlcHeartbeat"] >= 0
    assert rtt > 0


def test_probe_of_nothing_exits_3_naming_the_address():
    """No PLC at the address: one error line, status 3, as ``run`` gives for the same URL
    (issue 12: the same cause is the same status)."""
    out = subprocess.run([sys.executable, "-m", "hil_bench.cli", "probe", "modbus://127.0.0.1:9"],
                         cwd=ROOT, capture_output=True, text=True, timeout=60)  # fmt: skip
    assert out.returncode == 3
    assert "127.0.0.1:9" in out.stderr
    assert "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_probe_of_a_secure_plc_takes_the_links_url_options(tmp_path):
    """A soft-PLC with only SignAndEncrypt, a trust list and a user: the probe gets in with
    the bench's certificate and login in the URL, and not without them."""
    bench = ensure_client_certificate(pki_dir=tmp_path / "bench")
    trusted = tmp_path / "trusted"
    trusted.mkdir()
    shutil.copy(bench.cert_path, trusted / "bench.der")
    users = tmp_path / "users.yaml"
    users.write_text("fat: s3cret\n")
    tags = load_tags()
    args = ("--secure", "--pki", str(tmp_path / "plc"), "--trust", str(trusted),
            "--users", str(users))  # fmt: skip
    with softplc(*args, modbus=False) as plc:
        base = f"127.0.0.1:{plc['opcua']}/dp"
        query = (f"?security=Basic256Sha256,SignAndEncrypt&cert_path={bench.cert_path}"
                 f"&key_path={bench.key_path}")  # fmt: skip
        values, rtt = probe(f"opc.tcp://fat:s3cret@{base}{query}", tags)
        assert set(values) == {t.tag for t in tags} and rtt > 0
        assert values["GVL_IO.udiPlcHeartbeat"] > 0
        with pytest.raises(ConnectionError, match="no endpoint with security None"):
            probe(f"opc.tcp://{base}", tags)
        with pytest.raises(ConnectionError, match=r"BadUserAccessDenied|BadIdentityToken"):
            probe(f"opc.tcp://fat:wrong@{base}{query}", tags)
