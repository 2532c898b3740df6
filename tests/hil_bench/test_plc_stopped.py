"""An E2 stop of the in-process soft-PLC reaches the run: one ``plc_stopped`` event that
names the POU and the ST file:line where the watchdog stopped the scan (issue 12)."""

from __future__ import annotations

import csv
import shutil
from pathlib import Path

from hil_bench.runlog import read_events
from hil_bench.scenario import load_scenario
from hil_bench.session import run_scenario

ROOT = Path(__file__).resolve().parents[2]
DT_S = 0.05
HB = "GVL_IO.udiPlcHeartbeat"
STOPPED = "SYS.xStopped"
BEATS = 40
"""The runaway loop starts once the bench heartbeat passes this count (one per exchange)."""

SCENARIO = f"""\
name: runaway_scan
vessel: psv
target: softplc
duration_s: 6
dt_s: {DT_S}
environment: {{seed: 3}}
setpoint: {{north_m: 0.0, east_m: 0.0, heading_deg: 0.0}}
plc: {{st: st}}
"""
RUNAWAY = f"""\
    WHILE GVL_IO.udiBenchHeartbeat > UDINT#{BEATS} DO
        GVL_IO.udiPlcHeartbeat := GVL_IO.udiPlcHeartbeat + UDINT#1;
    END_WHILE;
"""


def _log(folder: Path) -> list[dict[str, str]]:
    with open(folder / "log.csv", newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _runaway_st(folder: Path) -> tuple[Path, int]:
    """The shipped ST with a loop that never ends at the end of DP_MAIN: (its file, the
    WHILE's line, counted from 1)."""
    shutil.copytree(ROOT / "plc" / "st", folder)
    main = folder / "DP_MAIN.st"
    lines = main.read_text(encoding="utf-8").splitlines(keepends=True)
    end = max(i for i, ln in enumerate(lines) if ln.strip() == "END_PROGRAM")
    lines[end:end] = [RUNAWAY]
    main.write_text("".join(lines), encoding="utf-8")
    return main, end + 1


def test_an_e2_stop_in_process_is_an_event_naming_pou_and_line(tmp_path):
    main, line = _runaway_st(tmp_path / "st")
    scenario = tmp_path / "runaway.yaml"
    scenario.write_text(SCENARIO, encoding="utf-8")
    result = run_scenario(load_scenario(scenario), tmp_path / "run", report=False)
    events = read_events(result.folder)
    stopped = [e for e in events if e[1] == "plc_stopped"]
    assert len(stopped) == 1, events
    t_s, _, detail = stopped[0]
    assert f"{main}:{line}:" in detail and "PROGRAM DP_MAIN" in detail, detail
    assert detail.startswith("E2: ") and detail.endswith("outputs at their safe values")
    # not before the bench heartbeat passed BEATS; within a few cycles (simulated time)
    assert BEATS * DT_S < t_s < BEATS * DT_S + 1.0
    # at the watchdog's firing, when the outputs go safe: after the last log row where the
    # heartbeat (safe value 0) counts, by the next; the stopped status rises there too
    rows = [(float(r["t_s"]), float(r[f"plc.{HB}"]), float(r[f"plc.{STOPPED}"]))
            for r in _log(result.folder)]  # fmt: skip
    last_counting = max(t for t, beat, _ in rows if beat > 0)
    assert last_counting < t_s <= min(t for t, _, _ in rows if t > last_counting)
    assert all(stopped == (t >= t_s) for t, _, stopped in rows)
    trip = next(c for c in result.summary["criteria"] if c["name"] == "no_watchdog_trip")
    assert trip["passed"] is False
