"""Several benches and several PLCs, as README "Several benches, several PLCs" states it:
one bench writes a PLC's inputs, any number of clients may read them, and one bench
process can run against several soft-PLCs at once, each run with its own."""

from __future__ import annotations

import itertools
import time

import pytest
from liveruns import SPEED, run_in_thread, scenario_file, wait_for_rows

from hil_bench.local_plc import softplc
from hil_bench.probe import probe
from plc.tags import load_tags

pytestmark = [pytest.mark.network, pytest.mark.wallclock]

HEARTBEAT = "GVL_IO.udiPlcHeartbeat"
BENCH_HEARTBEAT = "GVL_IO.udiBenchHeartbeat"


@pytest.mark.slow
def test_readers_alongside_the_bench_leave_its_run_alone(tmp_path):
    """An HMI or a FAT engineer's probe reads every tag while the bench runs: each read
    sees the PLC and the bench counting, and the run keeps its link."""
    tags = load_tags()
    with softplc("--speed", str(SPEED), modbus=False) as plc:
        url = f"opc.tcp://127.0.0.1:{plc['opcua']}/dp"
        out = tmp_path / "run"
        # a loopback PLC on loaded cores answers late now and then: lateness, not a loss
        thread, box = run_in_thread(
            scenario_file(tmp_path, url, duration_s=40.0, link=", timeout_s: 0.1"), out
        )
        wait_for_rows(out, 50)
        seen = []
        while thread.is_alive() and len(seen) < 8:
            values, _ = probe(url, tags)
            seen.append((values[HEARTBEAT], values[BENCH_HEARTBEAT]))
            time.sleep(0.3)
        thread.join(120)
    assert "error" not in box, box.get("error")
    summary = box["result"].summary
    assert summary["link"]["losses"] == 0 and summary["verdict"] == "PASS"
    plc_beats, bench_beats = zip(*seen, strict=True)
    assert len(seen) >= 4
    assert all(b > a for a, b in itertools.pairwise(plc_beats))
    assert all(b > a for a, b in itertools.pairwise(bench_beats))


@pytest.mark.slow
def test_one_bench_process_runs_against_two_soft_plcs_at_once(tmp_path):
    """Two runs in one process, each against its own soft-PLC: each PLC counts only its
    own bench's heartbeat, and both runs hold station with their links. Two loops share
    one interpreter and two PLCs the two cores, so this runs at twice real time."""
    speed = "2"
    with softplc("--speed", speed, modbus=False) as a, softplc("--speed", speed, modbus=False) as b:
        runs = []
        for name, plc in (("a", a), ("b", b)):
            url = f"opc.tcp://127.0.0.1:{plc['opcua']}/dp"
            path = scenario_file(tmp_path, url, 30.0, name, ", timeout_s: 0.1", float(speed))
            runs.append(run_in_thread(path, tmp_path / name))
        for thread, _ in runs:
            thread.join(120)
        beats = [probe(f"opc.tcp://127.0.0.1:{p['opcua']}/dp", load_tags())[0]
                 for p in (a, b)]  # fmt: skip
    for (_, box), values in zip(runs, beats, strict=True):
        assert "error" not in box, box.get("error")
        summary = box["result"].summary
        assert summary["complete"] and summary["link"]["losses"] == 0
        assert summary["verdict"] == "PASS"
        # one bench heartbeat per exchange: 30 s at 50 ms, give or take the start
        assert 550 <= values[BENCH_HEARTBEAT] <= 650
