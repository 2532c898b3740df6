"""The streaming log: what ``log.csv`` holds is the vessel's state at each logged step, and
a run killed outright keeps what it had logged until about a second before.

log.csv is read here with the csv module, not the bench's own reader.
"""

from __future__ import annotations

import base64
import csv
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from clirun import hil_bench

from hil_bench.faults import Timeline
from hil_bench.links import SilLink
from hil_bench.recorder import Recorder
from hil_bench.runner import Bench, run
from hil_bench.scenario import load_scenario
from plc.frames import FrameLayout, FrameView
from plc.tags import TAGS_FILE, load_tags
from vessel_model import load_vessel

ROOT = Path(__file__).resolve().parents[2]
TAGS = load_tags(TAGS_FILE)
LAYOUT = FrameLayout(TAGS)
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _read_csv(path: Path) -> tuple[list[str], list[list[str]]]:
    """Header and complete rows (a last line cut without its newline is left out)."""
    text = path.read_text(encoding="utf-8")
    if not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    rows = list(csv.reader(text.splitlines()))
    return rows[0], rows[1:]


def _floats(rows: list[list[str]]) -> np.ndarray:
    return np.array([[float(x) if x != "" else math.nan for x in r] for r in rows])


class Snapshot:
    """Observer after the recorder: the state at every step the recorder logs, by hand."""

    def __init__(self, bench: Bench, every: int) -> None:
        self.bench, self.every, self.k, self.rows = bench, every, 0, []

    def __call__(self, t_s, vessel, inputs, outputs) -> None:
        self.k += 1
        if self.k % self.every:
            return
        op = self.bench.operator
        r = {
            "t_s": t_s,
            "sp.north_m": op["north_m"],
            "sp.east_m": op["east_m"],
            "sp.heading_deg": op["heading_deg"],
            "sp.mode": op["mode"],
            "vessel.north_m": vessel.eta[0],
            "vessel.east_m": vessel.eta[1],
            "vessel.heading_deg": math.degrees(vessel.eta[2]),
            "vessel.total_north_m": vessel.eta_total[0],
            "vessel.total_east_m": vessel.eta_total[1],
            "vessel.total_heading_deg": math.degrees(vessel.eta_total[2]),
            "vessel.u_m_s": vessel.nu[0],
            "vessel.v_m_s": vessel.nu[1],
            "vessel.r_deg_s": math.degrees(vessel.nu[2]),
            "error.position_m": math.hypot(
                vessel.eta[0] - op["north_m"], vessel.eta[1] - op["east_m"]
            ),
            "error.heading_deg": (math.degrees(vessel.eta[2]) - op["heading_deg"] + 180.0) % 360.0
            - 180.0,
            "lost": vessel.thrusters.command_lost,
        }
        for load in ("wind", "waves"):
            for i, ax in enumerate(("x_kn", "y_kn", "n_knm")):
                r[f"load.{load}_{ax}"] = vessel.loads[load][i] / 1e3
        for i, ax in enumerate(("x_kn", "y_kn", "n_knm")):
            r[f"load.thrust_{ax}"] = vessel.thrusters.force[i] / 1e3
        s = vessel.thrusters.s
        for i, name in enumerate(vessel.thrusters.names):
            r[f"thr.{name}.rpm"] = 60.0 * s[i, 0]
            r[f"thr.{name}.angle_deg"] = math.degrees(s[i, 1])
            r[f"thr.{name}.pitch_pct"] = 100.0 * s[i, 2]
            r[f"thr.{name}.thrust_kn"] = s[i, 3] / 1e3
            r[f"thr.{name}.power_kw"] = s[i, 4] / 1e3
        for name, value in zip(vessel.commands.names, vessel.commands.values, strict=True):
            r[f"cmd.{name}"] = value
        for name, value in zip(
            vessel.sensors.frame.names, vessel.sensors.frame.values, strict=True
        ):
            r[f"sensor.{name}"] = value
        pl = vessel.plant
        for b, bus in enumerate(pl.params.buses):
            r[f"power.bus_{bus}_load_kw"] = pl.bus_load_w[b] / 1e3
            r[f"power.bus_{bus}_available_kw"] = pl.bus_available_w[b] / 1e3
        for g, name in enumerate(pl.gen_names):
            r[f"power.{name}_load_kw"] = pl.gen_load_w[g] / 1e3
        for name, value in FrameView(LAYOUT, outputs).items():
            r[f"plc.{name}"] = value
        self.rows.append(r)


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """20 s of the beam-sea case in SIL, a row every 0.1 s, with a comms loss 8-10 s."""
    folder = tmp_path_factory.mktemp("rec")
    text = (
        "name: rec\ntarget: sil\nduration_s: 20\ndt_s: 0.05\nlog_interval_s: 0.1\n"
        "environment:\n  wind: {speed_kn: 20, from_deg: 90}\n  current: {speed_kn: 1.5, "
        "from_deg: 90}\n  waves: {hs_m: 6.2, tp_s: 10.4, from_deg: 90, slow_drift: false}\n"
        "  seed: 1\nsetpoint: {north_m: 3.0, east_m: -2.0, heading_deg: 350}\n"
        "timeline:\n  - {at_s: 8, event: comms_loss, duration_s: 2}\n"
        "  - {at_s: 12, event: setpoint, north_m: 5.0}\n"
    )
    (folder / "case.yaml").write_text(text)
    sc = load_scenario(folder / "case.yaml")
    vessel = load_vessel(sc.vessel, seed=sc.environment.seed)
    vessel.set_environment(sc.environment)
    bench = Bench(vessel, {})
    every = round(sc.log_interval_s / sc.dt_s)
    rec = Recorder(folder, vessel, TAGS, bench, every)
    snap = Snapshot(bench, every)
    run(
        vessel,
        SilLink(),
        TAGS,
        sc.duration_s,
        sc.dt_s,
        sc.setpoint,
        [rec, snap],
        manipulators=[Timeline(sc.timeline, rec.event)],
        bench=bench,
    )
    rec.close()
    return folder, rec, snap, sc


