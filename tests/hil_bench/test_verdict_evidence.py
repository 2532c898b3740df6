"""Verdicts that see every fault (issue 20): a watchdog trip that only the events saw, a log
cut short, NaN cells where a criterion needs a number, a diverged simulation, and what
``hil-bench report`` and ``compare`` say (and exit with) on damaged run folders."""

from __future__ import annotations

import csv
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from clirun import hil_bench

from hil_bench.criteria import Criteria, ExpectedAlarms, NoWatchdogTrip
from hil_bench.grading import Grader
from hil_bench.links import SilLink
from hil_bench.plc_state import PlcStateEvents
from hil_bench.runlog import read_events
from hil_bench.runner import SimulationDivergedError, run
from hil_bench.scenario import load_scenario
from hil_bench.session import run_scenario
from plc.frames import FrameLayout
from plc.tags import load_tags
from vessel_model import load_vessel

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "scenarios" / "paper_beam_sea.yaml"
DURATION_S, LOG_INTERVAL_S, SETTLE_S = 60.0, 0.1, 30.0
ROWS = round(DURATION_S / LOG_INTERVAL_S)
"""A 60 s run logged every 0.1 s: 600 rows, at 0.1, 0.2, ..., 60 s."""
WATCHDOG = "GVL_IO.xAlmWatchdog"
STATE_PREFIXES = ("vessel.", "error.", "thr.", "power.")


def _case(folder: Path, name: str, limits: str = "") -> Path:
    """The paper's weather in SIL for 60 s from rest (position not held by 30 s: the default
    limits fail), or with ``limits`` of the criteria section."""
    path = folder / f"{name}.yaml"
    path.write_text(
        f"extends: {PAPER}\nname: {name}\ntarget: sil\nduration_s: {DURATION_S}\n"
        f"log_interval_s: {LOG_INTERVAL_S}\ncriteria: {{settle_s: {SETTLE_S}{limits}}}\n",
        encoding="utf-8",
    )
    return path


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    """Two recorded SIL runs: ``pass`` (limits of 1 km) and ``fail`` (the default limits)."""
    root = tmp_path_factory.mktemp("runs")
    wide = ", position_max_m: 1000, position_p95_m: 1000, heading_max_deg: 180"
    out = {}
    for name, limits in (("pass", wide), ("fail", "")):
        result = run_scenario(load_scenario(_case(root, name, limits)), root / name, report=False)
        assert result.verdict == name.upper(), result.summary["criteria"]
        out[name] = result.folder
    return out


def _copy(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    (dst / "summary.json").unlink()
    return dst


def _summary(folder: Path) -> dict:
    return json.loads((folder / "summary.json").read_text(encoding="utf-8"))


def _rows(summary: dict) -> dict[str, dict]:
    return {r["name"]: r for r in summary["criteria"]}


def _read_log(folder: Path) -> tuple[list[str], np.ndarray]:
    with (folder / "log.csv").open(encoding="utf-8") as f:
        names = f.readline().rstrip("\n").split(",")
    data = np.genfromtxt(folder / "log.csv", delimiter=",", skip_header=1)
    return names, data


def _write_log(folder: Path, names: list[str], data: np.ndarray) -> None:
    body = "\n".join(",".join(f"{x:.10g}" for x in r) for r in data)
    (folder / "log.csv").write_text(",".join(names) + "\n" + body + "\n", encoding="utf-8")


def _insert_events(folder: Path, extra: list[tuple[float, str, str]]) -> None:
    """``extra`` into ``events.csv``, in time order, before ``run_end``."""
    events = read_events(folder) + extra
    events.sort(key=lambda e: (e[1] == "run_end", e[0]))
    with (folder / "events.csv").open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["t_s", "event", "detail"])
        w.writerows((f"{t:.6g}", k, d) for t, k, d in events)


def _one_error_line(res) -> str:
    assert res.returncode == 2, res.stdout + res.stderr
    assert "Traceback" not in res.stderr, res.stderr
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, res.stderr
    return lines[0]


