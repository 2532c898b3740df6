"""The grader's criteria objects, its streaming percentiles, ``realtime_held`` (by hand and on
a deliberately starved wall-clock run) and the suite's recursive search."""

from __future__ import annotations

import json
import time
import tracemalloc
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yaml
from clirun import hil_bench
from rich.console import Console

from dpkit.yamlfile import Section
from hil_bench.clock import WallClock
from hil_bench.criteria import (
    Criteria,
    Defaults,
    PositionMax,
    PositionP95,
    RealtimeHeld,
    read_criteria,
)
from hil_bench.grading import Grader
from hil_bench.links import SilLink
from hil_bench.live import LiveView
from hil_bench.quantiles import QuantileSketch
from hil_bench.recorder import Recorder, log_columns
from hil_bench.runlog import iter_log
from hil_bench.runner import Bench, run
from hil_bench.suite import scenario_files
from plc.softplc.task import TaskConfig
from plc.tags import load_tags
from vessel_model import load_vessel

PARAMS = Path(__file__).resolve().parents[2] / "plc" / "params.yaml"

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
COLUMNS = ["t_s", "error.position_m", "error.heading_deg", "timing.lateness_ms"]


# ------------------------------------------------------------------ the sketch
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_sketch_percentiles_are_within_the_stated_bound_of_numpys(seed):
    """Against the exact order statistic (NumPy, method="lower") on the same data, fed in
    uneven blocks: every percentile within the relative bound α; the extremes and the mean
    exact; the counts' size independent of the number of values."""
    rng = np.random.default_rng(seed)
    x = np.concatenate([rng.lognormal(0.0, 2.0, 40_000), rng.exponential(3.0, 9_000), [0.0] * 50])
    sketch = QuantileSketch(rel_error=0.01)
    size = sketch.counts.size
    for part in np.array_split(x, [7, 1000, 1001, 30_000]):
        sketch.add(part)
    assert sketch.counts.size == size and sketch.n == len(x)
    for q in (0.0, 0.05, 1.0, 25.0, 50.0, 90.0, 95.0, 99.0, 99.9, 100.0):
        exact = float(np.percentile(x, q, method="lower"))
        assert abs(sketch.percentile(q) - exact) <= 0.01 * exact + 1e-12, q
    assert sketch.mean() == pytest.approx(x.mean(), rel=1e-12)
    assert (sketch.low, sketch.high) == (x.min(), x.max())


def test_sketch_leaves_out_nan_and_has_no_percentile_when_empty():
    sketch = QuantileSketch()
    assert np.isnan(sketch.percentile(50.0))
    sketch.add(np.array([np.nan, 2.0, np.inf, 4.0]))
    assert sketch.n == 2
    assert abs(sketch.percentile(100.0) - 4.0) <= 0.005 * 4.0


def test_p95_criterion_is_numpys_within_the_sketch_bound():
    """The grader's position_p95_m row against NumPy's 95th percentile of the same errors
    after settling."""
    rng = np.random.default_rng(7)
    t = np.arange(1, 20_001) * 0.1
    err = np.abs(rng.normal(2.0, 1.5, len(t)))
    block = np.column_stack([t, err, np.zeros_like(t), np.zeros_like(t)])
    criteria = Criteria(100.0, "pass", (PositionMax(30.0), PositionP95(30.0)))
    grader = Grader(COLUMNS, criteria, {"thrusters": [], "generators": []}, {})
    for part in np.array_split(block, 13):
        grader.feed(part)
    rows = {r["name"]: r for r in grader.result()[1]}
    exact = np.percentile(err[t >= 100.0], 95, method="lower")
    assert abs(rows["position_p95_m"]["value"] - exact) <= 0.005 * exact
    assert rows["position_max_m"]["value"] == err[t >= 100.0].max()


def test_grader_memory_does_not_grow_with_the_run():
    """Six simulated hours of rows at 0.1 s (216 000) after the first tenth: the grader holds
    no more memory than it did then (its sketches are fixed; it keeps no series)."""
    criteria = read_criteria(
        Section({}, "test.yaml", "criteria"),
        Defaults(21_600.0, 82.8, {"watchdog": "GVL_IO.xAlmWatchdog"}, TaskConfig()),
    )
    columns = [*COLUMNS, "timing.compute_ms", "timing.rtt_ms", "link.alive", "link.missed"]
    grader = Grader(columns, criteria, {"thrusters": [], "generators": []}, {}, speed=10.0)
    rng = np.random.default_rng(3)

    def feed(first_row: int, rows: int) -> None:
        for k in range(first_row, first_row + rows, 1024):
            t = 0.1 * np.arange(k + 1, k + 1025)
            block = np.column_stack([t, *rng.random((len(columns) - 1, len(t)))])
            block[:, columns.index("link.alive")] = 1.0
            grader.feed(block)

    feed(0, 21_504)  # the first tenth
    tracemalloc.start()
    before = tracemalloc.get_traced_memory()[0]
    feed(21_504, 194_560)
    after = tracemalloc.get_traced_memory()[0]
    tracemalloc.stop()
    assert grader.rows == 216_064
    assert after - before < 4096  # bytes: nothing kept per row


