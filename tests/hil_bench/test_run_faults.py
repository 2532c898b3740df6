"""Faults that hit a run from outside while it goes, each against real processes and
sockets: the PLC killed and restarted, the network stalled or cut (a loopback proxy),
the disk full for the log, and the bench killed and started again. Each run must leave
a run folder whose summary and events say what happened."""

from __future__ import annotations

import csv
import json
import resource
import signal
import subprocess
import sys
import time

import pytest
from clirun import ROOT, hil_bench
from liveruns import SPEED, column, events_of, run_in_thread, scenario_file, wait_for_rows
from tcpproxy import TcpProxy

from hil_bench.local_plc import softplc
from hil_bench.probe import probe
from plc.tags import load_tags

LATE_OK = ", timeout_s: 0.1"
"""The link's budget in these runs (wall s): a loopback soft-PLC sharing two loaded cores
answers later than a 10 ms step now and then, which is lateness, not the fault under test
(as the embedded target's ``EMBEDDED_TIMEOUT_S``)."""

pytestmark = [pytest.mark.network, pytest.mark.wallclock]


def _criterion(summary: dict, name: str) -> dict:
    return next(r for r in summary["criteria"] if r["name"] == name)


@pytest.mark.slow
def test_plc_killed_and_restarted_is_a_lost_plc_in_the_report(tmp_path):
    with softplc("--speed", str(SPEED), modbus=False) as plc:
        ports = {"opcua": plc["opcua"], "modbus": None}
        url = f"opc.tcp://127.0.0.1:{plc['opcua']}/dp"
        out = tmp_path / "run"
        # 90 s: the restarted soft-PLC compiles its ST before it listens, on loaded cores
        run = scenario_file(tmp_path, url, duration_s=90.0, link=LATE_OK)
        thread, box = run_in_thread(run, out)
        wait_for_rows(out, 100)  # 10 s simulated
        plc["process"].kill()
        killed_wall = time.monotonic()
        time.sleep(2.0)  # 10 s simulated without a PLC
    with softplc("--speed", str(SPEED), ports=ports):
        thread.join(120)
    down_wall = time.monotonic() - killed_wall
    assert "error" not in box, box.get("error")
    summary = box["result"].summary
    events = events_of(out)
    kinds = [k for _, k, _ in events]
    assert kinds[-1] == "run_end" and summary["complete"]
    lost = [t for t, k, _ in events if k == "plc_lost"]
    back = [t for t, k, _ in events if k == "plc_back"]
    assert len(lost) == 1 and len(back) == 1 and lost[0] < back[0]
    link = summary["link"]
    assert link["losses"] == 1 and link["first_loss_s"] == pytest.approx(lost[0], abs=0.11)
    # the PLC was gone for at least the 2 s of wall time (10 s simulated) it was down
    assert 2.0 * SPEED - 1.0 <= link["lost_s"] <= (down_wall + 3.0) * SPEED
    alive = column(out, "link.alive")
    assert 0.0 in alive and alive[-1] == 1.0
    held = _criterion(summary, "plc_link_held")
    assert held["passed"] is False and held["value"] == 1
    assert summary["verdict"] == "FAIL"
    report = (out / "report.html").read_text()
    assert "plc_lost" in report and "plc_link_held" in report


@pytest.fixture
def proxied_plc():
    """A soft-PLC at :data:`SPEED` behind a loopback proxy: (proxy, bench's URL)."""
    with softplc("--speed", str(SPEED), modbus=False) as plc:
        proxy = TcpProxy(plc["opcua"])
        try:
            yield proxy, f"opc.tcp://127.0.0.1:{proxy.port}/dp"
        finally:
            proxy.close()


@pytest.mark.slow
def test_network_stall_beyond_the_tolerance_loses_the_plc_until_it_clears(tmp_path, proxied_plc):
    proxy, url = proxied_plc
    out = tmp_path / "run"
    thread, box = run_in_thread(scenario_file(tmp_path, url, link=LATE_OK), out)
    wait_for_rows(out, 100)
    proxy.stall()
    time.sleep(1.5)  # 7.5 s simulated: far beyond three 10 ms exchanges
    proxy.heal()
    thread.join(120)
    assert "error" not in box, box.get("error")
    summary = box["result"].summary
    link = summary["link"]
    assert link["losses"] >= 1 and link["missed_exchanges"] >= 3
    assert 1.0 * SPEED <= link["lost_s"] <= 4.0 * SPEED
    kinds = [k for _, k, _ in events_of(out)]
    assert "plc_lost" in kinds and "plc_back" in kinds and kinds[-1] == "run_end"
    assert column(out, "link.alive")[-1] == 1.0
    assert summary["verdict"] == "FAIL" and not _criterion(summary, "plc_link_held")["passed"]


