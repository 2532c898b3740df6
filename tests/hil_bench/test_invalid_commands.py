"""A PLC that sends NaN or infinity as a set-point: the value never reaches the vessel, the
last good set-point stands, the log counts it, an event marks it, the grade fails it, and
the run goes on to its end."""

from __future__ import annotations

import math

import numpy as np

from hil_bench.criteria import (
    Criteria,
    HeadingMax,
    PositionMax,
    PositionP95,
    ThrustersWithinLimits,
    ValidCommands,
)
from hil_bench.grading import Grader
from hil_bench.links import SilLink
from hil_bench.links.base import NULL_HEALTH
from hil_bench.recorder import Recorder, log_columns
from hil_bench.runlog import iter_log, read_events
from hil_bench.runner import Bench, run
from plc.frames import FrameLayout
from plc.tags import load_tags
from vessel_model import load_vessel

TAGS = load_tags()
BAD_TAG = "GVL_IO.rAzPsRpmSp"
BAD_FROM_S, BAD_TO_S = 5.0, 6.0
DT_S = 0.05


class PoisonedPlc:
    """The reference regulator, except that one set-point is NaN, then +inf, for a second."""

    health = NULL_HEALTH
    """In process: always alive."""

    def __init__(self) -> None:
        self.plc = SilLink()
        self.poisoned = 0

    def exchange_frame(self, t_s: float, inputs: np.ndarray, layout: FrameLayout) -> np.ndarray:
        out = self.plc.exchange_frame(t_s, inputs, layout).copy()
        if BAD_FROM_S - 1e-9 <= t_s < BAD_TO_S - 1e-9:
            out[layout.output_slot[BAD_TAG]] = math.nan if t_s < 5.5 - 1e-9 else math.inf
            self.poisoned += 1
        return out

    def close(self) -> None:
        self.plc.close()


def test_nan_and_inf_set_points_are_held_counted_logged_and_graded(tmp_path):
    vessel = load_vessel("psv", seed=2)
    bench = Bench(vessel, {})
    criteria = Criteria(0.0, "pass", (PositionMax(20.7), PositionP95(20.7), HeadingMax(15.0),
                                      ThrustersWithinLimits(), ValidCommands()))  # fmt: skip
    meta = {"thrusters": [], "generators": []}
    grader = Grader(log_columns(vessel, TAGS), criteria, meta, {})
    recorder = Recorder(tmp_path, vessel, TAGS, bench, every_steps=2, grader=grader)
    link = PoisonedPlc()
    commands: list[tuple[float, float]] = []  # (t at the step's start, the rpm command used)
    k = vessel.commands.index["az_ps_rpm_sp"]

    def watch(t, v, inputs, outputs):
        commands.append((t - DT_S, v.commands.values[k]))

    # a set-point 20 m ahead keeps the azimuths working, so a held rpm shows
    stats = run(vessel, link, TAGS, 10.0, DT_S, (20.0, 0.0, 0.0), [recorder, watch], bench=bench)
    recorder.close()
    assert stats.steps == 200  # the run went on to its end

    t, rpm = np.array(commands).T
    assert np.isfinite(rpm).all()
    during = (t >= BAD_FROM_S - 1e-9) & (t < BAD_TO_S - 1e-9)
    before = np.flatnonzero(t < BAD_FROM_S - 1e-9)[-1]
    assert (rpm[during] == rpm[before]).all()  # the last good set-point stands
    assert rpm[np.flatnonzero(t >= BAD_TO_S - 1e-9)[1]] != rpm[before]  # then the PLC's again
    assert link.poisoned == during.sum() == 20
    assert bench.invalid_outputs == 20 and bench.invalid_tag == BAD_TAG

    names, blocks = iter_log(tmp_path)
    log = np.concatenate(list(blocks))
    count = log[:, names.index("link.invalid_outputs")]
    t_log = log[:, names.index("t_s")]
    # each row counts the set-points refused up to the end of its step
    expected = np.clip(np.round((t_log - BAD_FROM_S) / DT_S), 0, 20)
    np.testing.assert_array_equal(count, expected)

    events = [e for e in read_events(tmp_path) if e[1] == "plc_output_invalid"]
    assert len(events) == 1  # one burst, one event
    assert events[0][0] == BAD_FROM_S + DT_S and BAD_TAG in events[0][2]

    verdict, rows = grader.result()
    row = next(r for r in rows if r["name"] == "valid_commands")
    assert row == {"name": "valid_commands", "limit": None, "value": 20.0,
                   "at_s": BAD_FROM_S + 2 * DT_S, "passed": False}  # fmt: skip
    assert verdict == "FAIL"
