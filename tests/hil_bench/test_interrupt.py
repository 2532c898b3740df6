"""A run interrupted as an engineer interrupts it: Ctrl-C in a terminal, which sends SIGINT to
the whole foreground process group (the bench and every child it started), and SIGTERM
from a supervisor. Both must leave the same run folder: exit 130, graded so far, the
report drawn, and an ``events.csv`` that reads back whole."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from clirun import ROOT, hil_bench

from hil_bench.runlog import read_events

pytestmark = [pytest.mark.wallclock, pytest.mark.network]

INTERRUPTED = 130


def _rows(log: Path) -> int:
    try:
        return max(0, log.read_bytes().count(b"\n") - 1)
    except FileNotFoundError:
        return 0


def _start(out: Path, target: str) -> subprocess.Popen:
    """``hil-bench run`` as the leader of its own process group, as a shell starts it (the
    paper's case starts at rest: no wall-clock pre-roll before the log begins)."""
    return subprocess.Popen(
        [sys.executable, "-m", "hil_bench.cli", "run", "scenarios/paper_beam_sea.yaml",
         "--target", target, "--speed", "5", "--out", str(out)],
        cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, process_group=0,
    )  # fmt: skip


def _interrupt_when_logging(proc: subprocess.Popen, log: Path, send) -> str:
    """Wait until the run has logged 50 rows, ``send`` the signal, and return stderr."""
    try:
        deadline = time.monotonic() + 180.0
        while _rows(log) < 50:
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "the run logged no 50 rows"
            time.sleep(0.05)
        send(proc)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(10)
    return err.decode()


def _ctrl_c(proc: subprocess.Popen) -> None:
    os.killpg(proc.pid, signal.SIGINT)  # what a terminal does: the whole group


def _sigterm(proc: subprocess.Popen) -> None:
    os.kill(proc.pid, signal.SIGTERM)


@pytest.mark.slow
@pytest.mark.parametrize("send", [_ctrl_c, _sigterm], ids=["ctrl-c", "sigterm"])
@pytest.mark.parametrize("target", ["embedded", "softplc"])
def test_an_interrupted_run_is_graded_so_far_and_its_folder_reads_back(tmp_path, send, target):
    out = tmp_path / "run"
    proc = _start(out, target)
    err = _interrupt_when_logging(proc, out / "log.csv", send)
    assert proc.returncode == INTERRUPTED, err
    assert "Traceback" not in err
    summary = json.loads((out / "summary.json").read_text())
    assert (out / "report.html").stat().st_size > 0
    assert summary["complete"] is False and summary["verdict"] == "INCOMPLETE"
    assert summary["damaged_rows"] == []
    # every row of events.csv has its three fields, and the stop says why
    events = read_events(out)  # strict: raises on a damaged row
    kinds = [kind for _, kind, _ in events]
    assert kinds[0] == "run_start"
    assert ("run_stopped", "interrupted") in [(k, d) for _, k, d in events]
    assert not any("Traceback" in d or "KeyboardInterrupt" in d for _, _, d in events)
    # graded as far as it got: the summary's time is the last logged row's
    with open(out / "log.csv", newline="") as f:
        last_t = [float(r["t_s"]) for r in csv.DictReader(f)][-1]
    assert summary["simulated_s"] == pytest.approx(last_t)
    rep = hil_bench("report", str(out))
    assert rep.returncode == 3, rep.stderr  # INCOMPLETE
    assert "warning" not in rep.stderr


@pytest.mark.slow
def test_report_passes_over_a_damaged_event_row_and_names_it(tmp_path):
    out = tmp_path / "run"
    scenario = tmp_path / "short.yaml"
    scenario.write_text("name: short\nduration_s: 20\ntarget: sil\n", encoding="utf-8")
    done = hil_bench("run", str(scenario), "--out", str(out))
    assert done.returncode == 0, done.stderr
    lines = (out / "events.csv").read_text().splitlines(keepends=True)
    # a traceback line that an older bench let in from a child's stderr, at line 3
    lines.insert(2, "KeyboardInterrupt\n")
    (out / "events.csv").write_text("".join(lines))
    rep = hil_bench("report", str(out))
    assert rep.returncode == 0, rep.stderr
    assert f"{out / 'events.csv'}:3: 1 fields, expected t_s,event,detail" in rep.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["damaged_rows"] == [
        f"{out / 'events.csv'}:3: 1 fields, expected t_s,event,detail"
    ]
    assert summary["complete"] is True  # the rows around it were read


def test_an_event_detail_with_commas_quotes_and_line_ends_reads_back_as_written(tmp_path):
    from hil_bench.recorder import Recorder
    from hil_bench.runner import Bench
    from plc.tags import load_tags
    from vessel_model import load_vessel

    vessel = load_vessel("psv")
    rec = Recorder(tmp_path, vessel, load_tags(), Bench(vessel, {}), 1)
    detail = 'refused, "twice"\nsecond line'
    rec.event(1.5, "plc_lost", detail)
    rec.close()
    assert read_events(tmp_path) == [(1.5, "plc_lost", detail)]
