"""The Python API: paths, coercion on set, variables(), clock, instances, op counts."""

import numpy as np
import pytest

from plc.softplc import StError, StNameError, StTypeError, compile_st

SRC = """
TYPE ST_P : STRUCT x : REAL; n : INT; END_STRUCT END_TYPE
VAR_GLOBAL gIn : REAL; gFlag : BOOL; END_VAR
FUNCTION_BLOCK FB_In VAR_INPUT u : UINT; END_VAR VAR_OUTPUT y : UINT; END_VAR VAR tmp : INT; END_VAR
y := u;
END_FUNCTION_BLOCK
FUNCTION_BLOCK FB_Out VAR inner : FB_In; END_VAR VAR_OUTPUT z : LREAL; END_VAR
inner(u := 7);
END_FUNCTION_BLOCK
PROGRAM Main
VAR
  iCount : INT; r : REAL; l : LREAL; b : BOOL; t : TIME; ud : UDINT; p : ST_P;
  arr : ARRAY[-1..1] OF REAL; m : ARRAY[1..2, 1..2] OF DINT; fb : FB_Out; n : INT;
END_VAR
VAR_TEMP tt : INT; END_VAR
iCount := iCount + 1;
fb();
END_PROGRAM
"""


@pytest.fixture(scope="module")
def project():
    return compile_st(SRC)


def test_paths_read_and_write(project):
    prog = project.instance("Main", cycle_ms=50)
    prog["arr[-1]"] = 2.5
    prog["m[2,1]"] = 9
    prog["p.x"] = 1.25
    prog["fb.inner.u"] = 3
    prog["GVL.gIn"] = 0.5
    assert (prog["arr[-1]"], prog["m[2, 1]"], prog["P.X"], prog["fb.inner.u"]) == (2.5, 9, 1.25, 3)
    assert prog["gin"] == 0.5
    prog.scan()
    assert prog["fb.inner.y"] == 7 and prog["iCount"] == 1


def test_set_coerces_to_the_iec_type(project):
    prog = project.instance("Main")
    prog["r"] = 0.1
    assert prog["r"] == float(np.float32(0.1)) and type(prog["r"]) is float
    prog["l"] = 0.1
    assert prog["l"] == 0.1
    prog["b"] = 1
    assert prog["b"] is True
    prog["iCount"] = np.int16(-5)
    assert prog["iCount"] == -5 and type(prog["iCount"]) is int
    prog["r"] = 3
    assert type(prog["r"]) is float
    prog["t"] = 1500
    assert prog["t"] == 1500


@pytest.mark.parametrize(
    ("path", "value", "fragment"),
    [
        ("iCount", 40000, "INT"),
        ("iCount", 1.5, "not an integer"),
        ("ud", -1, "UDINT"),
        ("b", 2, "BOOL"),
        ("r", "x", "not a number"),
        ("p", 1, "not a scalar"),
    ],
)
def test_set_rejects_bad_values(project, path, value, fragment):
    prog = project.instance("Main")
    with pytest.raises(StTypeError) as info:
        prog[path] = value
    assert fragment in str(info.value) and path in str(info.value)


@pytest.mark.parametrize(
    "path", ["nothing", "p.q", "arr[2]", "m[1]", "fb.zz", "tt", "GVL.nope", "a..b"]
)
def test_unknown_paths(project, path):
    prog = project.instance("Main")
    with pytest.raises(StNameError) as info:
        prog[path]
    assert path in str(info.value)
    assert isinstance(info.value, StError)


def test_instances_are_independent(project):
    a, b = project.instance("Main"), project.instance("Main")
    a["gIn"] = 1.0
    a.scan()
    a.scan()
    b.scan()
    assert (a["iCount"], b["iCount"], a["gIn"], b["gIn"]) == (2, 1, 1.0, 0.0)


def test_variables_lists_every_scalar_with_its_type(project):
    v = project.variables("Main")
    assert v["GVL.gIn"] == "REAL" and v["GVL.gFlag"] == "BOOL"
    assert v["iCount"] == "INT" and v["t"] == "TIME" and v["ud"] == "UDINT" and v["l"] == "LREAL"
    assert v["p.x"] == "REAL" and v["p.n"] == "INT"
    assert [k for k in v if k.startswith("arr")] == ["arr[-1]", "arr[0]", "arr[1]"]
    assert v["m[2,2]"] == "DINT"
    assert v["fb.inner.u"] == "UINT" and v["fb.z"] == "LREAL"
    assert "tt" not in v and "fb.inner.tmp" in v


def test_clock_advances_before_each_scan(project):
    prog = project.instance("Main", cycle_ms=20)
    assert prog.time_ms == 0
    prog.scan()
    assert prog.time_ms == 20
    prog.scan(now_ms=500)
    prog.scan()
    assert prog.time_ms == 520


def test_unknown_program(project):
    with pytest.raises(StNameError, match="Nope"):
        project.instance("Nope")


LOOP = """
PROGRAM Main
VAR i : INT; x : REAL; k : DINT; b : BOOL; n : INT := {n}; END_VAR
FOR i := 1 TO n DO
    x := x * 0.5 + 1.0;
    k := k + 1;
    b := NOT b;
END_FOR
END_PROGRAM
"""


def test_op_counts_grow_exactly_with_loop_iterations():
    counts = {}
    for n in (10, 20, 30):
        prog = compile_st(LOOP.format(n=n)).instance("Main")
        prog.scan()
        counts[n] = prog.last_scan_ops
    for cat in ("binary", "word", "float"):
        step = counts[20][cat] - counts[10][cat]
        assert counts[30][cat] - counts[20][cat] == step
    # per iteration: 2 REAL ops + REAL store; 1 DINT add + store + loop overhead 2; NOT + store
    assert counts[20]["float"] - counts[10]["float"] == 10 * 3
    assert counts[20]["word"] - counts[10]["word"] == 10 * 4
    assert counts[20]["binary"] - counts[10]["binary"] == 10 * 2


def test_op_counts_follow_the_branch_taken():
    src = (
        "PROGRAM Main VAR c : BOOL; x : REAL; END_VAR"
        " IF c THEN x := x + 1.0; x := x * 2.0; END_IF END_PROGRAM"
    )
    prog = compile_st(src).instance("Main")
    prog.scan()
    off = prog.last_scan_ops
    prog["c"] = True
    prog.scan()
    on = prog.last_scan_ops
    assert on["float"] - off["float"] == 4 and on["binary"] == off["binary"]
