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


# ---- regressions found by tests/fuzz/test_fuzz_st.py -------------------------------------


def main(decls: str, body: str = "", extra: str = "") -> str:
    """``PROGRAM Main`` with its VAR block from line 4 and its body from line 6."""
    return f"{extra}\nPROGRAM Main\nVAR\n{decls}\nEND_VAR\n{body}\nEND_PROGRAM\n"


@pytest.mark.parametrize(
    ("body", "column", "literal"),
    [
        ("i := 2#1012;", 6, "2#1012"),  # a digit outside the base
        ("i := 16#_;", 6, "16#_"),  # no digits
        ("i := INT#3#12;", 6, "INT#3#12"),  # base 3
        ("CASE i OF 8#9: i := 1; END_CASE", 11, "8#9"),
        ("s := 'a$Gb';", 6, "'a$Gb'"),  # neither an escape letter nor two hex digits
        ("s := 'a$4';", 6, "'a$4'"),
    ],
)
def test_malformed_literal_is_a_syntax_error(body, column, literal):
    """Was a lark VisitError (internal compiler error, no position)."""
    err = compile_error(main("i : INT; s : STRING;", body))
    assert isinstance(err, StSyntaxError)
    assert (err.line, err.column, err.message) == (6, column, f"malformed literal '{literal}'")


def test_huge_array_is_refused_at_its_declaration():
    """Was a MemoryError (or the machine's memory exhausted) creating the instance."""
    err = compile_error(main("a : ARRAY[-2147483649..599] OF LREAL;"))
    assert isinstance(err, StTypeError) and where(err) == (4, 1)
    assert err.message == (
        "ARRAY[-2147483649..599] OF LREAL has 2147484249 elements, more than 4194304"
    )


def test_array_of_large_function_blocks_counts_their_members():
    extra = "FUNCTION_BLOCK Big\nVAR x : ARRAY[0..9999] OF REAL; END_VAR\nEND_FUNCTION_BLOCK"
    err = compile_error(main("a : ARRAY[1..1000] OF Big;", extra=extra))
    assert isinstance(err, StTypeError) and where(err) == (6, 1)
    assert err.message == "ARRAY[1..1000] OF Big has 10000000 elements, more than 4194304"


def test_huge_repeat_count_in_an_initializer():
    """Was a list of 2**31 copies built before the size check."""
    err = compile_error(main("a : ARRAY[1..3] OF INT := [2147483647(1)];"))
    assert isinstance(err, StTypeError) and where(err) == (4, 27)
    assert err.message == "2147483647 initial values for 3 array elements"


def test_function_block_containing_itself():
    """Was a RecursionError creating the instance."""
    extra = "FUNCTION_BLOCK A\nVAR\n  n : INT;\n  inner : A;\nEND_VAR\nEND_FUNCTION_BLOCK"
    err = compile_error(main("a : A;", extra=extra))
    assert isinstance(err, StTypeError) and where(err) == (4, 3)
    assert err.message == "FUNCTION_BLOCK A contains an instance of itself"


def test_function_blocks_containing_each_other():
    extra = (
        "FUNCTION_BLOCK A\nVAR b : B; END_VAR\nEND_FUNCTION_BLOCK\n"
        "FUNCTION_BLOCK B\nVAR arr : ARRAY[1..2] OF A; END_VAR\nEND_FUNCTION_BLOCK"
    )
    err = compile_error(main("a : A;", extra=extra))
    assert isinstance(err, StTypeError) and where(err) == (2, 5)
    assert err.message == "FUNCTION_BLOCK B contains an instance of itself"


def test_shift_left_by_a_huge_count_is_zero():
    """Was a MemoryError folding the constant, and a 2**31-bit integer in every scan."""
    prog = program(
        "w : DWORD := 1; v : DWORD; c : DWORD; n : DINT := 2147483647; m : DINT := 3;",
        "c := SHL(1, LINT#9223372036854775807);\nv := SHL(w, n);\nw := SHL(w, m);",
    )
    prog.scan()
    assert (prog["c"], prog["v"], prog["w"]) == (0, 0, 8)


def test_enumeration_value_out_of_its_base_type():
    err = compile_error(main("e : E;", extra="TYPE E : (lo := -1, hi := 200) SINT; END_TYPE"))
    assert isinstance(err, StTypeError) and where(err) == (1, 27)
    assert err.message == "value 200 of 'hi' out of range of SINT"
    err = compile_error(main("e : E;", extra="TYPE E : (lo := 127, hi) SINT; END_TYPE"))
    assert where(err) == (1, 6) and err.message == "value 128 of 'hi' out of range of SINT"