# ------------------------------------------------------------------ realtime_held by hand
def _grade_lateness(lateness_ms: list[float], speed: float | None) -> tuple[str, dict]:
    """A realtime_held of 150 ms lag and 50 ms late steps (PLC time), at most 10 % late,
    fed one log row per lateness value (wall ms)."""
    t = 0.1 * np.arange(1, len(lateness_ms) + 1)
    block = np.column_stack([t, np.ones_like(t), np.zeros_like(t), lateness_ms])
    held = RealtimeHeld(lag_max_ms=150.0, late_ms=50.0, late_fraction=0.1)
    grader = Grader(COLUMNS, Criteria(0.0, "pass", (PositionMax(5.0), held)),
                    {"thrusters": [], "generators": []}, {}, speed=speed)  # fmt: skip
    grader.feed(block)
    verdict, rows = grader.result()
    return verdict, {r["name"]: r for r in rows}


def test_realtime_lag_beyond_the_watchdog_bound_fails():
    # at 10x: 150 ms of PLC time is 15 ms of wall clock; 16 ms once is beyond it
    verdict, rows = _grade_lateness([0.0] * 19 + [16.0], speed=10.0)
    assert verdict == "FAIL"
    assert rows["realtime_held"]["passed"] is False
    assert rows["realtime_held"]["limit"] == pytest.approx(0.015)
    assert rows["realtime_held"]["value"] == pytest.approx(0.016)
    assert rows["realtime_held"]["at_s"] == pytest.approx(2.0)
    assert rows["realtime_held late_fraction"]["passed"] is True  # 1 of 20 late: 5 % <= 10 %
    assert rows["realtime_held late_fraction"]["value"] == pytest.approx(0.05)


def test_realtime_late_steps_too_often_fail_within_the_lag_bound():
    # 5 ms of wall clock is one 50 ms cycle at 10x; 3 of 20 intervals beyond it: 15 % > 10 %
    verdict, rows = _grade_lateness([0.0] * 17 + [6.0, 6.0, 14.0], speed=10.0)
    assert verdict == "FAIL"
    assert rows["realtime_held"]["passed"] is True  # 14 ms <= 15 ms
    assert rows["realtime_held late_fraction"]["passed"] is False
    assert rows["realtime_held late_fraction"]["value"] == pytest.approx(3 / 20)
    assert rows["realtime_held late_fraction"]["at_s"] == pytest.approx(1.8)
    # exactly one cycle late is not later than one cycle: 2 of 20, 10 %, within
    verdict, rows = _grade_lateness([0.0] * 17 + [5.0, 6.0, 14.0], speed=10.0)
    assert rows["realtime_held late_fraction"]["value"] == pytest.approx(2 / 20)
    assert verdict == "PASS"


def test_realtime_within_both_bounds_passes():
    verdict, rows = _grade_lateness([0.0] * 18 + [14.9, 6.0], speed=10.0)
    assert verdict == "PASS"
    assert rows["realtime_held"]["passed"] and rows["realtime_held late_fraction"]["passed"]


def test_fast_time_is_not_graded_on_real_time():
    """A fast-time run with a huge lateness column: the rows say not graded, are neither
    pass nor fail, and the verdict is the other criteria's."""
    verdict, rows = _grade_lateness([1e6] * 20, speed=None)
    assert verdict == "PASS"
    for name in ("realtime_held", "realtime_held late_fraction"):
        assert rows[name]["passed"] is None
        assert rows[name]["note"].startswith("not graded")


def test_realtime_defaults_come_from_the_plc_task_and_its_watchdog():
    def read(section: dict, plc: TaskConfig) -> RealtimeHeld:
        d = Defaults(600.0, 80.0, {"watchdog": "GVL_IO.xAlmWatchdog"}, plc)
        return read_criteria(Section(section, "test.yaml", "criteria"), d).get("realtime_held")

    # the lag bound is the PLC's bench-heartbeat watchdog (params.yaml: 2 s), the late-step
    # bound one task cycle, both in PLC time
    watchdog_s = yaml.safe_load(PARAMS.read_text())["supervision"]["bench_watchdog_s"]
    assert read({}, TaskConfig(cycle_ms=50)) == RealtimeHeld(1e3 * watchdog_s, 50.0, 0.01)
    held = read({}, TaskConfig(cycle_ms=20, watchdog_ms=30.0, watchdog_sensitivity=2))
    assert held == RealtimeHeld(1e3 * watchdog_s, 20.0, 0.01)
    assert held.lag_max_s(speed=4.0) == pytest.approx(watchdog_s / 4.0)
    assert read({"realtime_held": {"late_fraction": 0.05}}, TaskConfig()).late_fraction == 0.05
    assert read({"realtime_held": False}, TaskConfig()) is None