# ------------------------------------------------------------ 1. watchdog trips in events
@pytest.mark.slow
def test_a_watchdog_trip_between_two_log_rows_fails_the_live_grade(tmp_path):
    """SIL-ST, rows every 10 s, no exchange 21 s to 23.5 s: the PLC's 2 s bench watchdog
    trips at about 23 s and clears at the restore, between the rows at 20 s and 30 s. The
    grader that saw the run's events counts one trip, at the alarm's rise."""
    case = tmp_path / "blip.yaml"
    case.write_text(
        f"extends: {PAPER}\nname: blip\ntarget: softplc\nduration_s: 40\nlog_interval_s: 10\n"
        "plc: {backend: python}\ntimeline:\n  - {at_s: 21, event: comms_loss, duration_s: 2.5}\n"
        "criteria: {settle_s: 20, position_max_m: 1000, position_p95_m: 1000, "
        "heading_max_deg: 180}\n",
        encoding="utf-8",
    )
    result = run_scenario(load_scenario(case), tmp_path / "run", report=False)
    names, data = _read_log(result.folder)
    assert not (data[:, names.index(f"plc.{WATCHDOG}")] > 0.5).any()  # no row saw it
    trip = _rows(result.summary)["no_watchdog_trip"]
    assert trip["passed"] is False and trip["value"] == 1
    # the inputs stand from 21 s; 2 s later (and within a PLC cycle and a step) it trips
    assert 23.0 <= trip["at_s"] <= 23.0 + 0.05 + 0.05
    kinds = [(k, d) for _, k, d in read_events(result.folder)]
    assert ("alarm_raised", "watchdog") in kinds and ("alarm_cleared", "watchdog") in kinds
    assert result.verdict == "FAIL"
    # graded again from the folder alone, the same row
    res = hil_bench("report", str(result.folder))
    assert res.returncode == 1, res.stdout + res.stderr
    assert _rows(_summary(result.folder))["no_watchdog_trip"] == trip


@pytest.mark.slow
def test_report_counts_a_watchdog_trip_only_the_events_saw(runs, tmp_path):
    """The issue's run folder: ``plc_mode safe`` at 7.3 s and ``auto`` at 7.4 s in the events
    (SAFE is the regulator's mode of a lost bench heartbeat), no row showing the alarm: one
    trip, at 7.3 s, and a FAIL (status 1)."""
    folder = _copy(runs["pass"], tmp_path / "run")
    _insert_events(folder, [(7.3, "plc_mode", "safe"), (7.4, "plc_mode", "auto")])
    res = hil_bench("report", str(folder))
    assert res.returncode == 1, res.stdout + res.stderr
    summary = _summary(folder)
    trip = _rows(summary)["no_watchdog_trip"]
    assert (trip["value"], trip["at_s"], trip["passed"]) == (1, 7.3, False)
    assert summary["verdict"] == "FAIL"


def _watchdog_grader(criteria: tuple, faults_from_s: float = 0.0) -> Grader:
    columns = ["t_s", f"plc.{WATCHDOG}", "plc.GVL_IO.xAlmPosRef1"]
    return Grader(columns, Criteria(0.0, "pass", criteria), {"thrusters": [], "generators": []},
                  {"watchdog": WATCHDOG, "posref1": "GVL_IO.xAlmPosRef1"},
                  faults_from_s)  # fmt: skip


def test_a_trip_both_rows_and_events_saw_counts_once():
    """Rows at 1, 2, ..., 10 s; the watchdog alarm high in the rows at 4 and 5 s (one row
    rise), its events a rise at 3.5 s (the same trip: the row at 4 s is the first after it)
    and a second trip at 7.2 s cleared at 7.4 s, which no row saw. By hand: the one row in
    breach plus the one trip only the events saw, 2, the first at 3.5 s."""
    grader = _watchdog_grader((NoWatchdogTrip(),))
    for t, kind in ((3.5, "alarm_raised"), (5.5, "alarm_cleared"), (7.2, "alarm_raised"),
                    (7.4, "alarm_cleared")):  # fmt: skip
        grader.event(t, kind, "watchdog")
    t = np.arange(1.0, 11.0)
    alarm = ((t >= 4) & (t <= 5)).astype(float)
    grader.feed(np.column_stack([t[:5], alarm[:5], 0 * t[:5]]))
    grader.feed(np.column_stack([t[5:], alarm[5:], 0 * t[5:]]))
    _, (row,) = grader.result()
    assert (row["value"], row["at_s"], row["passed"]) == (2, 3.5, False)


