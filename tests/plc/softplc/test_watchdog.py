"""The scan budget: a scan past the watchdog time stops with StWatchdogError at its loop.

Budgets are hand computations from the AC500 PM59x per-instruction times (binary 0.002 µs,
word 0.004 µs, float 0.004 µs) and the default budget of an instance, 3 × cycle_ms (the
default task's E2: watchdog = cycle, sensitivity 3). The budget is checked every
``TICK_WORK`` loop iterations, so a runaway loop stops within that many iterations after
the point where its modelled time passes the budget (a few before it where the other
statements' operations are left out of the hand count).
"""

from __future__ import annotations

import pytest

from plc.softplc import StRuntimeError, StWatchdogError
from plc.softplc.watchdog import TICK_WORK

from .conftest import program

US_WORD = 0.004
CYCLE_MS = 10
BUDGET_US = 3 * CYCLE_MS * 1000.0


def _stopped(prog) -> StWatchdogError:
    with pytest.raises(StWatchdogError) as info:
        prog.scan()
    return info.value


def test_a_while_that_never_ends_stops_at_the_budget():
    prog = program("i : DINT;", "i := 0;\nWHILE TRUE DO\n    i := i + 1;\nEND_WHILE")
    err = _stopped(prog)
    assert isinstance(err, StRuntimeError)
    assert (err.pou, err.line) == ("PROGRAM Main", 7)  # the WHILE's line (after 5 header lines)
    assert "PROGRAM Main" in str(err) and ":7:" in str(err)
    # an iteration: the add, the store and the jump back, 3 word operations
    iterations = BUDGET_US / (3 * US_WORD)
    assert iterations - 1 <= prog["i"] <= iterations + TICK_WORK


def test_an_empty_while_still_runs_the_budget_out():
    # the jump back is the only operation (1 word): the loop counts time all the same
    prog = program("b : BOOL := TRUE;", "WHILE b DO\nEND_WHILE")
    assert _stopped(prog).line == 6


DEEP_FB = """
FUNCTION_BLOCK FB_Deep
VAR_OUTPUT n : UDINT; END_VAR
VAR i : DINT; j : DINT; END_VAR
i := 0;
REPEAT
    j := 0;
    REPEAT
        j := j + 1;
        n := n + 1;
    UNTIL j >= 100000 END_REPEAT;
    i := i + 1;
UNTIL i >= 100000 END_REPEAT;
END_FUNCTION_BLOCK
"""


def test_a_deep_repeat_in_an_fb_names_the_fb_and_the_inner_loop():
    prog = program("fb : FB_Deep; n : UDINT;", "fb();\nn := fb.n;", DEEP_FB)
    err = _stopped(prog)
    assert (err.pou, err.line) == ("FUNCTION_BLOCK FB_Deep", 8)  # the inner REPEAT
    # an inner iteration: j + 1, n + 1, their stores, j >= 100000 and the jump: 6 words
    iterations = BUDGET_US / (6 * US_WORD)
    assert iterations - 20 <= prog["fb.n"] <= iterations + TICK_WORK  # 13 outer iterations


def test_six_nested_repeats_stop_in_the_innermost():
    # 100 iterations a level, 10**12 in all: the innermost REPEAT (line 22) runs the budget out
    depth = 6
    heads = "".join(f"k{d} := 0;\nREPEAT\n    k{d} := k{d} + 1;\n" for d in range(depth))
    tails = "".join(f"UNTIL k{d} >= 100 END_REPEAT;\n" for d in reversed(range(depth)))
    decls = " ".join(f"k{d} : DINT;" for d in range(depth))
    err = _stopped(program(decls, heads + tails))
    assert (err.pou, err.line) == ("PROGRAM Main", 6 + 3 * (depth - 1) + 1)


def test_the_instance_runs_again_after_a_stop():
    prog = program("go : BOOL; k : INT;", "k := k + 1;\nWHILE go DO\nEND_WHILE")
    prog["go"] = True
    _stopped(prog)
    prog["go"] = False
    prog.scan()
    assert prog["k"] == 2


def test_a_long_for_within_the_budget_runs_to_its_end():
    n = 200_000  # 4 words an iteration (add, store, loop overhead 2): 3.2 ms of 30 ms
    prog = program("i : DINT; x : DINT; n : DINT;", "FOR i := 1 TO n DO x := x + 1; END_FOR")
    prog["n"] = n
    prog.scan()
    assert prog["x"] == n and prog.last_scan_ops["word"] == 4 * n + 2


def test_a_for_whose_count_is_past_the_budget_stops_before_it_runs():
    prog = program("i : DINT; x : DINT;", "FOR i := 1 TO 2000000000 DO x := x + 1; END_FOR")
    assert _stopped(prog).line == 6
    assert prog["x"] == 0  # its count is known on entry: no iteration ran


def test_a_huge_for_left_early_is_within_the_budget():
    prog = program("i : DINT;", "FOR i := 1 TO 2000000000 DO IF i = 5000 THEN EXIT; END_IF END_FOR")
    prog.scan()
    assert prog["i"] == 5000


def test_nested_fors_stop_in_the_inner_loop():
    prog = program(
        "i : DINT; j : DINT; n : DINT; x : DINT;",
        "FOR i := 1 TO n DO\n    FOR j := 1 TO n DO\n        x := x + 1;\n    END_FOR;\nEND_FOR",
    )
    prog["n"] = 1_000_000
    # the outer loop counts 4 words an iteration (its overhead, the inner FOR's setup): 16 ms;
    # an inner loop 4 words an iteration (add, store, overhead): 16 ms, so the first inner
    # loop's count passes the 30 ms on its entry, before any of its iterations runs
    assert _stopped(prog).line == 7
    assert prog["x"] == 0


def test_a_wall_clock_budget_stops_a_runaway_too():
    prog = program("i : DINT;", "WHILE TRUE DO\n    i := i + 1;\nEND_WHILE")
    prog.set_budget(5.0, None)
    err = _stopped(prog)
    assert "wall-clock" in str(err) and err.line == 6 and prog["i"] > 0


def test_the_regulator_never_reaches_its_budget(regulator):
    prog = regulator.instance("DP_MAIN", cycle_ms=50)
    for _ in range(20):
        prog.scan()
    assert prog.budget.spent_ms() < prog.budget.limit_ms
