"""Runs of a scenario on the wall clock against a live PLC, for the tests of faults
from outside (a PLC killed, a network stalled) and of several benches at once."""

from __future__ import annotations

import csv
import threading
import time
from pathlib import Path

from hil_bench.scenario import load_scenario
from hil_bench.session import run_scenario

SPEED = 5.0
"""Wall-clock factor of these runs: 60 s simulated in 12 s."""
DT_S = 0.05


def scenario_file(
    folder: Path,
    target: str,
    duration_s: float = 60.0,
    name: str = "held",
    link: str = "",
    speed: float = SPEED,
) -> Path:
    """Station keeping in light weather against ``target``, at ``speed``. These runs test
    the link and the recording; ``realtime_held`` is off, since whether a loaded machine
    kept real time is not what they test (``test_grading`` grades it on a starved run)."""
    path = folder / f"{name}.yaml"
    path.write_text(
        f"name: {name}\nvessel: psv\ntarget: '{target}'\nduration_s: {duration_s}\n"
        f"dt_s: {DT_S}\nlink: {{speed: {speed}{link}}}\n"
        "environment:\n  wind: {speed_kn: 10, from_deg: 90}\n  seed: 5\n"
        "initial: {north_m: 0, east_m: 0, heading_deg: 0}\n"
        "setpoint: {north_m: 0, east_m: 0, heading_deg: 0}\n"
        "criteria: {settle_s: 20, realtime_held: false}\n",
        encoding="utf-8",
    )
    return path


def run_in_thread(path: Path, out: Path) -> tuple[threading.Thread, dict]:
    box: dict = {}

    def go() -> None:
        try:
            box["result"] = run_scenario(load_scenario(path), out, report=True)
        except BaseException as exc:  # handed to the test
            box["error"] = exc

    thread = threading.Thread(target=go)
    thread.start()
    return thread, box


def events_of(folder: Path) -> list[tuple[float, str, str]]:
    with open(folder / "events.csv", newline="") as f:
        return [(float(r["t_s"]), r["event"], r["detail"]) for r in csv.DictReader(f)]


def column(folder: Path, name: str) -> list[float]:
    with open(folder / "log.csv", newline="") as f:
        return [float(r[name]) for r in csv.DictReader(f)]


def wait_for_rows(folder: Path, rows: int, timeout_s: float = 60.0) -> None:
    """Until the run's log holds ``rows`` rows: the run is under way."""
    end = time.monotonic() + timeout_s
    log = folder / "log.csv"
    while time.monotonic() < end:
        if log.exists() and log.read_text().count("\n") > rows:
            return
        time.sleep(0.1)
    raise TimeoutError(f"{log} did not reach {rows} rows")