@pytest.mark.slow
def test_network_delay_within_the_tolerance_is_late_but_not_lost(tmp_path, proxied_plc):
    """1 ms on every chunk through the proxy (the Write and the Read go one after the other,
    so at least 4 ms a round trip), with the link's timeout set for that network: every
    exchange is later, none is lost."""
    proxy, url = proxied_plc
    proxy.delay_s = 0.001
    out = tmp_path / "run"
    path = scenario_file(tmp_path, url, duration_s=40.0, link=", timeout_s: 0.05")
    thread, box = run_in_thread(path, out)
    thread.join(120)
    assert "error" not in box, box.get("error")
    summary = box["result"].summary
    assert summary["link"]["losses"] == 0
    assert summary["timing"]["rtt_p50_ms"] >= 4.0
    assert _criterion(summary, "plc_link_held")["passed"]


def _limit_file_size(limit_bytes: int):
    def apply() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))

    return apply


def test_disk_full_for_the_log_stops_the_run_with_what_it_recorded(tmp_path):
    """A file size limit stands in for a full disk: the writer's write fails as it would
    with ENOSPC. The run stops with status 3 and one line saying why; the log keeps whole
    rows only, and the summary is graded from them."""
    limit = 400_000
    path = scenario_file(tmp_path, "softplc", duration_s=600.0)
    out = tmp_path / "run"
    proc = subprocess.run(
        [sys.executable, "-m", "hil_bench.cli", "run", str(path), "--out", str(out)],
        capture_output=True, text=True, cwd=ROOT, timeout=300,
        preexec_fn=_limit_file_size(limit),
    )  # fmt: skip
    assert proc.returncode == 3, proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr
    broken = [line for line in proc.stderr.splitlines() if "run broken" in line]
    assert len(broken) == 1 and "log.csv" in broken[0] and "too large" in broken[0].lower()
    log = (out / "log.csv").read_text()
    assert len(log.encode()) <= limit and log.endswith("\n")
    rows = list(csv.reader(log.splitlines()))
    assert len(rows) > 100 and all(len(r) == len(rows[0]) for r in rows)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and summary["verdict"] == "INCOMPLETE"
    assert "log.csv" in summary["stopped"]
    assert summary["simulated_s"] == pytest.approx(float(rows[-1][0]))
    assert summary["simulated_s"] < 600.0


@pytest.mark.slow
def test_bench_killed_then_started_again_against_the_same_plc(tmp_path):
    tags = load_tags()
    with softplc("--speed", str(SPEED), modbus=False) as plc:
        url = f"opc.tcp://127.0.0.1:{plc['opcua']}/dp"
        path = scenario_file(tmp_path, url, link=LATE_OK)
        first = tmp_path / "first"
        bench = subprocess.Popen(
            [sys.executable, "-m", "hil_bench.cli", "run", str(path), "--out", str(first)],
            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        try:
            wait_for_rows(first, 100)
        finally:
            bench.send_signal(signal.SIGKILL)
            bench.wait(10)
        time.sleep(1.0)  # the PLC's watchdog sees its bench heartbeat stop
        values, _ = probe(url, tags)
        assert values["GVL_IO.xAlmWatchdog"] == 1.0 and plc["process"].poll() is None

        report = hil_bench("report", str(first))
        assert report.returncode == 3, report.stderr  # INCOMPLETE
        killed = json.loads((first / "summary.json").read_text())
        assert killed["verdict"] == "INCOMPLETE" and killed["complete"] is False
        assert (first / "report.html").exists()

        again = hil_bench("run", str(path), "--out", str(tmp_path / "second"), timeout=120)
        assert again.returncode == 0, again.stdout + again.stderr
        second = json.loads((tmp_path / "second" / "summary.json").read_text())
        assert second["verdict"] == "PASS" and second["link"]["losses"] == 0
        values, _ = probe(url, tags)
        assert values["GVL_IO.xAlmWatchdog"] == 1.0  # the second bench has gone too
