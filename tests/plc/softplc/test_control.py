"""Statements: IF, CASE, FOR, WHILE, REPEAT, EXIT, CONTINUE, RETURN."""

import pytest

from .conftest import run


@pytest.mark.parametrize(("x", "expected"), [(1, 10), (5, 20), (7, 30), (-1, 40)])
def test_if_elsif_else(x, expected):
    prog = run(
        f"x : INT := {x}; y : INT;",
        "IF x = 1 THEN y := 10; ELSIF x < 6 AND x > 0 THEN y := 20;"
        " ELSIF x = 7 THEN y := 30; ELSE y := 40; END_IF;",
    )
    assert prog["y"] == expected


@pytest.mark.parametrize(
    ("x", "expected"), [(1, 1), (3, 2), (5, 2), (10, 3), (15, 3), (20, 3), (21, 9), (-4, 4), (0, 9)]
)
def test_case_values_lists_ranges_else(x, expected):
    prog = run(
        f"x : INT := {x}; y : INT;",
        "CASE x OF 1: y := 1; 3, 5: y := 2; 10..20: y := 3; -5..-3: y := 4; ELSE y := 9; END_CASE",
    )
    assert prog["y"] == expected


def test_case_with_constant_labels_and_several_statements():
    prog = run(
        "x : INT := 2; y, z : INT;",
        "CASE x OF IDLE: y := 1; RUNNING: y := 2; z := 5; END_CASE",
        extra="VAR_GLOBAL CONSTANT IDLE : INT := 1; RUNNING : INT := 2; END_VAR",
    )
    assert (prog["y"], prog["z"]) == (2, 5)


def test_for_with_negative_step():
    prog = run(
        "i, s : INT; n : INT;", "FOR i := 10 TO 1 BY -3 DO s := s * 100 + i; n := n + 1; END_FOR"
    )
    expected = 0
    for i in (10, 7, 4, 1):
        expected = (expected * 100 + i + 32768) % 65536 - 32768  # INT wraps on every store
    assert prog["s"] == expected
    assert prog["n"] == 4
    assert prog["i"] == -2  # the value that ended the loop


def test_for_sum_and_final_value():
    prog = run("i, s : DINT;", "FOR i := 1 TO 100 DO s := s + i; END_FOR")
    assert (prog["s"], prog["i"]) == (5050, 101)


def test_for_variable_step_and_empty_range():
    prog = run("i, n, st : INT := 2;", "n := 0; FOR i := 5 TO 1 BY st DO n := n + 1; END_FOR")
    assert (prog["n"], prog["i"]) == (0, 5)


def test_for_with_exit_keeps_loop_variable():
    prog = run("i : INT;", "FOR i := 1 TO 10 DO IF i = 4 THEN EXIT; END_IF; END_FOR")
    assert prog["i"] == 4


def test_while_and_continue():
    prog = run(
        "i, s : INT;",
        "WHILE i < 10 DO i := i + 1; IF i MOD 2 = 0 THEN CONTINUE; END_IF; s := s + i; END_WHILE",
    )
    assert prog["s"] == 1 + 3 + 5 + 7 + 9


def test_repeat_runs_at_least_once():
    prog = run("i : INT := 50;", "REPEAT i := i + 1; UNTIL i > 3 END_REPEAT;")
    assert prog["i"] == 51


def test_repeat_with_exit():
    prog = run("i : INT;", "REPEAT i := i + 1; IF i = 7 THEN EXIT; END_IF UNTIL FALSE END_REPEAT")
    assert prog["i"] == 7


def test_nested_loops_exit_inner_only():
    prog = run(
        "i, j, n : INT;",
        "FOR i := 1 TO 3 DO FOR j := 1 TO 10 DO IF j > i THEN EXIT; END_IF n := n + 1;"
        " END_FOR END_FOR",
    )
    assert prog["n"] == 1 + 2 + 3


def test_return_in_program_skips_the_rest():
    prog = run("a, b : INT;", "a := 1; IF a = 1 THEN RETURN; END_IF; b := 2;")
    assert (prog["a"], prog["b"]) == (1, 0)


def test_empty_statements_and_lenient_end_if():
    prog = run("a : INT;", ";; IF TRUE THEN ; a := 3; END_IF IF FALSE THEN a := 4; END_IF;")
    assert prog["a"] == 3
