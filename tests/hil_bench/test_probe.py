"""`hil-bench probe`: every tag read over each protocol, nothing written; what looks wrong
(a heartbeat that does not count as predicted, a REAL not finite, a value out of range)
is a warning (issue 12, case 7)."""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from clirun import hil_bench
from pymodbus.client import ModbusTcpClient

from hil_bench.certs import ensure_client_certificate
from hil_bench.local_plc import softplc
from hil_bench.probe import inspect, probe, value_warnings
from plc.modbus_codec import to_registers
from plc.tags import Tag, load_tags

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


def _counted(warning: str) -> int:
    return int(re.search(r"counted (\d+) in", warning).group(1))


@pytest.mark.slow
def test_a_wrong_word_order_on_an_idle_plc_is_a_warning_not_silence():
    """A soft-PLC serving little word order, probed big: every REAL of the idle PLC reads 0
    either way, but its heartbeat counts in its low register, read as the high one, in
    steps of 65536. Probed little, nothing is wrong."""
    tags = load_tags()
    hb = next(t for t in tags if t.role == "plc_heartbeat")
    with softplc("--word-order", "little") as plc:
        url = f"modbus://127.0.0.1:{plc['modbus']}"
        wrong = inspect(url, tags, word_order="big")
        right = inspect(url, tags, word_order="little")
        shown = subprocess.run([sys.executable, "-m", "hil_bench.cli", "probe", url],
                               cwd=ROOT, capture_output=True, text=True, timeout=60,
                               env={**os.environ, "COLUMNS": "1000"})  # fmt: skip
    assert (wrong.word_order, right.word_order) == ("big", "little")
    beat = [w for w in wrong.warnings if w.startswith(hb.tag)]
    assert len(beat) == 1 and "the word order is wrong" in beat[0], wrong.warnings
    assert "try --word-order little" in beat[0]
    counted = _counted(beat[0])
    assert counted > 0 and counted % 65536 == 0  # 20 scans a second, each 65536 read big
    assert right.warnings == [], right.warnings
    # a PLC that has scanned for a second, read right, has a heartbeat of at least 20
    assert right.values[hb.tag] >= 20 and right.where[hb.tag] == f"{hb.modbus}..{hb.modbus + 1}"
    # the command line shows the registers and the word order used, and warns
    assert shown.returncode == 0, shown.stderr
    assert "word order big" in shown.stdout and f"{hb.modbus}..{hb.modbus + 1}" in shown.stdout
    assert "warning: GVL_IO.udiPlcHeartbeat (the PLC heartbeat) counted" in shown.stdout
    assert "Traceback" not in shown.stdout + shown.stderr


def test_a_plc_at_another_speed_is_warned_about_and_opcua_shows_node_ids():
    """A soft-PLC at x5 counts 100 a second: probed as a x1 PLC it is warned about, probed
    as x5 not. Over OPC UA the table's address is the node id."""
    tags = load_tags()
    hb = next(t for t in tags if t.role == "plc_heartbeat")
    with softplc("--speed", "5") as plc:
        url = f"opc.tcp://127.0.0.1:{plc['opcua']}/dp"
        as_1 = inspect(url, tags)
        as_5 = inspect(url, tags, speed=5.0)
    beat = [w for w in as_1.warnings if w.startswith(hb.tag)]
    assert len(beat) == 1 and "another speed (--speed)" in beat[0], as_1.warnings
    assert _counted(beat[0]) == pytest.approx(100 * as_1.interval_s, rel=0.25)
    assert as_5.warnings == [], as_5.warnings
    assert as_5.word_order is None and as_5.where[hb.tag] == hb.opcua


def test_value_warnings_by_hand():
    """A REAL that is NaN, a value outside its range, one inside and one without a range."""
    base = {"direction": "from_plc", "modbus": 0, "opcua": "", "bench": None, "tolerance": None}
    tags = [
        Tag("a", "REAL", unit="ms", plausible=(0.0, 100.0), **base),
        Tag("b", "REAL", unit="ms", plausible=(0.0, 100.0), **base),
        Tag("c", "INT", unit="", plausible=(0.0, 2.0), **base),
        Tag("d", "REAL", unit="m", **base),
    ]
    values = {"a": math.nan, "b": -0.044, "c": 2.0, "d": -7.9e20}
    said = value_warnings(tags, values, "big")
    assert said == [
        "a reads nan: not a finite REAL (word order big?)",
        "b reads -0.044 ms, outside its range [0, 100] (word order big?)",
    ]
    assert value_warnings(tags, {**values, "a": 1.0, "b": 1.0}, None) == []


@pytest.mark.parametrize(
    "url, said",
    [
        ("modbus://127.0.0.1:9?colour=red", "unknown option 'colour'"),
        ("modbus://127.0.0.1:99999", "Port out of range"),
        ("opc.tcp://127.0.0.1:9/dp?security=Foo", "OPC UA security 'Foo'"),
    ],
)
def test_a_url_no_link_takes_is_bad_input_from_probe_as_from_run(tmp_path, url, said):
    """One line naming the URL, status 2, no traceback: the same from probe and from run."""
    probed = hil_bench("probe", url, timeout=60)
    ran = hil_bench("run", "scenarios/calm_box.yaml", "--target", url,
                    "--out", str(tmp_path / "run"), timeout=120)  # fmt: skip
    for res in (probed, ran):
        assert res.returncode == 2, res.stdout + res.stderr
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and url in lines[0] and said in lines[0], res.stderr
        assert "Traceback" not in res.stdout + res.stderr