def test_header_is_the_recorders_columns(recorded):
    folder, rec, _, _ = recorded
    header, _ = _read_csv(folder / "log.csv")
    assert header == rec.columns
    assert len(set(header)) == len(header)
    assert header[0] == "t_s"


def test_one_row_per_log_interval(recorded):
    folder, rec, _, sc = recorded
    _, rows = _read_csv(folder / "log.csv")
    n = round(sc.duration_s / sc.log_interval_s)
    assert len(rows) == n == rec.rows_written
    t = _floats(rows)[:, 0]
    np.testing.assert_allclose(t, sc.log_interval_s * np.arange(1, n + 1), rtol=1e-6)


def test_values_are_the_vessels_state_at_that_step(recorded):
    """Every column equals the hand-taken snapshot to six significant digits."""
    folder, _, snap, sc = recorded
    header, rows = _read_csv(folder / "log.csv")
    data = _floats(rows)
    assert len(snap.rows) == len(rows)
    elsewhere = {"step", "timing.lateness_ms", "timing.compute_ms", "timing.rtt_ms", "link.up",
                 "link.invalid_outputs", "link.alive", "link.missed"}  # fmt: skip
    assert (data[:, header.index("link.invalid_outputs")] == 0).all()  # a sound regulator
    # in process the PLC always answers; steps are counted from 1, one row every `every`
    assert (data[:, header.index("link.alive")] == 1).all()
    assert (data[:, header.index("link.missed")] == 0).all()
    every = round(sc.log_interval_s / sc.dt_s)
    steps = data[:, header.index("step")]
    np.testing.assert_array_equal(steps, every * np.arange(1, len(rows) + 1))
    np.testing.assert_allclose(data[:, 0], steps * sc.dt_s, rtol=1e-9)
    for name in header:
        if name in elsewhere:
            continue
        expected = np.array([r[name] for r in snap.rows], dtype=float)
        got = data[:, header.index(name)]
        np.testing.assert_allclose(got, expected, rtol=6e-6, atol=1e-300, err_msg=name)
    # a few by their meaning, not by the snapshot's names only
    north = data[:, header.index("vessel.north_m")]
    assert np.ptp(north) > 0.1, "the vessel should move for the comparison to mean anything"
    thrust = data[:, header.index("thr.az_ps.thrust_kn")]
    assert np.nanmax(thrust) > 50.0  # kN, not N or MN
    rpm = data[:, header.index("thr.bt1.rpm")]
    assert rpm[-1] == pytest.approx(225.0, rel=1e-3)  # the tunnels' constant speed, in rpm