def test_an_alarm_standing_or_safe_at_the_first_step_is_no_trip():
    """A PLC in SAFE with its alarm up before the bench connected (the first step's events)
    and back to auto at 0.2 s: no trip."""
    grader = _watchdog_grader((NoWatchdogTrip(),))
    grader.event(0.05, "alarm_standing", "watchdog")
    grader.event(0.05, "plc_mode", "safe")
    grader.event(0.2, "alarm_cleared", "watchdog")
    grader.event(0.2, "plc_mode", "auto")
    t = np.arange(1.0, 4.0)
    grader.feed(np.column_stack([t, 0 * t, 0 * t]))
    _, (row,) = grader.result()
    assert (row["value"], row["passed"]) == (0, True)


def test_an_expected_alarm_raised_between_rows_counts():
    """posref1 expected after the fault at 2 s; no row shows it, its events rise at 2.3 s
    (and one at 1.0 s, before the fault, which counts for nothing)."""
    grader = _watchdog_grader((ExpectedAlarms(("posref1",)),), faults_from_s=2.0)
    for t, kind in ((1.0, "alarm_raised"), (1.1, "alarm_cleared"), (2.3, "alarm_raised"),
                    (2.4, "alarm_cleared")):  # fmt: skip
        grader.event(t, kind, "posref1")
    t = np.arange(1.0, 6.0)
    grader.feed(np.column_stack([t, 0 * t, 0 * t]))
    verdict, (row,) = grader.result()
    assert (verdict, row["value"], row["at_s"], row["passed"]) == ("PASS", 1, 2.3, True)


def test_watched_alarms_log_their_rises_and_clears():
    """The alarms a criterion watches are events at every change after the first step; the
    others are not."""
    events: list[tuple[float, str, str]] = []
    watch = PlcStateEvents(load_tags(), lambda t, k, d: events.append((t, k, d)), ("watchdog",))
    sat = "GVL_IO.xAlmSaturation"
    frames = [{WATCHDOG: 1.0}, {WATCHDOG: 0.0, sat: 1.0}, {WATCHDOG: 1.0}, {WATCHDOG: 1.0},
              {WATCHDOG: 0.0}]  # fmt: skip
    for k, out in enumerate(frames):
        watch(0.5 * (k + 1), None, None, FrameLayout(load_tags()).output_frame(out))
    assert events == [
        (0.5, "alarm_standing", "watchdog"), (1.0, "alarm_cleared", "watchdog"),
        (1.5, "alarm_raised", "watchdog"), (2.5, "alarm_cleared", "watchdog"),
    ]  # fmt: skip


