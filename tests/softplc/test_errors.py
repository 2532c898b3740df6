"""Errors: syntax and type errors with exact line/column, runtime errors with POU and line."""

import pytest

from plc.softplc import StError, StNameError, StRuntimeError, StSyntaxError, StTypeError, compile_st

from .conftest import program


def compile_error(src: str) -> StError:
    with pytest.raises(StError) as info:
        compile_st(src)
    return info.value


def where(err: StError) -> tuple[int, int]:
    return (err.line, err.column)


def test_syntax_error_position_and_format():
    src = "PROGRAM Main\nVAR x : INT; END_VAR\nx := 1;\nx := (2 + ;\nEND_PROGRAM\n"
    err = compile_error(src)
    assert isinstance(err, StSyntaxError)
    assert where(err) == (4, 11)
    assert str(err).startswith("<string>:4:11: syntax error: unexpected ';'")


def test_missing_end_if_reported_at_end_of_file():
    err = compile_error("PROGRAM Main\nVAR x : INT; END_VAR\nIF x > 1 THEN\n  x := 2;\n")
    assert isinstance(err, StSyntaxError) and err.line == 4 and "END_IF" in str(err)


def test_unclosed_comment():
    err = compile_error("PROGRAM Main\n(* open\nEND_PROGRAM\n")
    assert isinstance(err, StSyntaxError) and where(err) == (2, 1) and "comment" in err.message


def test_error_names_the_file(tmp_path):
    (tmp_path / "Main.st").write_text(
        "PROGRAM Main\nVAR x : INT; END_VAR\n  x := y;\nEND_PROGRAM\n"
    )
    with pytest.raises(StNameError) as info:
        compile_st(tmp_path)
    assert info.value.file == str(tmp_path / "Main.st")
    assert where(info.value) == (3, 8)
    assert str(info.value) == f"{tmp_path / 'Main.st'}:3:8: unknown variable 'y'"


@pytest.mark.parametrize(
    ("line", "cls", "fragment"),
    [
        ("r := b;", StTypeError, "cannot assign BOOL to REAL"),
        ("i := r;", StTypeError, "cannot assign REAL to INT"),
        ("i := d;", StTypeError, "cannot assign DINT to INT"),
        ("k := 3;", StTypeError, "constant 'k'"),
        ("i := 40000;", StTypeError, "out of range of INT"),
        ("t.IN := TRUE;", StTypeError, "input 'IN'"),
        ("t.Q := TRUE;", StTypeError, "output 'Q'"),
        ("b := t.running;", StNameError, "not an input or output"),
        ("b := t.nothing;", StNameError, "has no member 'nothing'"),
        ("r := SQRT(r, r);", StTypeError, "takes 1 argument"),
        ("r := Twice(r, r);", StTypeError, "takes 1 argument(s), got 2"),
        ("r := Nope(r);", StNameError, "unknown function 'Nope'"),
        ("IF i THEN i := 1; END_IF", StTypeError, "must be BOOL"),
        ("i := a[1.5];", StTypeError, "index must be an integer"),
        ("i := a[11];", StTypeError, "outside the bounds 1..10"),
        ("EXIT;", StTypeError, "outside a loop"),
        ("r := i MOD r;", StTypeError, "MOD needs integer"),
        ("b := b + b;", StTypeError, "needs numbers"),
    ],
)
def test_type_errors_with_position(line, cls, fragment):
    src = (
        "FUNCTION Twice : REAL\nVAR_INPUT x : REAL; END_VAR\nTwice := x * 2.0;\nEND_FUNCTION\n"
        "PROGRAM Main\nVAR\n  r : REAL; i : INT; d : DINT; b : BOOL; t : TON;\n"
        "  a : ARRAY[1..10] OF INT;\nEND_VAR\nVAR CONSTANT k : INT := 1; END_VAR\n"
        f"i := 0;\n   {line}\nEND_PROGRAM\n"
    )
    err = compile_error(src)
    assert isinstance(err, cls), err
    assert fragment in err.message
    assert err.line == 12
    assert err.column >= 4


