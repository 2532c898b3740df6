"""Broken from the start is broken, and the PLC's clock is the bench's (issue 12, cases 2,
5, 6), as a FAT engineer met them: each against a real soft-PLC process and the real CLI.

- a bench at ×10 against a soft-PLC at ×5 stops with status 3 naming both speeds; at the
  same speed it runs;
- ``modbus://`` pointed at the OPC UA port, a register map moved by 1000, and a map whose
  inputs the PLC refuses end the run at once with status 3 and one line; probe on the
  same URL says the same, without a traceback;
- a map the PLC refuses in the middle of a run is a lost PLC, graded so.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time

import pytest
from clirun import ROOT, hil_bench
from liveruns import SPEED, events_of, run_in_thread, scenario_file, wait_for_rows
from tcpproxy import TcpProxy

from hil_bench.local_plc import softplc
from hil_bench.start_check import SPEED_TOLERANCE, speed_mismatch
from plc.tags import TAGS_FILE

pytestmark = [pytest.mark.network]

LATE_OK = ", timeout_s: 0.1"
"""A loopback soft-PLC on loaded cores answers late now and then: lateness, not a fault."""


def _moved(tmp_path, shift: int, direction: str | None = None):
    """The shipped tag file with every register (of ``direction`` only, if given) moved
    by ``shift``."""
    lines = []
    for line in TAGS_FILE.read_text(encoding="utf-8").splitlines():
        if direction is None or f"dir: {direction}" in line:
            line = re.sub(r"modbus: (\d+)", lambda m: f"modbus: {int(m.group(1)) + shift}", line)
        lines.append(line)
    path = tmp_path / f"moved_{direction or 'all'}.yaml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _one_line(text: str) -> str:
    lines = text.strip().splitlines()
    assert len(lines) == 1, text
    assert "Traceback" not in text
    return lines[0]


# -- the PLC's clock against the bench's


def test_speed_mismatch_by_hand() -> None:
    """A 50 ms task predicts 20 counts per simulated second. 100 counts in one wall second
    against a bench at ×10 (10 simulated s) are 10 per simulated second: a PLC at ×5."""
    said = speed_mismatch(100.0, 1.0, 50.0, 10.0)
    assert said is not None
    assert "counts 10 scans per simulated second" in said and "predicts 20" in said
    assert "runs at ×5, the bench at ×10" in said
    assert speed_mismatch(200.0, 1.0, 50.0, 10.0) is None
    # the tolerance either way, and a PLC at ×1 against a bench at ×10
    assert speed_mismatch(200.0 * (1 + SPEED_TOLERANCE * 0.9), 1.0, 50.0, 10.0) is None
    assert speed_mismatch(200.0 * (1 - SPEED_TOLERANCE * 0.9), 1.0, 50.0, 10.0) is None
    assert "runs at ×1, the bench at ×10" in speed_mismatch(40.0, 2.0, 50.0, 10.0)
    # the closest speeds one confuses: a PLC at x4 (80 counts a wall second) and a bench
    # at x5 (which predicts 100), either way round
    assert "runs at ×4, the bench at ×5" in speed_mismatch(80.0, 1.0, 50.0, 5.0)
    assert "runs at ×5, the bench at ×4" in speed_mismatch(100.0, 1.0, 50.0, 4.0)
    # a late bench saw the changes late: 80 counts in 1 ± 0.2 s may be 100 in 0.8 s, a PLC
    # at x5 (no mismatch); in 1 ± 0.02 s they are at most 81.6 a second, x4.1
    assert speed_mismatch(80.0, 1.0, 50.0, 5.0, spread_s=0.2) is None
    assert "the bench at ×5" in speed_mismatch(80.0, 1.0, 50.0, 5.0, spread_s=0.02)


@pytest.mark.slow
@pytest.mark.wallclock
def test_a_bench_at_10_against_a_plc_at_5_stops_naming_both_speeds(tmp_path) -> None:
    with softplc("--speed", "5") as plc:
        path = scenario_file(tmp_path, f"modbus://127.0.0.1:{plc['modbus']}", 30.0, speed=10)
        res = hil_bench("run", str(path), "--out", str(tmp_path / "run"), timeout=120)
    assert res.returncode == 3, res.stdout + res.stderr
    line = _one_line(res.stderr)
    assert "speed mismatch" in line and "the bench at ×10" in line, line
    plc_speed = float(re.search(r"it runs at ×([0-9.]+), the bench", line).group(1))
    assert plc_speed == pytest.approx(5.0, rel=0.1), line  # measured: right to a few %
    # stopped before the vessel's run: no row of it was logged
    assert not [k for _, k, _ in events_of(tmp_path / "run") if k in ("plc_ready", "run_end")]


@pytest.mark.slow
@pytest.mark.wallclock
def test_matching_speeds_run_and_say_the_plc_clock_was_checked(tmp_path) -> None:
    with softplc("--speed", "10") as plc:
        path = scenario_file(tmp_path, f"modbus://127.0.0.1:{plc['modbus']}", 30.0,
                             link=LATE_OK, speed=10)  # fmt: skip
        res = hil_bench("run", str(path), "--out", str(tmp_path / "run"), timeout=180)
    assert res.returncode in (0, 1), res.stdout + res.stderr
    assert "speed mismatch" not in res.stderr
    events = events_of(tmp_path / "run")
    clock = [d for _, k, d in events if k == "plc_clock"]
    assert len(clock) == 1 and "at ×10 predicts" in clock[0], clock
    assert events[-1][1] == "run_end"


# -- broken from the start


@pytest.mark.slow
def test_modbus_at_the_opcua_port_is_broken_at_once_in_run_and_probe(tmp_path) -> None:
    with softplc() as plc:
        url = f"modbus://127.0.0.1:{plc['opcua']}"
        ran = hil_bench("run", str(scenario_file(tmp_path, url, 300.0, speed=1)),
                        "--out", str(tmp_path / "run"), timeout=120)  # fmt: skip
        probed = hil_bench("probe", url, timeout=60)
    for res in (ran, probed):
        assert res.returncode == 3, res.stdout + res.stderr
        line = _one_line(res.stderr)
        assert f"127.0.0.1:{plc['opcua']}" in line
        assert "gives no Modbus answer: another protocol's port" in line, line
    assert not (tmp_path / "run" / "log.csv").exists() or not [
        k for _, k, _ in events_of(tmp_path / "run") if k == "run_end"
    ]


@pytest.mark.slow
def test_opcua_at_the_modbus_port_is_broken_at_once_in_run_and_probe(tmp_path) -> None:
    with softplc() as plc:
        url = f"opc.tcp://127.0.0.1:{plc['modbus']}/dp"
        ran = hil_bench("run", str(scenario_file(tmp_path, url, 300.0, speed=1)),
                        "--out", str(tmp_path / "run"), timeout=120)  # fmt: skip
        probed = hil_bench("probe", url, timeout=60)
    for res in (ran, probed):
        assert res.returncode == 3, res.stdout + res.stderr
        line = _one_line(res.stderr)
        assert url in line and "no OPC UA answer (another protocol's port" in line, line


@pytest.mark.slow
def test_a_register_map_moved_by_1000_is_broken_at_start(tmp_path) -> None:
    """The soft-PLC serves every register 1000 further on; the bench has the shipped file."""
    with softplc("--tags", str(_moved(tmp_path, 1000))) as plc:
        url = f"modbus://127.0.0.1:{plc['modbus']}"
        ran = hil_bench("run", str(scenario_file(tmp_path, url, 300.0, speed=1)),
                        "--out", str(tmp_path / "run"), timeout=120)  # fmt: skip
        probed = hil_bench("probe", url, timeout=60)
    for res in (ran, probed):
        assert res.returncode == 3, res.stdout + res.stderr
        line = _one_line(res.stderr)
        assert "refused the read of registers 200..291" in line
        assert "ILLEGAL DATA ADDRESS; does its map match the tag file?" in line


@pytest.mark.slow
def test_inputs_the_plc_refuses_end_the_run_at_its_first_exchanges(tmp_path) -> None:
    """Outputs where the tag file says, inputs elsewhere: the link opens (it reads), and
    its first writes are refused. The start check ends the run there, naming the error."""
    with softplc("--tags", str(_moved(tmp_path, 1000, "to_plc"))) as plc:
        url = f"modbus://127.0.0.1:{plc['modbus']}"
        res = hil_bench("run", str(scenario_file(tmp_path, url, 300.0, speed=1)),
                        "--out", str(tmp_path / "run"), timeout=120)  # fmt: skip
    assert res.returncode == 3, res.stdout + res.stderr
    line = _one_line(res.stderr)
    assert "the first exchanges with the PLC brought no fresh outputs" in line
    assert "refused the write of registers 0..65" in line
    assert "does its map match the tag file?" in line


# -- a link error later in a run


@pytest.mark.slow
@pytest.mark.wallclock
def test_a_map_refused_mid_run_is_a_lost_plc_graded_so(tmp_path) -> None:
    """Mid-run the bench's connection is switched (a loopback proxy) from a PLC with the
    shipped map to one whose inputs are elsewhere: every exchange is then refused. The run
    goes on without a traceback, the PLC lost with the error named, and plc_link_held
    fails."""
    speed = str(SPEED)
    moved = _moved(tmp_path, 1000, "to_plc")
    with (
        softplc("--speed", speed, opcua=False) as good,
        softplc("--speed", speed, "--tags", str(moved), opcua=False) as refusing,
    ):
        proxy = TcpProxy(good["modbus"])
        try:
            out = tmp_path / "run"
            # misses of the switch itself (the connection closed) are not the loss: the
            # limit leaves room for them
            path = scenario_file(tmp_path, f"modbus://127.0.0.1:{proxy.port}", 60.0,
                                 link=LATE_OK + ", miss_limit: 6")  # fmt: skip
            thread, box = run_in_thread(path, out)
            wait_for_rows(out, 100)  # 10 s of the run
            proxy.target_port = refusing["modbus"]
            proxy.cut()
            proxy.heal()
            thread.join(180)
        finally:
            proxy.close()
    assert not thread.is_alive()
    assert "error" not in box, box.get("error")
    summary = box["result"].summary
    events = events_of(out)
    assert events[-1][1] == "run_end" and summary["complete"]
    lost = [d for _, k, d in events if k == "plc_lost"]
    assert len(lost) == 1, events
    assert "refused the write of registers 0..65" in lost[0]
    assert "ILLEGAL DATA ADDRESS; does its map match the tag file?" in lost[0]
    assert "plc_back" not in [k for _, k, _ in events]
    held = next(r for r in summary["criteria"] if r["name"] == "plc_link_held")
    assert held["passed"] is False and held["value"] == 1
    assert summary["verdict"] == "FAIL"


# -- the manual's FAT steps (docs/fat.md), as written, against a soft-PLC standing in for an AC500


def _readme_command(pattern: str) -> list[str]:
    """docs/fat.md's command matching ``pattern`` (its lines joined), split into words."""
    text = (ROOT / "docs" / "fat.md").read_text(encoding="utf-8")
    found = re.search(pattern, text, re.S)
    assert found, pattern
    return " ".join(found.group(1).split()).split()