# ------------------------------------------------------------ 2. a log cut short
def test_a_log_cut_at_half_its_bytes_is_incomplete(runs, tmp_path):
    """events.csv still says run_end at 60 s, but the log holds about half of its 600 rows:
    INCOMPLETE, the gap named in the summary and on screen, status 3."""
    folder = _copy(runs["pass"], tmp_path / "run")
    log = folder / "log.csv"
    data = log.read_bytes()
    log.write_bytes(data[: len(data) // 2])
    kept = log.read_bytes().count(b"\n") - 1  # whole rows left, the header not counted
    res = hil_bench("report", str(folder))
    assert res.returncode == 3, res.stdout + res.stderr
    summary = _summary(folder)
    assert summary["complete"] is False and summary["verdict"] == "INCOMPLETE"
    assert summary["passed"] is False
    last = round(kept * LOG_INTERVAL_S, 6)
    assert summary["simulated_s"] == pytest.approx(last)
    gap = summary["incomplete"]
    assert f"{kept} of {ROWS} rows" in gap and "60 s" in gap and f"{last:g} s" in gap, gap
    assert gap in res.stdout.replace("\n", " ") or gap in res.stderr.replace("\n", " ")


def test_a_log_with_a_row_missing_inside_is_incomplete(runs, tmp_path):
    folder = _copy(runs["pass"], tmp_path / "run")
    names, data = _read_log(folder)
    _write_log(folder, names, np.delete(data, 100, axis=0))
    assert hil_bench("report", str(folder)).returncode == 3
    assert f"{ROWS - 1} of {ROWS} rows" in _summary(folder)["incomplete"]


def test_a_whole_log_is_complete(runs, tmp_path):
    folder = _copy(runs["pass"], tmp_path / "run")
    assert hil_bench("report", str(folder)).returncode == 0
    summary = _summary(folder)
    assert summary["complete"] is True and summary["incomplete"] is None


# ------------------------------------------------------------ 3. NaN cells
def test_nan_in_the_breaching_cells_fails(runs, tmp_path):
    """The FAIL run's error.position_m above the limit (Lpp/4) set to NaN: still FAIL, the
    row's note counts the damaged rows (those the test blanked after settling) and the first."""
    folder = _copy(runs["fail"], tmp_path / "run")
    names, data = _read_log(folder)
    k, limit = names.index("error.position_m"), 82.8 / 4
    bad = data[:, k] > limit
    data[bad, k] = np.nan
    _write_log(folder, names, data)
    t = data[:, 0]
    graded = bad & (t >= SETTLE_S - 1e-9)
    assert graded.any()
    res = hil_bench("report", str(folder))
    assert res.returncode == 1, res.stdout + res.stderr
    rows = _rows(_summary(folder))
    for name in ("position_max_m", "position_p95_m"):
        assert rows[name]["passed"] is False, rows[name]
        note = rows[name]["note"]
        assert f"{int(graded.sum())} damaged rows" in note, note
        assert f"first at t = {t[graded][0]:g} s" in note, note


def test_nan_state_after_10_s_fails_every_criterion_that_reads_it(runs, tmp_path):
    folder = _copy(runs["pass"], tmp_path / "run")
    names, data = _read_log(folder)
    cols = [j for j, n in enumerate(names) if n.startswith(STATE_PREFIXES)]
    data[np.ix_(data[:, 0] > 10.0, cols)] = np.nan
    _write_log(folder, names, data)
    assert hil_bench("report", str(folder)).returncode == 1
    rows = _rows(_summary(folder))
    for name in ("position_max_m", "position_p95_m", "heading_max_deg",
                 "thrusters_within_limits"):  # fmt: skip
        assert rows[name]["passed"] is False, rows[name]
    # the thrusters' row counts the rows after 10 s: 10.1 ... 60 s (the power columns)
    assert f"{ROWS - 100} damaged rows" in rows["thrusters_within_limits"]["note"]


def test_nan_in_columns_no_criterion_needs_is_no_damage(runs, tmp_path):
    """A dropped-out sensor and an empty round-trip column are legitimately NaN."""
    folder = _copy(runs["pass"], tmp_path / "run")
    names, data = _read_log(folder)
    for j, n in enumerate(names):
        if n.startswith("sensor.pos2_") or n.startswith("sensor.gyro1_") or n == "timing.rtt_ms":
            data[:, j] = np.nan
    _write_log(folder, names, data)
    assert hil_bench("report", str(folder)).returncode == 0
    assert _summary(folder)["verdict"] == "PASS"


def test_the_runner_stops_a_vessel_whose_state_is_not_finite():
    """A manipulator sets the vessel's state to NaN at 1 s: the run stops at that step
    (t = 1.05 s), saying so, after the observers saw it."""
    vessel = load_vessel("psv")
    seen: list[float] = []

    def blow_up(t_s, bench) -> None:
        if t_s >= 1.0 - 1e-9:
            vessel.set_state([math.nan, 0.0, 0.0])

    with pytest.raises(SimulationDivergedError) as info:
        run(vessel, SilLink(), load_tags(), 10.0, 0.05, (0.0, 0.0, 0.0),
            observers=[lambda t, v, i, o: seen.append(t)], manipulators=[blow_up])  # fmt: skip
    assert info.value.t_s == pytest.approx(1.05)
    assert "diverged" in str(info.value) and "1.05 s" in str(info.value)
    assert seen[-1] == pytest.approx(1.05)


# ------------------------------------------------------------ 4. report and compare
def _set_expect(folder: Path, expect: str) -> None:
    meta = json.loads((folder / "run.json").read_text(encoding="utf-8"))
    meta["criteria"]["expect"] = expect
    (folder / "run.json").write_text(json.dumps(meta), encoding="utf-8")


@pytest.mark.parametrize(
    ("base", "expect", "verdict", "status"),
    [("pass", "pass", "PASS", 0), ("fail", "pass", "FAIL", 1), ("fail", "fail", "XFAIL", 0),
     ("pass", "fail", "XPASS", 1)],
)  # fmt: skip
def test_report_exits_as_run_does(runs, tmp_path, base, expect, verdict, status):
    folder = _copy(runs[base], tmp_path / "run")
    _set_expect(folder, expect)
    res = hil_bench("report", str(folder))
    assert res.returncode == status, res.stdout + res.stderr
    assert f"verdict: {verdict}" in res.stdout


@pytest.mark.parametrize("cut", ["empty", "header"])
def test_report_on_a_log_without_rows_is_one_line(runs, tmp_path, cut):
    folder = _copy(runs["pass"], tmp_path / "run")
    log = folder / "log.csv"
    log.write_bytes(b"" if cut == "empty" else log.read_bytes().split(b"\n")[0] + b"\n")
    line = _one_error_line(hil_bench("report", str(folder)))
    assert str(log) in line and "no rows" in line, line


@pytest.mark.parametrize(
    ("key", "value", "words"),
    [("criteria", None, ["run.json", "criteria", "missing"]),
     ("vessel", None, ["run.json", "vessel", "missing"]),
     ("criteria.position_max_m", "twenty", ["run.json", "criteria.position_max_m", "'twenty'"]),
     ("criteria.settle_s", "30", ["run.json", "criteria.settle_s", "'30'"])],
)  # fmt: skip
def test_report_on_a_bad_run_json_names_the_key(runs, tmp_path, key, value, words):
    folder = _copy(runs["pass"], tmp_path / "run")
    meta = json.loads((folder / "run.json").read_text(encoding="utf-8"))
    *parents, last = key.split(".")
    node = meta
    for p in parents:
        node = node[p]
    if value is None:
        del node[last]
    else:
        node[last] = value
    (folder / "run.json").write_text(json.dumps(meta), encoding="utf-8")
    line = _one_error_line(hil_bench("report", str(folder)))
    for word in words:
        assert word in line, line


def test_compare_takes_criteria_without_expect_as_pass(runs, tmp_path):
    """An older run.json whose criteria have no ``expect``: graded as the default, pass."""
    folders = [_copy(runs[n], tmp_path / n) for n in ("pass", "fail")]
    for folder in folders:
        meta = json.loads((folder / "run.json").read_text(encoding="utf-8"))
        del meta["criteria"]["expect"]
        (folder / "run.json").write_text(json.dumps(meta), encoding="utf-8")
    res = hil_bench("compare", *map(str, folders), "--out", str(tmp_path / "c.html"))
    assert res.returncode == 0, res.stdout + res.stderr
    assert "Traceback" not in res.stderr
    assert _summary(folders[1])["expect"] == "pass"


def test_compare_warns_of_a_summary_beside_an_empty_log(runs, tmp_path):
    a = shutil.copytree(runs["pass"], tmp_path / "a")
    b = shutil.copytree(runs["fail"], tmp_path / "b")
    log = b / "log.csv"
    log.write_bytes(log.read_bytes().split(b"\n")[0] + b"\n")  # summary.json stays
    res = hil_bench("compare", str(a), str(b), "--out", str(tmp_path / "c.html"))
    assert "Traceback" not in res.stderr
    warning = " ".join(res.stderr.split())
    assert "warning:" in warning and str(b / "summary.json") in warning, res.stderr
    assert "log.csv" in warning and "no rows" in warning, res.stderr