def test_criteria_round_trip_through_run_json():
    d = Defaults(600.0, 82.8, {"watchdog": "GVL_IO.xAlmWatchdog", "posref1": "GVL_IO.x"},
                 TaskConfig())  # fmt: skip
    section = {"settle_s": 100, "expected_alarms": ["PosRef1"], "valid_commands": False}
    criteria = read_criteria(Section(section, "test.yaml", "criteria"), d)
    data = json.loads(json.dumps(criteria.to_dict()))
    assert data["valid_commands"] is False and data["expected_alarms"] == ["posref1"]
    assert Criteria.from_dict(data) == criteria


# ------------------------------------------------------------------ a starved run
class SlowObserver:
    """Takes ``sleep_s`` of wall clock every step: a bench that cannot keep its schedule."""

    def __init__(self, sleep_s: float) -> None:
        self.sleep_s = sleep_s

    def __call__(self, t_s, vessel, inputs, outputs) -> None:
        time.sleep(self.sleep_s)


@pytest.mark.wallclock
def test_starved_wall_clock_run_fails_realtime_held(tmp_path):
    """At 20x a 0.05 s step has 2.5 ms of wall clock; an observer sleeping 5 ms each step puts
    the bench ever further behind. realtime_held fails (the verdict with it), the live view
    says at once that the bench is behind schedule, and the run graded again from its folder
    gives the same verdicts."""
    speed, dt_s = 20.0, 0.05
    tags = load_tags()
    vessel = load_vessel("psv", seed=1)
    bench = Bench(vessel, {})
    held = RealtimeHeld(150.0, 50.0, 0.01)  # a 50 ms task: 7.5 ms of wall clock at 20x
    criteria = Criteria(0.0, "pass", (held,))
    vessel_meta = {"thrusters": [], "generators": []}
    columns = log_columns(vessel, tags)
    grader = Grader(columns, criteria, vessel_meta, {}, speed=speed)
    recorder = Recorder(tmp_path, vessel, tags, bench, every_steps=2, grader=grader)
    console = Console(record=True, force_terminal=False, width=400)
    view = LiveView(console, 3.0, bench, lag_max_s=held.lag_max_s(speed))
    with view:
        stats = run(vessel, SilLink(), tags, 3.0, dt_s, (0.0, 0.0, 0.0),
                    [recorder, view, SlowObserver(0.005)], clock=WallClock(speed),
                    bench=bench)  # fmt: skip
    recorder.close()
    assert stats.steps == 60
    verdict, rows = grader.result()
    by_name = {r["name"]: r for r in rows}
    assert verdict == "FAIL"
    assert by_name["realtime_held"]["passed"] is False
    assert by_name["realtime_held late_fraction"]["passed"] is False
    assert "behind schedule by" in console.export_text()

    names, blocks = iter_log(tmp_path)
    again = Grader(names, criteria, vessel_meta, {}, speed=speed)
    for block in blocks:
        again.feed(block)
    verdict_again, rows_again = again.result()  # the log keeps six digits
    assert verdict_again == verdict
    assert [(r["name"], r["passed"]) for r in rows_again] == [
        (r["name"], r["passed"]) for r in rows
    ]


# ------------------------------------------------------------------ suite
def _case(path, name: str, target: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(
        f"extends: {(SCENARIOS / 'calm_box.yaml').resolve()}\nname: {name}\ntarget: {target}\n"
        "duration_s: 60\ncriteria: {settle_s: 30}\ntimeline: []\n",
        encoding="utf-8",
    )


def test_suite_folder_is_searched_recursively():
    files = scenario_files(str(SCENARIOS))
    assert {p.relative_to(SCENARIOS).as_posix() for p in files} >= {
        "paper_beam_sea.yaml",
        "dp2/posref1_jump.yaml",
        "dp2/worst_thruster.yaml",
    }
    assert files == sorted(files)


@pytest.mark.slow
def test_suite_runs_nested_cases_and_target_overrides_theirs(tmp_path):
    """A case in a subfolder runs too; --target sil overrides the unreachable PLC it names."""
    folder = tmp_path / "cases"
    _case(folder / "a_top.yaml", "a_top", "sil")
    _case(folder / "deeper" / "more" / "b_nested.yaml", "b_nested", "modbus://127.0.0.1:9")
    junit = tmp_path / "junit.xml"
    res = hil_bench("suite", str(folder), "--target", "sil", "--out", str(tmp_path / "runs"),
                    "--junit", str(junit))  # fmt: skip
    assert res.returncode == 0, res.stdout + res.stderr
    cases = ET.parse(junit).getroot().findall(".//testcase")
    assert sorted(c.get("name") for c in cases) == ["a_top [sil]", "b_nested [sil]"]