def _at(words: list[str], url: str, tags: str) -> list[str]:
    """The command with the manual's example PLC and tag file replaced by the test's."""
    return [url if w == "modbus://192.0.2.10:502" else tags if w == "ac500_tags.yaml" else w
            for w in words]  # fmt: skip


@pytest.mark.slow
@pytest.mark.wallclock
def test_the_manual_fat_steps_against_a_moved_little_endian_soft_plc(tmp_path) -> None:
    """The soft-PLC serves a map moved by 1000 in little word order, at speed 1 as an AC500
    runs. Step 2's probe without the word order warns about it; step 3's run, as written,
    passes the start check at x1 and is waiting for the PLC when it is stopped (SIGTERM,
    as a terminal's user would stop it: 130)."""
    moved = _moved(tmp_path, 1000)
    probe_cmd = _readme_command(r"`hil-bench (probe modbus://192\.0\.2\.10:502 [^`]*)`")
    run_cmd = _readme_command(r"`hil-bench (run scenarios/dp2/posref1_jump\.yaml [^`]*)`")
    assert "--word-order" in run_cmd and "--word-order" not in probe_cmd
    with softplc("--tags", str(moved), "--word-order", "little") as plc:
        url = f"modbus://127.0.0.1:{plc['modbus']}"
        probed = hil_bench(*_at(probe_cmd, url, str(moved)), timeout=60)
        right = hil_bench(*_at(probe_cmd, url, str(moved)), "--word-order", "little", timeout=60)
        out = tmp_path / "run"
        proc = subprocess.Popen(
            [sys.executable, "-m", "hil_bench.cli", *_at(run_cmd, url, str(moved)),
             "--out", str(out)],
            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            env={**os.environ, "COLUMNS": "1000"},
        )  # fmt: skip
        try:
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline and proc.poll() is None:
                if (out / "events.csv").exists() and any(
                    k == "plc_clock" for _, k, _ in events_of(out)
                ):
                    break
                time.sleep(0.2)
            proc.send_signal(signal.SIGTERM)
            stdout, stderr = proc.communicate(timeout=120)
        finally:
            if proc.poll() is None:
                proc.kill()
    assert probed.returncode == 0 and "word order big" in probed.stdout
    assert "try --word-order little" in probed.stdout
    assert right.returncode == 0 and "warning:" not in right.stdout, right.stdout
    assert "1220..1221" in right.stdout  # the heartbeat's registers, moved
    assert proc.returncode == 130, stdout + stderr
    assert "wall clock ×1" in stdout and "Traceback" not in stderr
    clock = [d for _, k, d in events_of(out) if k == "plc_clock"]
    assert len(clock) == 1 and "at ×1 predicts" in clock[0], clock
