"""The FMUs' list-at-a-time access (hil_bench.fmu.slots): a reference list has a plan only
where every reference is a slot of one frame and of the call's type (and, to set, an input)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from hil_bench.fmu.slots import PLAN_LIMIT, FrameSlots


def _slots() -> FrameSlots:
    slots = FrameSlots()
    slots.add(0, "Real", "io.inputs", 4, settable=False)
    slots.add(1, "Real", "io.inputs", 1, settable=False)
    slots.add(2, "Integer", "io.inputs", 0, settable=False)
    slots.add(3, "Real", "commands", 2, settable=True)
    slots.add(4, "Real", "commands", 0, settable=True)
    return slots


def test_a_list_of_one_frame_gathers_its_slots_in_order():
    fmu = SimpleNamespace(io=SimpleNamespace(inputs=np.arange(5.0)), commands=np.zeros(3))
    plan = _slots().plan([0, 1, 0], "Real", setting=False)
    assert plan.frame(fmu)[plan.slots].tolist() == [4.0, 1.0, 4.0]
    fmu.io.inputs = np.arange(5.0) * 2  # a build replaces the frame: the plan reads the new one
    assert plan.frame(fmu)[plan.slots].tolist() == [8.0, 2.0, 8.0]


def test_a_list_of_inputs_scatters_into_its_frame():
    fmu = SimpleNamespace(commands=np.zeros(3))
    plan = _slots().plan([4, 3], "Real", setting=True)
    plan.frame(fmu)[plan.slots] = [7.0, 9.0]
    assert fmu.commands.tolist() == [7.0, 0.0, 9.0]


def test_no_plan_across_frames_types_outputs_or_unknown_references():
    slots = _slots()
    assert slots.plan([0, 3], "Real", setting=False) is None  # two frames
    assert slots.plan([0, 2], "Real", setting=False) is None  # an Integer among Reals
    assert slots.plan([2], "Real", setting=False) is None
    assert slots.plan([0], "Real", setting=True) is None  # an output is not set
    assert slots.plan([0, 99], "Real", setting=False) is None  # no such slot variable
    assert slots.plan([], "Real", setting=False) is None


def test_plans_are_kept_for_a_bounded_number_of_lists():
    slots = _slots()
    first = slots.plan([0], "Real", setting=False)
    assert slots.plan([0], "Real", setting=False) is first
    for n in range(PLAN_LIMIT):
        slots.plan([0] * (n + 2), "Real", setting=False)
    assert slots.plan([0], "Real", setting=False) is not first  # made again past the limit
