"""Issue 12, case 4: a HIL result does not depend on the state the PLC was left in.

The run starts when the PLC is ready (standby with fresh estimates, then auto); its mode
changes are events; an alarm counts for a fault only when it rises after it; an alarm
high at the first step is an event and a warning. And case 9's last part: a run stopped
before its settle shows position and heading as not graded.

The fresh-against-used test runs one long-lived soft-PLC process twice in a row, as an
engineer at the bench does, and compares the graded metrics of the two runs.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hil_bench.criteria import Criteria, ExpectedAlarms, HeadingMax, PositionMax, PositionP95
from hil_bench.grading import Grader
from hil_bench.local_plc import softplc
from hil_bench.plc_state import PlcStateEvents
from hil_bench.readiness import FRESH_S
from hil_bench.scenario import load_scenario
from hil_bench.session import run_scenario
from plc.frames import FrameLayout
from plc.tags import load_tags

VESSEL = {"thrusters": [], "generators": []}


def _grade(criteria: Criteria, columns: list[str], rows: list[list[float]], **kw) -> list[dict]:
    grader = Grader(columns, criteria, VESSEL, {"posref1": "GVL_IO.xAlmPosRef1"}, **kw)
    data = np.array(rows, dtype=float)
    for block in np.array_split(data, [1, 3]):  # uneven blocks: a rise across a boundary
        grader.feed(block)
    return grader.result()[1]


@pytest.mark.parametrize(
    ("alarm", "raised", "at_s"),
    [
        ([1, 1, 1, 1, 1, 1], 0, None),  # standing from the first row, through the fault
        ([0, 1, 1, 0, 0, 0], 0, None),  # rose before the fault at 3 s, fell
        ([1, 1, 1, 0, 1, 1], 1, 4.0),  # standing, fell after the fault, rose again at 4 s
        ([0, 0, 0, 1, 1, 1], 1, 3.0),  # rose in the fault's own row
        ([0, 0, 1, 1, 1, 1], 0, None),  # rose a row before the fault: not the fault's
    ],
)
def test_an_expected_alarm_counts_only_when_it_rises_after_the_fault(alarm, raised, at_s):
    columns = ["t_s", "plc.GVL_IO.xAlmPosRef1"]
    rows = [[float(t), float(a)] for t, a in enumerate(alarm)]
    out = _grade(Criteria(0.0, "pass", (ExpectedAlarms(("posref1",)),)), columns, rows,
                 faults_from_s=3.0)  # fmt: skip
    assert out == [
        {"name": "alarm posref1", "limit": None, "value": raised, "at_s": at_s,
         "passed": bool(raised)}
    ]  # fmt: skip


def test_a_log_that_ends_before_the_fault_grades_its_alarms_not_at_all():
    """Interrupted before the fault at 3 s, with the alarm standing from an earlier run: the
    alarm is neither raised by the fault nor missed by it (issue 12, case 4)."""
    columns = ["t_s", "plc.GVL_IO.xAlmPosRef1"]
    out = _grade(Criteria(0.0, "pass", (ExpectedAlarms(("posref1",)),)), columns,
                 [[0.0, 1.0], [1.0, 1.0], [2.0, 1.0]], faults_from_s=3.0)  # fmt: skip
    assert [(r["value"], r["passed"]) for r in out] == [(None, None)]
    assert out[0]["note"] == "not graded: the log ends before the first fault at 3 s"


def test_a_log_that_ends_before_the_settle_grades_position_and_heading_not_at_all():
    """Issue 12, case 9: stopped at 40 s of a run graded from 100 s, position and heading
    are not graded (neither pass nor FAIL), with the reason; a log that reaches the settle
    is graded as before."""
    criteria = Criteria(100.0, "pass", (PositionMax(5.0), PositionP95(5.0), HeadingMax(15.0)))
    columns = ["t_s", "error.position_m", "error.heading_deg"]
    short = [[t, 9.0, 20.0] for t in range(0, 41, 10)]
    rows = _grade(criteria, columns, short)
    assert [r["passed"] for r in rows] == [None, None, None]
    assert all(r["value"] is None and "before settle_s = 100 s" in r["note"] for r in rows)
    long = [[t, 9.0 if t >= 100 else 1.0, 1.0] for t in range(0, 121, 10)]
    rows = _grade(criteria, columns, long)
    assert [(r["name"], r["value"], r["passed"]) for r in rows] == [
        ("position_max_m", 9.0, False), ("position_p95_m", pytest.approx(9.0, rel=0.01), False),
        ("heading_max_deg", 1.0, True),
    ]  # fmt: skip


def test_mode_changes_and_alarms_standing_at_the_first_step_are_events():
    tags = load_tags()
    events: list[tuple[float, str, str]] = []
    watch = PlcStateEvents(tags, lambda t, k, d: events.append((t, k, d)))
    mode, wd, sat = "GVL_IO.iModeActive", "GVL_IO.xAlmWatchdog", "GVL_IO.xAlmSaturation"
    frames = [
        {mode: 0.0, wd: 1.0, sat: 0.0},
        {mode: 1.0, wd: 0.0, sat: 1.0},  # a rise after the first step is no standing alarm
        {mode: 1.0, wd: 0.0, sat: 1.0},
        {mode: math.nan, wd: 0.0, sat: 0.0},  # no number: no mode event
        {mode: 2.0, wd: 1.0, sat: 0.0},
        {mode: 7.0, wd: 1.0, sat: 0.0},
    ]
    for k, out in enumerate(frames):
        watch(0.5 * (k + 1), None, None, FrameLayout(tags).output_frame(out))
    assert events == [
        (0.5, "alarm_standing", "watchdog"), (0.5, "plc_mode", "standby"),
        (1.0, "plc_mode", "auto"), (2.5, "plc_mode", "safe"), (3.0, "plc_mode", "mode 7"),
    ]  # fmt: skip


SPEED = 2.0
"""Wall-clock factor of the fresh-and-used runs: a modest one, which a loaded machine keeps."""


def _scenario(folder, url: str):
    """The paper's weather, at rest at t = 0, a position reference jump at 40 s: the
    position error after settling and the alarm the jump must raise are what is graded."""
    path = folder / "fresh_used.yaml"
    path.write_text(
        "name: fresh_used\nvessel: psv\n"
        f"target: '{url}'\nduration_s: 80\ndt_s: 0.05\n"
        f"link: {{speed: {SPEED}, timeout_s: 0.1}}\n"
        "environment:\n  wind: {speed_kn: 20, from_deg: 90}\n"
        "  current: {speed_kn: 1.5, from_deg: 90}\n  seed: 3\n"
        "initial: {state: rest, north_m: 0, east_m: 0, heading_deg: 0}\n"
        "timeline:\n  - {at_s: 40, event: sensor_jump, sensor: pos1, size: {north_m: 10.0}}\n"
        "criteria: {settle_s: 20, expected_alarms: [posref1]}\n",
        encoding="utf-8",
    )
    return load_scenario(path)


@pytest.mark.slow
@pytest.mark.network
@pytest.mark.wallclock
def test_a_fresh_and_a_used_plc_give_the_same_graded_result(tmp_path):
    """One soft-PLC process, two runs of one scenario in a row: the first meets the PLC as
    started (its references rejected for want of inputs), the second as the first left it
    (inputs frozen, watchdog tripped, its moving average full, the posref1 alarm standing).
    Before the wait for readiness the two differed by a factor of ten (54 m against 4.3 m).

    Both must wait for the PLC in standby with its references admitted, then go to auto;
    neither may count the posref1 alarm standing from the first run; and their graded
    values must agree to what HIL timing explains: the outputs reach the bench up to a PLC
    cycle plus a bench step late (the position error moves by centimetres, its peak by
    tens of centimetres on this 80 s run), where a PLC state carried over moves it by metres.
    """
    with softplc("--speed", str(SPEED), modbus=False) as plc:
        url = f"opc.tcp://127.0.0.1:{plc['opcua']}/dp"
        scenario = _scenario(tmp_path, url)
        fresh = run_scenario(scenario, tmp_path / "fresh", report=False).summary
        used = run_scenario(scenario, tmp_path / "used", report=False).summary
    for summary in (fresh, used):
        kinds = [e["event"] for e in summary["events"]]
        assert kinds.index("plc_ready") < kinds.index("plc_mode"), kinds  # ready before t > 0
        ready = next(e["detail"] for e in summary["events"] if e["event"] == "plc_ready")
        assert f"held {FRESH_S:g} s" in ready
        assert next(e["detail"] for e in summary["events"] if e["event"] == "plc_mode") == "auto"
        assert "posref1" not in {
            e["detail"] for e in summary["events"] if e["event"] == "alarm_standing"
        }
    rows = {s is used: {r["name"]: r for r in s["criteria"]} for s in (fresh, used)}
    # the claim is for valid HIL runs: one that lost real time (a machine too loaded to
    # keep even 2x) let the PLC act on inputs seconds old, and proves nothing either way
    late = [s["timing"]["lateness_p99_ms"] for s in (fresh, used)
            if not {r["name"]: r for r in s["criteria"]}["realtime_held"]["passed"]]  # fmt: skip
    if late:
        pytest.skip(f"a run lost real time (step lateness p99 {late[0]:.0f} ms): no valid HIL "
                    "runs to compare")  # fmt: skip
    for name in ("position_max_m", "position_p95_m", "heading_max_deg"):
        a, b = rows[False][name]["value"], rows[True][name]["value"]
        assert abs(a - b) <= 0.3 + 0.1 * max(a, b), (name, a, b)
    # (plc_link_held is not among them: a loaded machine may starve the soft-PLC of a few
    # scans in either run, which is the link's business, not the PLC's state)
    for name in ("alarm posref1", "no_watchdog_trip", "valid_commands"):
        assert rows[False][name]["passed"] is True, (name, rows[False][name])
        assert rows[True][name]["passed"] is True, (name, rows[True][name])
    # the jump is the alarm's rise in both runs, about when it came
    for s in (fresh, used):
        at = {r["name"]: r for r in s["criteria"]}["alarm posref1"]["at_s"]
        assert 40.0 <= at <= 42.0
    assert fresh["warnings"] == used["warnings"] == []