def test_constant_mux_selector_out_of_range():
    """Was an IndexError folding the constant (the fold had no index sites)."""
    err = compile_error(main("i : INT;", "i := MUX(2, 10, 20);"))
    assert isinstance(err, StTypeError) and where(err) == (6, 10)
    assert err.message == "MUX selector 2 outside 0..1"


def test_nested_for_loops_on_the_same_variable():
    """Was a KeyError: the inner loop dropped the outer one's index watch."""
    prog = program(
        "a : ARRAY[1..3] OF INT; k : INT;",
        "FOR k := 1 TO 3 DO\n  a[k] := a[k] + 1;\n"
        "  FOR k := 1 TO 2 DO a[k] := 5; END_FOR;\nEND_FOR;",
    )
    prog.scan()
    assert prog["k"] == 4


def test_nested_indices_compile_to_linear_code():
    """Each index's code appeared twice in its checked access: 2**depth in size."""
    src = main(
        "a : ARRAY[1..5] OF INT := [5(1)]; i : INT;", "i := " + "a[" * 30 + "1" + "]" * 30 + ";"
    )
    project = compile_st(src)
    assert len(project.python_source) < 20_000
    prog = project.instance("Main")
    prog.scan()
    assert prog["i"] == 1


def test_too_deep_nesting_is_a_syntax_error():
    """Was a RecursionError in the transformer or the compiler."""
    err = compile_error(main("i : INT;", "i := " + "ABS(" * 160 + "i" + ")" * 160 + ";"))
    assert isinstance(err, StSyntaxError) and where(err) == (6, 298)
    assert err.message == "nested too deeply (more than 150 levels of statements and operators)"


@pytest.mark.parametrize(
    ("decls", "body", "position", "limit"),
    [
        ("r : REAL;", "r := 0.0;\n  r := r" + " + r" * 60 + ";", (7, 3), "nested parentheses"),
        (
            "b : BOOL;",
            "b := FALSE;\n" + "WHILE b DO\n" * 21 + "b := FALSE;\n" + "END_WHILE;\n" * 21,
            (27, 1),
            "statically nested blocks",
        ),
    ],
)
def test_python_limits_are_located_errors(decls, body, position, limit):
    """Was a Python SyntaxError from compiling the generated code (no ST position)."""
    err = compile_error(main(decls, body))
    assert type(err) is StError and where(err) == position
    assert err.message == f"too complex for the soft-PLC: too many {limit}"


def test_duration_literal_overflowing_a_float():
    """Was an OverflowError (round of an infinite float) in the transformer; a float
    overflows past 308 digits, refused now by the length of a literal."""
    err = compile_error(main("tm : TIME;", "tm := T#" + "9" * 400 + "d;"))
    assert isinstance(err, StSyntaxError) and where(err) == (6, 7)
    assert err.message == "name or literal longer than 255 characters"


@pytest.mark.parametrize(
    ("body", "position", "message"),
    [
        ("r := " + "9" * 200 + ";", (6, 6), "integer literal exceeds 128 bits"),
        ("li := 16#FFFFFFFF * 16#FFFFFFFF * 16#FFFFFFFF * 16#FFFFFFFF * 16#FFFFFFFF;", (6, 61),
         "constant expression exceeds 128 bits"),
    ],
)  # fmt: skip
def test_integer_constant_beyond_128_bits(body, position, message):
    """Was an OverflowError converting to REAL, or past 4300 digits a ValueError of repr."""
    err = compile_error(main("r : REAL; li : LINT;", body))
    assert isinstance(err, StTypeError) and (where(err), err.message) == (position, message)


def test_integer_intermediates_beyond_64_bits_still_fold():
    prog = program("li : LINT;", "li := 16#FFFFFFFFFFFFFFFF * 4 / 8;")
    prog.scan()
    assert prog["li"] == (2**64 - 1) * 4 // 8


@pytest.mark.parametrize(
    ("body", "column"),
    [("i := LIMIT(MN := 0.0, IN := 0.0, MX := T#5s);", 6), ("tm := MAX(tm, 5);", 7)],
)
def test_min_max_limit_cannot_mix_time_and_numbers(body, column):
    """Was a TypeError folding the constant as a TIME (wrapping a float)."""
    err = compile_error(main("i : INT; tm : TIME;", body))
    assert isinstance(err, StTypeError) and where(err) == (6, column)
    assert err.message == f"{body.split('(')[0].split()[-1]} cannot mix TIME and numbers"


def test_min_max_limit_of_times():
    prog = program(
        "tm : TIME := T#3s; a : TIME; b : TIME;", "a := MAX(tm, T#5s);\nb := LIMIT(T#0s, tm, T#1s);"
    )
    prog.scan()
    assert (prog["a"], prog["b"]) == (5000, 1000)
