"""The thread state held through a group of an FMU's calls (hil_bench.fmu.hold): taken at
the group's first input call or step, from the first step on, and given back at the end of
the last output call after the step before, or of a call that fails; in one settled thread,
left to the next FMU due at the same time."""

from __future__ import annotations

import threading

from hil_bench.fmu.hold import SETTLED_GROUPS, STEP, GroupHold, Workers, kind_of

OUTPUTS = ["get_real", "get_integer", "get_boolean"]
DT_S = 0.05


def _group(hold: GroupHold, k: int, sets: list[str], outputs: list[str], ok: bool = True):
    """Make one group of calls at step ``k``, as libcosim makes them; whether held after each."""
    held = []
    for call in [*sets, STEP, *outputs]:
        args = (k * DT_S, DT_S) if call == STEP else ()
        hold.begin(call, kind_of(call), args)
        hold.end(call, kind_of(call), args, ok or call != STEP)
        held.append(hold.held)
    return held


def test_nothing_is_held_before_the_first_step_and_the_first_step_alone():
    hold = GroupHold(Workers())
    assert _group(hold, 0, ["set_real"], OUTPUTS) == [False, False, False, False, False]


def test_a_group_is_held_from_its_first_input_to_its_last_output():
    workers = Workers()
    hold = GroupHold(workers)
    _group(hold, 0, ["set_real"], OUTPUTS)
    assert _group(hold, 1, ["set_real", "set_integer"], OUTPUTS) == [True] * 5 + [False]
    assert workers.held == {}  # between steps the thread holds nothing


def test_a_group_without_outputs_ends_with_its_step():
    hold = GroupHold(Workers())
    _group(hold, 0, ["set_real"], [])
    assert _group(hold, 1, ["set_real"], []) == [True, False]


def test_more_outputs_than_learnt_are_each_called_unheld_then_learnt():
    hold = GroupHold(Workers())
    _group(hold, 0, [], ["get_real"])
    assert _group(hold, 1, [], [*OUTPUTS, "get_string"]) == [True, False, False, False, False]
    assert _group(hold, 2, [], [*OUTPUTS, "get_string"]) == [True] * 4 + [False]


def test_a_refused_step_ends_its_group():
    workers = Workers()
    hold = GroupHold(workers)
    _group(hold, 0, [], OUTPUTS)
    assert _group(hold, 1, ["set_real"], [], ok=False) == [True, False]
    assert workers.held == {}


def test_in_one_settled_thread_a_group_leaves_the_hold_to_the_next_fmu_due_then():
    workers = Workers()
    vessel, plc = GroupHold(workers), GroupHold(workers)
    for k in range(SETTLED_GROUPS):
        _group(vessel, k, ["set_real"], OUTPUTS)
        _group(plc, k, ["set_real"], ["get_real"])
        assert workers.held == {}
    k = SETTLED_GROUPS
    _group(vessel, k, ["set_real"], OUTPUTS)
    assert len(workers.held) == 1  # the PLC is due at the same time: left to it
    assert _group(plc, k, ["set_real"], ["get_real"]) == [True, True, False]
    assert workers.held == {}  # the last group of the time gives it back
    plc.terminate()
    _group(vessel, k + 1, ["set_real"], OUTPUTS)
    assert workers.held == {}  # none due: given back


def test_once_a_second_thread_holds_a_group_each_group_gives_its_hold_back():
    workers = Workers()
    vessel, plc = GroupHold(workers), GroupHold(workers)

    def steps(first: int, last: int) -> None:
        for k in range(first, last):
            _group(vessel, k, ["set_real"], OUTPUTS)
            _group(plc, k, ["set_real"], ["get_real"])

    other = threading.Thread(target=steps, args=(0, 1))
    other.start()
    other.join()
    steps(1, SETTLED_GROUPS + 2)
    _group(vessel, SETTLED_GROUPS + 2, ["set_real"], OUTPUTS)
    assert len(workers.groups) == 2
    assert threading.get_ident() not in workers.held  # not left to the PLC: two threads
