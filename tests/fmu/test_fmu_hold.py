"""The thread state held through a group of an FMU's calls (hil_bench.fmu.hold): taken at
the group's first input call or step, from the first step on, and given back at the end of
the last output call after the step before, or of a call that fails."""

from __future__ import annotations

from hil_bench.fmu.hold import STEP, GroupHold

OUTPUTS = ["get_real", "get_integer", "get_boolean"]


def _group(hold: GroupHold, sets: list[str], outputs: list[str], ok: bool = True) -> list[bool]:
    """Make one group of calls, as libcosim makes them; whether held after each."""
    held = []
    for call in [*sets, STEP, *outputs]:
        hold.begin(call)
        hold.end(call, ok or call != STEP)
        held.append(hold.held)
    return held


def test_nothing_is_held_before_the_first_step_and_the_first_step_alone():
    hold = GroupHold()
    assert _group(hold, ["set_real"], OUTPUTS) == [False, False, False, False, False]


def test_a_group_is_held_from_its_first_input_to_its_last_output():
    hold = GroupHold()
    _group(hold, ["set_real"], OUTPUTS)
    assert _group(hold, ["set_real", "set_integer"], OUTPUTS) == [True] * 5 + [False]
    assert not hold.held  # between steps the thread holds nothing


def test_a_group_without_outputs_ends_with_its_step():
    hold = GroupHold()
    _group(hold, ["set_real"], [])
    assert _group(hold, ["set_real"], []) == [True, False]


def test_more_outputs_than_learnt_are_each_called_unheld_then_learnt():
    hold = GroupHold()
    _group(hold, [], ["get_real"])
    assert _group(hold, [], [*OUTPUTS, "get_string"]) == [True, False, False, False, False]
    assert _group(hold, [], [*OUTPUTS, "get_string"]) == [True] * 4 + [False]


def test_a_refused_step_ends_its_group():
    hold = GroupHold()
    _group(hold, [], OUTPUTS)
    assert _group(hold, ["set_real"], [], ok=False) == [True, False]
