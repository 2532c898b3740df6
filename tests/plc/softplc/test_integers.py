"""Integer semantics: wraparound on store, division, MOD, literals, bit operations."""

import pytest

from .conftest import run


def wrap(value: int, bits: int, signed: bool) -> int:
    value &= (1 << bits) - 1
    return value - (1 << bits) if signed and value >> (bits - 1) else value


@pytest.mark.parametrize(
    ("typ", "start", "delta", "bits", "signed"),
    [
        ("SINT", 127, 1, 8, True),
        ("SINT", -128, -1, 8, True),
        ("INT", 32767, 1, 16, True),
        ("INT", 30000, 30000, 16, True),
        ("DINT", 2147483647, 1, 32, True),
        ("UINT", 0, -1, 16, False),
        ("USINT", 250, 10, 8, False),
        ("UDINT", 4294967295, 2, 32, False),
        ("LINT", 9223372036854775807, 1, 64, True),
    ],
)
def test_wraparound_on_store(typ, start, delta, bits, signed):
    prog = run(f"x : {typ} := {start}; d : {typ};", f"x := x + {delta};")
    assert prog["x"] == wrap(start + delta, bits, signed)


def test_multiplication_wraps_int():
    prog = run("a : INT := 300; b : INT := 300; c : INT;", "c := a * b;")
    assert prog["c"] == wrap(90000, 16, True) == 24464


def test_intermediate_results_are_not_wrapped_before_the_store():
    prog = run("a : INT := 30000; c : INT;", "c := (a + a) / 2;")
    assert prog["c"] == 30000


@pytest.mark.parametrize(
    ("a", "b", "quotient", "remainder"),
    [(-7, 2, -3, -1), (7, -2, -3, 1), (7, 2, 3, 1), (-7, -2, 3, -1), (-8, 2, -4, 0)],
)
def test_division_truncates_and_mod_has_sign_of_dividend(a, b, quotient, remainder):
    prog = run(
        f"a : DINT := {a}; b : DINT := {b}; q, r : DINT; lq, lr : LINT; la, lb : LINT;",
        "q := a / b; r := a MOD b; la := a; lb := b; lq := la / lb; lr := la MOD lb;",
    )
    assert (prog["q"], prog["r"]) == (quotient, remainder)
    assert (prog["lq"], prog["lr"]) == (quotient, remainder)


def test_int_min_divided_by_minus_one_wraps():
    prog = run("a : INT := -32768; b : INT := -1; c : INT;", "c := a / b;")
    assert prog["c"] == -32768


def test_based_and_typed_integer_literals():
    prog = run(
        "a, b, c, d, e, f : DINT; g : INT; w : WORD;",
        "a := 16#FF; b := 2#1010_1010; c := 8#17; d := DINT#16#7FFF_FFFF; e := 1_000;"
        " f := INT#-3; g := -INT#5; w := WORD#16#ABCD;",
    )
    assert [prog[v] for v in "abcdefg"] == [255, 170, 15, 2147483647, 1000, -3, -5]
    assert prog["w"] == 0xABCD


def test_implicit_widening_int_to_dint():
    prog = run("i : INT := 32767; d : DINT;", "d := i + DINT#1;")
    assert prog["d"] == 32768


def test_bitwise_and_or_xor_not_on_integers():
    prog = run(
        "a : BYTE := 2#1100; b : BYTE := 2#1010; x, y, z, n : BYTE;",
        "x := a AND b; y := a OR b; z := a XOR b; n := NOT a;",
    )
    assert (prog["x"], prog["y"], prog["z"], prog["n"]) == (0b1000, 0b1110, 0b0110, 0b11110011)


def test_shift_functions():
    prog = run("w : WORD := 16#8001; l, r : WORD;", "l := SHL(w, 1); r := SHR(w, 4);")
    assert (prog["l"], prog["r"]) == (0x0002, 0x0800)


@pytest.mark.parametrize(
    ("expr", "expected"),
    [
        ("2 + 3 * 4", 14),
        ("(2 + 3) * 4", 20),
        ("10 - 4 - 3", 3),
        ("-2 * 3", -6),
        ("17 MOD 5 * 2", 4),
    ],
)
def test_precedence(expr, expected):
    assert run("x : DINT;", f"x := {expr};")["x"] == expected


def test_min_max_limit_on_integers():
    prog = run(
        "a : INT := 32767; b : INT := -5; x, y, z, w : INT;",
        "x := MAX(a + 1, b); y := MIN(a, b, 3); z := LIMIT(-3, b, 3); w := MIN(a, 40000);",
    )
    assert (prog["x"], prog["y"], prog["z"], prog["w"]) == (-5, -5, -3, 32767)
