"""REAL is float32, rounded after every operation; LREAL is float64; conversions."""

import math

import numpy as np
import pytest

from .conftest import run

f32 = np.float32


def test_float32_absorbs_small_addend():
    prog = run(
        "a : REAL := 16777216.0; b : REAL := 1.0; c : REAL; l : LREAL;", "c := a + b; l := a + b;"
    )
    assert prog["c"] == 16777216.0
    assert prog["l"] == 16777216.0  # REAL + REAL is a REAL operation, then widened


def test_lreal_keeps_it():
    prog = run("a : LREAL := 16777216.0; c : LREAL;", "c := a + 1.0;")
    assert prog["c"] == 16777217.0


def test_point_one_plus_point_two():
    prog = run("a : REAL := 0.1; b : REAL := 0.2; c : REAL;", "c := a + b;")
    assert prog["c"] == float(f32(0.1) + f32(0.2))
    assert prog["c"] != 0.1 + 0.2


def test_every_intermediate_is_rounded():
    prog = run(
        "a : REAL := 1.1; b : REAL := 3.3; c : REAL := 7.7; r : REAL;",
        "r := (a * b + c) / b - a * a;",
    )
    a, b, c = f32(1.1), f32(3.3), f32(7.7)
    assert prog["r"] == float((a * b + c) / b - a * a)


def test_random_expressions_match_numpy_float32():
    rng = np.random.default_rng(7)
    values = rng.standard_normal(6).astype(np.float32) * f32(1000)
    decls = " ".join(f"v{i} : REAL := {float(v)!r};" for i, v in enumerate(values)) + " r : REAL;"
    prog = run(decls, "r := v0 * v1 - v2 / v3 + v4 * v5 * v0;")
    v = values
    assert prog["r"] == float(v[0] * v[1] - v[2] / v[3] + v[4] * v[5] * v[0])


def test_overflow_gives_infinity_and_stays_infinite():
    prog = run("a : REAL := 3.0E38; b : REAL; c : REAL;", "b := a * 10.0; c := b + 1.0;")
    assert prog["b"] == math.inf and prog["c"] == math.inf


def test_subnormal_results_are_rounded_like_float32():
    prog = run("a : REAL := 1.0E-38; b : REAL := 3.0; r : REAL;", "r := a / b;")
    assert prog["r"] == float(f32(1.0e-38) / f32(3.0))


def test_real_literal_is_float32_in_real_context():
    prog = run("r : REAL; l : LREAL;", "r := 0.1; l := 0.1;")
    assert prog["r"] == float(f32(0.1))
    assert prog["l"] == 0.1


def test_dint_to_real_conversion_rounds_to_float32():
    prog = run("d : DINT := 16777217; r : REAL;", "r := DINT_TO_REAL(d);")
    assert prog["r"] == 16777216.0


@pytest.mark.parametrize(
    ("value", "expected"), [(2.5, 2), (3.5, 4), (-2.5, -2), (2.4999, 2), (-3.6, -4), (0.5, 0)]
)
def test_real_to_int_rounds_half_to_even(value, expected):
    prog = run(f"r : REAL := {value}; i : INT; t : DINT;", "i := REAL_TO_INT(r); t := TRUNC(r);")
    assert prog["i"] == expected
    assert prog["t"] == int(f32(value))


def test_conversions_family():
    prog = run(
        "i : INT := -5; b : BOOL := TRUE; t : TIME := T#1500ms; r : REAL := 2.75; l : LREAL;"
        " ri : REAL; bi : INT; tr : REAL; rt : TIME; td : DINT; lr : REAL; ui : UINT;",
        "ri := INT_TO_REAL(i); bi := BOOL_TO_INT(b); tr := TIME_TO_REAL(t); rt := REAL_TO_TIME(r);"
        " td := TIME_TO_DINT(t); l := 1.0E-3; lr := LREAL_TO_REAL(l); ui := INT_TO_UINT(i);",
    )
    assert prog["ri"] == -5.0 and isinstance(prog["ri"], float)
    assert prog["bi"] == 1
    assert prog["tr"] == 1500.0
    assert prog["rt"] == 3
    assert prog["td"] == 1500
    assert prog["lr"] == float(f32(1.0e-3))
    assert prog["ui"] == 65531


def test_standard_math_functions_rounded_to_float32():
    prog = run(
        "x : REAL := 2.0; s, q, e, l, a, p, mx, mn, lim, lg : REAL;",
        "s := SIN(x); q := SQRT(x); e := EXP(x); l := LN(x); a := ABS(-x); p := x ** 3.0;"
        " mx := MAX(x, 5.0, -1.0); mn := MIN(x, 5.0); lim := LIMIT(0.0, 7.5, 5.0);"
        " lg := LOG(100.0);",
    )
    x = f32(2.0)
    assert prog["s"] == float(f32(math.sin(x)))
    assert prog["q"] == float(np.sqrt(x))
    assert prog["e"] == float(f32(math.exp(x)))
    assert prog["l"] == float(f32(math.log(x)))
    assert prog["a"] == 2.0
    assert prog["p"] == 8.0
    assert (prog["mx"], prog["mn"], prog["lim"], prog["lg"]) == (5.0, 2.0, 5.0, 2.0)


def test_integer_mixed_with_real_gives_real():
    prog = run("i : INT := 3; r : REAL := 0.5; x : REAL;", "x := i * r + i / 2;")
    assert prog["x"] == 1.5 + 1  # i / 2 is an INT division (1), then widened


def test_sel_mux():
    prog = run(
        "g : BOOL := TRUE; k : INT := 2; a, b : REAL;",
        "a := SEL(g, 1.0, 2.0); b := MUX(k, 10.0, 20.0, 30.0);",
    )
    assert (prog["a"], prog["b"]) == (2.0, 30.0)