def test_link_up_and_setpoint_follow_the_timeline(recorded):
    """A row describes the step that ends at its t_s. The 2 s comms loss from 8 s cuts the
    steps starting in [8, 10) s, so link.up is 0 in the 20 rows 8.1 ... 10.0 s, exactly the
    rows whose step ran with the thruster commands lost."""
    folder, _, snap, sc = recorded
    header, rows = _read_csv(folder / "log.csv")
    data = _floats(rows)
    t = data[:, 0]
    up = data[:, header.index("link.up")]
    lost = np.array([r["lost"] for r in snap.rows])
    start = t - sc.dt_s
    down = (start >= 8.0 - 1e-9) & (start < 10.0 - 1e-9)
    np.testing.assert_array_equal(lost, down)  # the loop itself, for reference
    assert int((up == 0.0).sum()) == round(2.0 / sc.log_interval_s), t[up == 0.0]
    np.testing.assert_array_equal(up, np.where(down, 0.0, 1.0))
    sp = data[:, header.index("sp.north_m")]
    np.testing.assert_array_equal(sp, np.where(start >= 12.0 - 1e-9, 5.0, 3.0))


def test_nan_is_an_empty_field(recorded):
    """In process there is no round trip: timing.rtt_ms is an empty field, never 'nan'."""
    folder, _, _, _ = recorded
    header, rows = _read_csv(folder / "log.csv")
    k = header.index("timing.rtt_ms")
    assert all(r[k] == "" for r in rows)
    assert "nan" not in (folder / "log.csv").read_text().lower()
    lateness = [float(r[header.index("timing.lateness_ms")]) for r in rows]
    assert all(x >= 0.0 for x in lateness)


def test_events_csv(recorded):
    folder, _, _, _ = recorded
    header, rows = _read_csv(folder / "events.csv")
    assert header == ["t_s", "event", "detail"]
    got = [(float(t), kind, detail) for t, kind, detail in rows]
    assert got == [
        (pytest.approx(8.0), "comms_loss", "2"),
        (pytest.approx(10.0), "comms_restored", ""),
        (pytest.approx(12.0), "setpoint", "5"),
    ]


def test_flush_s_zero_writes_each_row_at_once(tmp_path):
    """With flush_s 0 each row is handed to the writer process at once and reaches the file
    (waited for, however loaded the machine), never more rows than were observed."""
    vessel = load_vessel("psv", seed=0)
    bench = Bench(vessel, {"mode": 1.0, "north_m": 0.0, "east_m": 0.0, "heading_deg": 0.0})
    rec = Recorder(tmp_path, vessel, TAGS, bench, every_steps=3, flush_s=0.0)
    for k in range(1, 13):
        vessel.step(0.05)
        rec(vessel.t, vessel, LAYOUT.input_frame(), LAYOUT.output_frame())
        deadline = time.monotonic() + 60.0  # a timeout, not a speed
        while len(_read_csv(tmp_path / "log.csv")[1]) < k // 3 and time.monotonic() < deadline:
            time.sleep(0.005)
        assert len(_read_csv(tmp_path / "log.csv")[1]) == k // 3
    rec.close()


# ------------------------------------------------------------------ SIGKILL


def _rows_and_last_t(path: Path) -> tuple[int, float | None]:
    if not path.exists():
        return 0, None
    _, rows = _read_csv(path) if path.stat().st_size else ([], [])
    if not rows:
        return 0, None
    return len(rows), float(rows[-1][0])