def test_unknown_type_position():
    err = compile_error("PROGRAM Main\nVAR\n  x : MYTYPE;\nEND_VAR\nEND_PROGRAM\n")
    assert (
        isinstance(err, StNameError)
        and where(err) == (3, 7)
        and "unknown type 'MYTYPE'" in str(err)
    )


def test_widening_is_allowed():
    prog = program(
        "i : INT := 3; d : DINT; r : REAL; l : LREAL; s : SINT := -2;",
        "d := i; r := i; l := r; i := s; d := s + i;",
    )
    prog.scan()
    assert (prog["d"], prog["r"], prog["l"], prog["i"]) == (-4, 3.0, 3.0, -2)


def test_out_of_bounds_runtime_error_names_pou_line_and_index():
    src = """FUNCTION_BLOCK FB_Buf
VAR_INPUT k : INT; END_VAR
VAR buf : ARRAY[-2..2] OF REAL; END_VAR
buf[k] := 1.0;
END_FUNCTION_BLOCK
PROGRAM Main
VAR f : FB_Buf; k : INT; END_VAR
f(k := k);
END_PROGRAM
"""
    prog = compile_st(src).instance("Main")
    prog["k"] = 2
    prog.scan()
    prog["k"] = 3
    with pytest.raises(StRuntimeError) as info:
        prog.scan()
    err = info.value
    assert (err.line, err.column) == (4, 1)
    assert "FUNCTION_BLOCK FB_Buf" in err.message
    assert "[3]" in err.message and "-2..2" in err.message and "'buf'" in err.message


def test_out_of_bounds_2d():
    prog = program("m : ARRAY[1..2, 1..3] OF INT; i : INT := 3; j : INT := 4;", "m[i - 1, j] := 1;")
    with pytest.raises(StRuntimeError, match=r"index \[2, 4\] outside the bounds \[1..2, 1..3\]"):
        prog.scan()


def test_division_by_zero_names_pou_and_line():
    prog = program("a : INT := 5; b : INT; c : INT;", "c := 1;\nc := a / b;")
    with pytest.raises(StRuntimeError) as info:
        prog.scan()
    assert "division by zero in PROGRAM Main" in info.value.message
    assert info.value.line == 7


def test_real_division_by_zero_is_a_runtime_error():
    prog = program("a : REAL := 1.0; b : REAL; c : REAL;", "c := a / b;")
    with pytest.raises(StRuntimeError, match="division by zero"):
        prog.scan()


def test_duplicate_declarations():
    err = compile_error("PROGRAM Main\nVAR x : INT;\n x : REAL; END_VAR\nEND_PROGRAM\n")
    assert isinstance(err, StNameError) and where(err) == (3, 2)


def test_ambiguous_global_needs_its_gvl(tmp_path):
    (tmp_path / "A.st").write_text("VAR_GLOBAL x : INT; END_VAR\n")
    (tmp_path / "B.st").write_text("VAR_GLOBAL x : INT; END_VAR\n")
    (tmp_path / "Main.st").write_text("PROGRAM Main\nA.x := 1;\nx := 2;\nEND_PROGRAM\n")
    with pytest.raises(StNameError, match="ambiguous") as info:
        compile_st(tmp_path)
    assert info.value.line == 3


def test_missing_path_is_reported_as_such(tmp_path):
    with pytest.raises(StError, match="no such ST file or folder"):
        compile_st(str(tmp_path / "nope"))


def test_single_file_and_folder_sources(tmp_path):
    main = tmp_path / "Main.st"
    main.write_text("PROGRAM Main\nVAR x : INT; END_VAR\nx := x + 2;\nEND_PROGRAM\n")
    for spec in (main, str(main), tmp_path, str(tmp_path)):
        prog = compile_st(spec).instance("Main")
        prog.scan()
        assert prog["x"] == 2
