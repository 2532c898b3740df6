"""FUNCTIONs, FUNCTION_BLOCKs, STRUCTs, arrays and globals."""

from plc.softplc import compile_st

from .conftest import program, run

FUNCS = """
FUNCTION Clamp : REAL
VAR_INPUT x : REAL; lo : REAL := 0.0; hi : REAL := 1.0; END_VAR
IF x < lo THEN Clamp := lo; RETURN; END_IF
IF x > hi THEN Clamp := hi; RETURN; END_IF
Clamp := x;
END_FUNCTION
FUNCTION Fact : DINT
VAR_INPUT n : INT; END_VAR
VAR i : INT; END_VAR
Fact := 1;
FOR i := 2 TO n DO Fact := Fact * i; END_FOR
END_FUNCTION
"""


def test_function_return_positional_named_and_defaults():
    prog = run(
        "a, b, c, d : REAL; f : DINT;",
        "a := Clamp(-3.0); b := Clamp(0.25); c := Clamp(5.0, 0.0, 2.0);"
        " d := Clamp(hi := 3.0, x := 7.5, lo := 1.0); f := Fact(10);",
        extra=FUNCS,
    )
    assert (prog["a"], prog["b"], prog["c"], prog["d"], prog["f"]) == (0.0, 0.25, 2.0, 3.0, 3628800)


def test_function_locals_are_fresh_each_call():
    extra = """FUNCTION Inc : INT
VAR_INPUT x : INT; END_VAR
VAR k : INT; END_VAR
k := k + x;
Inc := k;
END_FUNCTION"""
    prog = run("a, b : INT;", "a := Inc(2); b := Inc(3);", extra=extra)
    assert (prog["a"], prog["b"]) == (2, 3)


FB = """
FUNCTION_BLOCK FB_Acc
VAR_INPUT x : REAL; reset : BOOL; END_VAR
VAR_OUTPUT sum : REAL; calls : INT; END_VAR
calls := calls + 1;
IF reset THEN sum := 0.0; RETURN; END_IF
sum := sum + x;
END_FUNCTION_BLOCK
FUNCTION_BLOCK FB_Outer
VAR_INPUT x : REAL; END_VAR
VAR inner : FB_Acc; END_VAR
VAR_OUTPUT twice : REAL; END_VAR
inner(x := x * 2.0);
twice := inner.sum;
END_FUNCTION_BLOCK
"""


def test_fb_state_across_scans_and_return():
    prog = program(
        "a, b : FB_Acc; o : FB_Outer; s : REAL; r : BOOL;",
        "a(x := 1.5, reset := r, sum => s); b(x := 10.0); o(x := 0.25);",
        extra=FB,
    )
    for _ in range(4):
        prog.scan()
    assert (prog["s"], prog["a.sum"], prog["b.sum"], prog["a.calls"]) == (6.0, 6.0, 40.0, 4)
    assert prog["o.twice"] == 2.0 and prog["o.inner.sum"] == 2.0
    prog["r"] = True
    prog.scan()
    assert (prog["a.sum"], prog["a.calls"], prog["s"]) == (0.0, 5, 0.0)


def test_fb_inputs_keep_their_value_between_calls():
    prog = run(
        "a : FB_Acc;", "IF a.calls = 0 THEN a(x := 2.0); ELSE a(); END_IF", extra=FB, scans=3
    )
    assert prog["a.sum"] == 6.0


def test_array_of_fbs():
    prog = run(
        "fbs : ARRAY[1..3] OF FB_Acc; i : INT;",
        "FOR i := 1 TO 3 DO fbs[i](x := INT_TO_REAL(i)); END_FOR",
        extra=FB,
        scans=2,
    )
    assert [prog[f"fbs[{i}].sum"] for i in (1, 2, 3)] == [2.0, 4.0, 6.0]


def test_fb_instance_initializer():
    prog = run("t : TON := (PT := T#3s);", "", scans=0)
    assert prog["t.PT"] == 3000


STRUCTS = """
TYPE
  ST_Vec : STRUCT x : REAL; y : REAL := 2.5; END_STRUCT;
  ST_Ship : STRUCT pos : ST_Vec; thr : ARRAY[1..4] OF REAL; id : INT := 7; END_STRUCT;
END_TYPE
"""


def test_struct_members_nested_defaults_and_copy():
    prog = run(
        "a, b : ST_Ship; v : ST_Vec := (x := 1.0); n : REAL;",
        "a.pos.x := 3.0; a.thr[2] := 0.5; b := a; a.thr[2] := 9.0; n := b.pos.y + v.x;",
        extra=STRUCTS,
    )
    assert (prog["b.pos.x"], prog["b.thr[2]"], prog["a.thr[2]"]) == (3.0, 0.5, 9.0)
    assert (prog["b.id"], prog["n"], prog["v.y"]) == (7, 3.5, 2.5)