@pytest.mark.slow
def test_sigkill_keeps_the_log_and_report_grades_it_incomplete(tmp_path):
    out = tmp_path / "killed"
    log = out / "log.csv"
    proc = subprocess.Popen(
        [sys.executable, "-m", "hil_bench.cli", "run", "scenarios/dp2/posref1_jump.yaml",
         "--target", "softplc", "--speed", "50", "--out", str(out)],
        cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120.0
        while _rows_and_last_t(log)[0] <= 200:
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "the run did not log 200 rows in 120 s"
            time.sleep(0.05)
        rows_before, _ = _rows_and_last_t(log)
        time.sleep(1.5)
        rows_seen, last_t_seen = _rows_and_last_t(log)
        assert proc.poll() is None, "the run ended before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)
        proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL
    header, rows = _read_csv(log)
    data = _floats(rows)
    t = data[:, 0]
    meta = json.loads((out / "run.json").read_text())
    step = meta["log_interval_s"]
    # every row up to the last one seen before the sleep is there, contiguous from the first
    assert len(rows) >= rows_seen > 200
    assert t[-1] >= last_t_seen
    np.testing.assert_allclose(t, t[0] + step * np.arange(len(t)), rtol=1e-6, atol=1e-9)
    assert t[0] == pytest.approx(step)
    assert all(len(r) == len(header) for r in rows)
    # the run went on through the sleep and its rows reached the file (flushed while running)
    assert rows_seen > rows_before
    assert not (out / "summary.json").exists()
    events = (out / "events.csv").read_text()
    assert "run_start" in events and "run_end" not in events

    rep = hil_bench("report", str(out))
    assert rep.returncode == 3, rep.stdout + rep.stderr  # INCOMPLETE
    assert "Traceback" not in rep.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False
    assert summary["verdict"] == "INCOMPLETE"
    assert summary["passed"] is False
    assert summary["simulated_s"] == pytest.approx(t[-1], abs=1e-6)
    html = (out / "report.html").read_text(encoding="utf-8")
    images = re.findall(r'<img[^>]*src="data:image/png;base64,([^"]+)"', html)
    assert images, "the report has no figures"
    for b64 in images:
        assert base64.b64decode(b64, validate=True).startswith(PNG_MAGIC)


# ------------------------------------------------------------------ writer process
def test_writer_process_writes_whole_rows_of_a_block_cut_short(tmp_path):
    """The writer turns blocks into rows (NaN as an empty field); when its input ends in the
    middle of a block, as when the run is killed, it keeps the whole rows it got."""
    from hil_bench.csv_writer import COUNT

    path = tmp_path / "log.csv"
    path.write_text("a,b,c\n")
    first = np.array([[1.0, math.nan, 2.5], [1e-7, -3.0, 123456789.0]])
    second = np.array([[7.0, 8.0, 9.0], [10.0, 11.0, 12.0]])
    payload = COUNT.pack(2) + first.tobytes() + COUNT.pack(2) + second.tobytes()[:40]
    proc = subprocess.run([sys.executable, "-m", "hil_bench.csv_writer", str(path), "3"],
                          input=payload, capture_output=True, timeout=60)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert path.read_text() == "a,b,c\n1,,2.5\n1e-07,-3,1.23457e+08\n7,8,9\n"


def test_the_row_kernel_is_compiled_before_the_first_row_with_the_types_of_a_step(
    tmp_path, monkeypatch
):
    """On a fresh install the row kernel's first compile takes seconds: made at a paced run's
    first row, it lost real time (a cold CI's Quick start was 5.5 s behind at t = 1 s). The
    recorder compiles it when made, with the types a step passes, so the run compiles no
    other signature of it."""
    import dataclasses

    from hil_bench.log_row import fill_row
    from hil_bench.session import run_scenario

    paper = load_scenario(Path(__file__).resolve().parents[2] / "scenarios" / "paper_beam_sea.yaml")
    made: list[int] = []
    warm = Recorder._warm

    def counted(self, layout):
        warm(self, layout)
        made.append(len(fill_row.signatures))

    monkeypatch.setattr(Recorder, "_warm", counted)
    run_scenario(dataclasses.replace(paper, target="sil", duration_s=2.0), tmp_path / "r",
                 report=False)  # fmt: skip
    assert made and made[0] >= 1
    assert len(fill_row.signatures) == made[0]  # the rows added no signature
