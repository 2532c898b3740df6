"""Lexical and syntactic forms: comments, pragmas, case, literals, lenient endings."""

from plc.softplc import compile_st

from .conftest import run


def test_comments_and_pragmas_are_ignored():
    prog = run(
        "a : INT; (* a comment (* nested *) still comment *) b : INT; // line comment",
        "{attribute 'hide'}\na := 1; (* b := 5;\n   multi-line *) // b := 6;\n"
        "b := a + 1; { pragma }",
    )
    assert (prog["a"], prog["b"]) == (1, 2)


def test_comment_markers_inside_strings_are_kept():
    prog = run("s : STRING; n : INT;", "s := 'a (* not a comment *) // b'; n := 1;")
    assert prog["s"] == "a (* not a comment *) // b" and prog["n"] == 1


def test_case_insensitive_keywords_and_names():
    src = """program MAIN
var CounterA : int; Flag : bool; end_var
If counterA < 3 Then COUNTERA := counterA + 1; eLsE flag := true; End_If
end_program"""
    prog = compile_st(src).instance("main")
    for _ in range(4):
        prog.scan()
    assert (prog["COUNTERA"], prog["counterA"], prog["flag"]) == (3, 3, True)


def test_time_literals():
    prog = run(
        "a, b, c, d, e, f : TIME;",
        "a := T#1s; b := T#1m30s; c := T#500ms; d := TIME#1h2m; e := T#1.5s;"
        " f := t#1d_2h_3m_4s_5ms;",
    )
    assert [prog[x] for x in "abcdef"] == [1000, 90000, 500, 3720000, 1500, 93784005]


def test_real_and_bool_literals():
    prog = run(
        "a, b, c : REAL; d : LREAL; x, y : BOOL;",
        "a := 1.5E3; b := REAL#1.5; c := 2.5e-2; d := LREAL#1.0E-300; x := TRUE; y := BOOL#0;",
    )
    assert (prog["a"], prog["b"], prog["d"], prog["x"], prog["y"]) == (
        1500.0,
        1.5,
        1e-300,
        True,
        False,
    )


def test_strict_and_lenient_endings():
    src = """
TYPE ST_A : STRUCT a : INT; END_STRUCT; END_TYPE;
FUNCTION F : INT VAR_INPUT x : INT; END_VAR; F := x * 2; END_FUNCTION;
PROGRAM Main VAR s : ST_A; i : INT; END_VAR;
IF TRUE THEN s.a := F(2); END_IF;
FOR i := 1 TO 2 DO ; END_FOR
WHILE FALSE DO ; END_WHILE;
CASE i OF 3: i := 4; END_CASE
END_PROGRAM;
"""
    prog = compile_st(src).instance("Main")
    prog.scan()
    assert (prog["s.a"], prog["i"]) == (4, 4)


def test_xor_and_not_and_ampersand():
    prog = run(
        "a : BOOL := TRUE; b : BOOL; x, y, z : BOOL;",
        "x := a XOR b; y := NOT a OR b; z := a & NOT b;",
    )
    assert (prog["x"], prog["y"], prog["z"]) == (True, False, True)


def test_comparison_of_bools_and_precedence_of_and_over_or():
    prog = run("x, y : BOOL;", "x := TRUE OR FALSE AND FALSE; y := (1 < 2) = (3 > 2);")
    assert (prog["x"], prog["y"]) == (True, True)