def test_arrays_with_negative_bounds_initializers_and_2d():
    prog = run(
        "a : ARRAY[-3..1] OF INT := [1, 2, 3(7)]; m : ARRAY[0..2, -1..1] OF DINT; i, j, s : DINT;",
        "FOR i := 0 TO 2 DO FOR j := -1 TO 1 DO m[i, j] := i * 10 + j; END_FOR END_FOR"
        " FOR i := -3 TO 1 DO s := s + a[i]; END_FOR",
    )
    assert [prog[f"a[{i}]"] for i in range(-3, 2)] == [1, 2, 7, 7, 7]
    assert prog["m[2,-1]"] == 19 and prog["m[0, 1]"] == 1 and prog["m[1,0]"] == 10
    assert prog["s"] == 24


def test_array_bounds_from_constants():
    prog = run(
        "a : ARRAY[0..N - 1] OF REAL; i : INT;",
        "FOR i := 0 TO N - 1 DO a[i] := 1.5; END_FOR",
        extra="VAR_GLOBAL CONSTANT N : INT := 4; END_VAR",
    )
    assert prog["a[3]"] == 1.5 and len([p for p in prog.variables() if p.startswith("a[")]) == 4


def test_array_assignment_copies():
    prog = run("a, b : ARRAY[1..3] OF REAL;", "a[1] := 1.0; b := a; a[1] := 2.0;")
    assert (prog["a[1]"], prog["b[1]"]) == (2.0, 1.0)


def test_array_passed_to_function_by_value_and_in_out_to_fb():
    extra = """
FUNCTION Sum3 : REAL
VAR_INPUT v : ARRAY[1..3] OF REAL; END_VAR
v[2] := v[2] + 100.0;
Sum3 := v[1] + v[2] + v[3];
END_FUNCTION
FUNCTION_BLOCK FB_Fill
VAR_IN_OUT data : ARRAY[1..3] OF REAL; n : INT; END_VAR
data[3] := 42.0; n := n + 1;
END_FUNCTION_BLOCK
"""
    prog = run(
        "a : ARRAY[1..3] OF REAL := [1.0, 2.0, 3.0]; s : REAL; f : FB_Fill; k : INT := 5;",
        "s := Sum3(a); f(data := a, n := k);",
        extra=extra,
    )
    assert (prog["s"], prog["a[2]"], prog["a[3]"], prog["k"]) == (106.0, 2.0, 42.0, 6)


def test_globals_with_and_without_gvl_prefix(tmp_path):
    (tmp_path / "GVL_IO.st").write_text("VAR_GLOBAL\n  rIn : REAL;\n  rOut : REAL;\nEND_VAR\n")
    (tmp_path / "GVL_Par.st").write_text("VAR_GLOBAL CONSTANT\n  K : REAL := 2.0;\nEND_VAR\n")
    (tmp_path / "Main.st").write_text(
        "PROGRAM Main\nVAR n : INT; END_VAR\n"
        "GVL_IO.rOut := rIn * GVL_Par.K + K; n := n + 1;\nEND_PROGRAM\n"
    )
    project = compile_st(tmp_path)
    prog = project.instance("Main", cycle_ms=50)
    prog["GVL_IO.rIn"] = 1.25
    prog.scan()
    assert prog["GVL_IO.rOut"] == 4.5 and prog["rOut"] == 4.5 and prog["gvl_io.ROUT"] == 4.5
    prog["rIn"] = 2.0
    prog.scan()
    assert prog["GVL_IO.rOut"] == 6.0
    assert project.variables("Main")["GVL_IO.rOut"] == "REAL"


def test_program_calls_another_program():
    src = """
PROGRAM Inner VAR_INPUT k : INT; END_VAR VAR_OUTPUT y : INT; END_VAR y := y + k; END_PROGRAM
PROGRAM Main VAR r : INT; END_VAR Inner(k := 3, y => r); END_PROGRAM
"""
    prog = compile_st(src).instance("Main")
    prog.scan()
    prog.scan()
    assert prog["r"] == 6


def test_enumerations():
    extra = "TYPE E_Mode : (IDLE := 0, AUTO := 10, MANUAL) INT; END_TYPE"
    prog = run(
        "m : E_Mode; n : INT;",
        "m := E_Mode.MANUAL; CASE m OF AUTO: n := 1; MANUAL: n := 2; END_CASE;"
        " IF m > AUTO THEN n := n + 10; END_IF",
        extra=extra,
    )
    assert (prog["m"], prog["n"]) == (11, 12)
    typed = run("m : E_Mode := E_Mode#AUTO; k : INT;", "k := m;", extra=extra)
    assert (typed["m"], typed["k"]) == (10, 10)
