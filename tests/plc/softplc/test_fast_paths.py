"""The fast paths of the generated code and of tagged I/O give the plain semantics.

Inline float32 rounding against NumPy's float32; unchecked FOR-loop indices against
hand-computed sums and the bounds error; operation counts hoisted out of loops and
branches against the counting rules; inline MIN/MAX/LIMIT against Python's builtins;
tagged writes against NumPy and against item assignment on the instance.
"""

import math
import warnings

import numpy as np
import pytest

from plc.softplc import StRuntimeError, StTypeError, compile_st
from plc.softplc.runtime import f32, f32_code
from plc.softplc.tagged import TaggedProgram
from plc.tags import FROM_PLC, TO_PLC, Tag

from .conftest import program, run

FLT_MAX = float(np.finfo(np.float32).max)
TINY = 2.0**-126


def _same(a: float, b: float) -> bool:
    """Equal to the bit but for NaN payloads: the sign of a zero counts."""
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a == b and math.copysign(1, a) == math.copysign(1, b)


def _numpy_f32(x: float) -> float:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return float(np.float32(x))


def _edge_values() -> list[float]:
    rng = np.random.default_rng(5)
    values = [0.0, -0.0, math.inf, -math.inf, math.nan, 1e300, 5e-324, 2.0**-150, 2.0**-149]
    for base in (TINY, FLT_MAX, 2.0**-149, 2.0**128, 1.0):
        for k in range(-300, 300):
            values += [base * (1 + k * 2.0**e) for e in (-60, -26, -24)]
    values += list(rng.standard_normal(20000) * 10.0 ** rng.uniform(-48, 42, 20000))
    return values + [-v for v in values]


def test_inline_rounding_is_float32_rounding():
    rnd = eval("lambda x: " + f32_code("x"), {"_f32": f32})
    for x in _edge_values():
        assert _same(rnd(x), _numpy_f32(x)), x.hex()


def test_sums_of_reals_round_with_the_large_side_checked_only():
    rng = np.random.default_rng(9)
    bits = rng.integers(0, 2**32, (2, 50000), dtype=np.uint64).astype(np.uint32)
    a, b = bits.view(np.float32)
    near = (a.view(np.uint32) + np.uint32(1)).view(np.float32)  # differences go subnormal
    add = eval("lambda a, b: " + f32_code("a + b", small_exact=True), {"_f32": f32})
    sub = eval("lambda a, b: " + f32_code("a - b", small_exact=True), {"_f32": f32})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for y in (b, near):
            sums, diffs = (a + y).tolist(), (a - y).tolist()
            for x, yy, s, d in zip(a.tolist(), y.tolist(), sums, diffs, strict=True):
                assert _same(add(x, yy), s) and _same(sub(x, yy), d)


# ---- FOR loops: unchecked indices ------------------------------------------------

INTERP = """
FUNCTION FC_Sum : REAL
VAR_INPUT n : INT; END_VAR
VAR_IN_OUT xs : ARRAY[1..20] OF REAL; END_VAR
VAR k : INT; END_VAR
FOR k := 2 TO n DO
    FC_Sum := FC_Sum + xs[k - 1] * xs[k];
END_FOR
END_FUNCTION
"""


def test_loop_with_a_variable_bound_sums_like_by_hand_and_still_checks():
    decls = "a : ARRAY[1..20] OF REAL; n : INT; s : REAL; k : INT;"
    body = "FOR k := 1 TO 20 DO a[k] := INT_TO_REAL(k); END_FOR s := FC_Sum(n := n, xs := a);"
    prog = program(decls, body, INTERP)
    prog["n"] = 20
    prog.scan()
    assert prog["s"] == sum(k * (k - 1) for k in range(2, 21))
    prog["n"] = 21
    with pytest.raises(StRuntimeError, match=r"index \[21\] outside the bounds \[1\.\.20\]"):
        prog.scan()


def test_nested_loops_fill_a_matrix_and_leave_the_variables_past_the_end():
    prog = run(
        "m : ARRAY[1..3, 1..4] OF DINT; i : INT; j : INT;",
        "FOR i := 1 TO 3 DO FOR j := 1 TO 4 DO m[i, j] := i * 10 + j; END_FOR END_FOR",
    )
    assert [prog[f"m[{i},{j}]"] for i in (1, 3) for j in (1, 4)] == [11, 14, 31, 34]
    assert (prog["i"], prog["j"]) == (4, 5)


def test_a_body_assigning_its_variable_keeps_the_checked_loop():
    prog = run(
        "a : ARRAY[1..5] OF INT; k : INT;", "FOR k := 1 TO 5 DO a[k] := k; k := k + 1; END_FOR"
    )
    assert [prog[f"a[{i}]"] for i in range(1, 6)] == [1, 2, 3, 4, 5] and prog["k"] == 6
    with pytest.raises(StRuntimeError, match="outside the bounds"):
        run("a : ARRAY[1..5] OF INT; k : INT;", "FOR k := 1 TO 5 DO a[k + 1] := k; k := k; END_FOR")


# ---- operation counts ------------------------------------------------------------


def _ops(decls: str, body: str, extra: str = "", **values) -> dict[str, int]:
    prog = program(decls, body, extra)
    for name, value in values.items():
        prog[name] = value
    prog.scan()
    return prog.last_scan_ops


LOOP = "x : REAL; i : INT; n : INT; m : INT;"


@pytest.mark.parametrize("stop", ["10", "n"])
def test_each_iteration_up_to_an_exit_counts_once(stop):
    # per iteration: x + 1.0 and its store (2 float), i = m (1 word) and loop overhead (2 word)
    body = f"FOR i := 1 TO {stop} DO x := x + 1.0; IF i = m THEN EXIT; END_IF END_FOR"
    counts = [_ops(LOOP, body, n=10, m=m) for m in (3, 4, 20)]
    assert counts[1]["float"] - counts[0]["float"] == 2
    assert counts[1]["word"] - counts[0]["word"] == 3
    assert counts[2]["float"] - counts[0]["float"] == 2 * 7  # all ten iterations


def test_a_return_inside_a_loop_counts_the_iterations_done():
    extra = """
FUNCTION FC_First : INT
VAR_INPUT m : INT; END_VAR
VAR i : INT; r : REAL; END_VAR
FOR i := 1 TO 100 DO r := r + 1.0; IF i = m THEN FC_First := i; RETURN; END_IF END_FOR
END_FUNCTION
"""
    counts = [_ops("k : INT; m : INT;", "k := FC_First(m := m);", extra, m=m) for m in (5, 9)]
    assert counts[1]["float"] - counts[0]["float"] == 4 * 2
    assert counts[1]["word"] - counts[0]["word"] == 4 * 3


def test_a_jump_before_a_branch_keeps_its_operations_uncounted():
    decls = "c : BOOL; d : BOOL; x : REAL; y : REAL;"
    body = "IF c THEN RETURN; END_IF IF d THEN x := x + 1.0; ELSE y := y + 1.0; END_IF"
    assert _ops(decls, body, c=True, d=True)["float"] == 0
    assert _ops(decls, body, c=False, d=False)["float"] == 2


def test_a_jump_before_a_constant_loop_keeps_its_iterations_uncounted():
    decls = "c : BOOL; x : REAL; i : INT;"
    body = "IF c THEN RETURN; END_IF FOR i := 1 TO 3 DO x := x + 1.0; END_FOR"
    assert _ops(decls, body, c=True)["float"] == 0
    assert _ops(decls, body, c=False)["float"] == 3 * 2


def test_branches_with_different_counts_count_their_own():
    decls = "d : BOOL; x : REAL; y : REAL;"
    body = "IF d THEN x := x + 1.0; ELSE x := x * 2.0; y := y + 1.0; END_IF"
    assert _ops(decls, body, d=True)["float"] == 2
    assert _ops(decls, body, d=False)["float"] == 4


# ---- MIN, MAX, LIMIT inline ------------------------------------------------------


@pytest.mark.parametrize(
    ("a", "b"), [(0.0, -0.0), (-0.0, 0.0), (math.nan, 1.0), (1.0, math.nan), (2.5, -3.0)]
)
def test_min_max_limit_pick_like_the_builtins(a, b):
    prog = run(
        "a : LREAL; b : LREAL; lo : LREAL; hi : LREAL; l : LREAL; lim : LREAL;",
        "lo := MIN(a, b, 1.0); hi := MAX(a, b); l := LIMIT(a, b, 2.0); lim := LIMIT(b, a, 1.0);",
    )
    prog["a"], prog["b"] = a, b
    prog.scan()
    assert _same(prog["lo"], min(a, b, 1.0)) and _same(prog["hi"], max(a, b))
    assert _same(prog["l"], min(max(b, a), 2.0)) and _same(prog["lim"], min(max(a, b), 1.0))


def test_min_of_integers_keeps_the_type_and_value():
    prog = run("i : INT := -7; j : INT := 3; k : INT;", "k := MIN(j, i, 5) + MAX(i, j);")
    assert prog["k"] == -4


# ---- tagged writes -----------------------------------------------------------------

SRC = """
TYPE E_Mode : (OFF := 0, ON := 1); END_TYPE
VAR_GLOBAL rIn : REAL; xIn : BOOL; iIn : INT; eIn : E_Mode; udIn : UDINT; END_VAR
PROGRAM Main
VAR rLocal : REAL; rOut : REAL; END_VAR
rOut := rLocal;
END_PROGRAM
"""


def _tag(name: str, iec: str, direction: str = TO_PLC) -> Tag:
    return Tag(name, iec, direction, "", 0, "", None, None)


TAGS = [
    _tag("GVL.rIn", "REAL"),
    _tag("GVL.xIn", "BOOL"),
    _tag("GVL.iIn", "INT"),
    _tag("GVL.eIn", "INT"),
    _tag("GVL.udIn", "UDINT"),
    _tag("rLocal", "REAL"),
    _tag("rOut", "REAL", FROM_PLC),
]


@pytest.fixture(scope="module")
def project():
    return compile_st(SRC)


def test_tagged_real_writes_round_like_numpy(project):
    prog = TaggedProgram(project.instance("Main"), TAGS)
    for x in _edge_values()[::7]:
        prog.write({"GVL.rIn": x, "rLocal": x})
        assert _same(prog.instance["GVL.rIn"], _numpy_f32(x))
        assert _same(prog.instance["rLocal"], _numpy_f32(x))
    prog.write({"rLocal": 0.1})
    prog.instance.scan()
    assert prog.read() == {"rOut": float(np.float32(0.1))}


def test_tagged_writes_convert_like_item_assignment(project):
    prog = TaggedProgram(project.instance("Main"), TAGS)
    prog.write({"GVL.xIn": np.float64(2.0), "GVL.iIn": -3.5, "GVL.eIn": 1.0, "GVL.udIn": 7.6})
    inst = prog.instance
    assert inst["GVL.xIn"] is True and type(inst["GVL.iIn"]) is int
    assert (inst["GVL.iIn"], inst["GVL.eIn"], inst["GVL.udIn"]) == (-4, 1, 8)
    with pytest.raises(StTypeError, match="outside its range"):
        prog.write({"GVL.iIn": 40000.0})
    with pytest.raises(StTypeError, match="not one of its values"):
        prog.write({"GVL.eIn": 2.0})


@pytest.mark.parametrize("backend", ["python", "compiled"])
def test_tagged_frame_writes_convert_like_item_assignment(backend):
    """A frame's integers round half to even and are range-checked as one by one; the
    compiled backend's stores them in one call up to the first it leaves to that path."""
    prog = TaggedProgram(compile_st(SRC, backend=backend).instance("Main"), TAGS)
    slot = prog.layout.input_slot
    frame = prog.layout.input_frame()
    for name, value in {"GVL.iIn": -3.5, "GVL.eIn": 1.0, "GVL.udIn": 2.5, "GVL.xIn": 2.0}.items():
        frame[slot[name]] = value
    prog.write_frame(frame)
    inst = prog.instance
    assert (inst["GVL.iIn"], inst["GVL.eIn"], inst["GVL.udIn"], inst["GVL.xIn"]) == (-4, 1, 2, True)
    assert type(inst["GVL.udIn"]) is int
    frame[slot["GVL.udIn"]] = 4294967295.4
    prog.write_frame(frame)
    assert inst["GVL.udIn"] == 4294967295
    for value, error in ((5e9, StTypeError), (math.nan, ValueError), (-0.6, StTypeError)):
        frame[slot["GVL.iIn"]] = 12.0
        frame[slot["GVL.udIn"]] = value
        with pytest.raises(error):
            prog.write_frame(frame)
        assert inst["GVL.iIn"] == 12  # the integer before it is stored
    frame[slot["GVL.udIn"]] = 1.0
    frame[slot["GVL.eIn"]] = 2.0
    with pytest.raises(StTypeError, match="not one of its values"):
        prog.write_frame(frame)


@pytest.mark.parametrize("backend", ["python", "compiled"])
def test_a_scan_between_frames_is_a_write_a_scan_and_a_read(backend):
    tags = [tag for tag in TAGS if tag.tag != "GVL.eIn"]  # no enum: on C, in one call
    prog = TaggedProgram(compile_st(SRC, backend=backend).instance("Main"), tags)
    slot, inst = prog.layout.input_slot, prog.instance
    frame = prog.layout.input_frame()
    frame[slot["rLocal"]] = 0.1
    frame[slot["GVL.udIn"]] = 7.5
    out = prog.scan_frame(frame, 50)
    assert out[prog.layout.output_slot["rOut"]] == float(np.float32(0.1))
    assert (inst["GVL.udIn"], inst.time_ms) == (8, 50)
    frame[slot["rLocal"]] = 0.2
    out = prog.scan_frame(None, 100)  # no frame: the image as it stands
    assert out[prog.layout.output_slot["rOut"]] == float(np.float32(0.1))
    frame[slot["GVL.iIn"]] = -2.0
    frame[slot["GVL.udIn"]] = 4294967296.0  # the general way, from this integer on
    with pytest.raises(StTypeError, match="outside its range"):
        prog.scan_frame(frame, 150)
    assert (inst["GVL.iIn"], inst["rLocal"]) == (-2, float(np.float32(0.2)))


# ---- FB and PROGRAM member state across RETURN, faults, instances and aliasing paths ---
_COUNTER = """
FUNCTION_BLOCK FB_Count
VAR_INPUT xStop : BOOL; iDiv : INT; END_VAR
VAR_OUTPUT iN : INT; END_VAR
VAR iHidden : INT; END_VAR
iHidden := iHidden + 10;
iN := iN + 1;
IF xStop THEN
    RETURN;
END_IF
iN := iN + 100 / iDiv;
END_FUNCTION_BLOCK
"""


def test_members_written_before_a_return_are_stored_back():
    prog = run("fb : FB_Count; n : INT; h : INT;",
               "fb(xStop := TRUE, iDiv := 1, iN => n);", _COUNTER, scans=3)  # fmt: skip
    assert prog["n"] == 3  # 1 per scan: each RETURN stored iN
    assert prog["fb.iN"] == 3


def test_two_instances_of_one_fb_keep_their_own_state():
    prog = run("a : FB_Count; b : FB_Count; na : INT; nb : INT;",
               "a(xStop := FALSE, iDiv := 50, iN => na); b(xStop := TRUE, iDiv := 1, iN => nb);"
               "b(xStop := TRUE, iDiv := 1, iN => nb);",
               _COUNTER, scans=2)  # fmt: skip
    assert (prog["na"], prog["nb"]) == (2 * (1 + 2), 4)  # a: +1 +100/50 per scan; b: +1 twice


def test_a_fault_leaves_the_members_written_before_it():
    prog = program("fb : FB_Count;", "fb(xStop := FALSE, iDiv := 0);", _COUNTER)
    with pytest.raises(StRuntimeError, match="division by zero in FUNCTION_BLOCK FB_Count") as exc:
        prog.scan()
    assert exc.value.line == 11  # the line of 100 / iDiv
    assert (prog["fb.iN"], prog["fb.iHidden"]) == (1, 10)


def test_inputs_written_between_scans_are_seen_by_the_next_body():
    prog = program("fb : FB_Count; d : INT := 4; n : INT;",
                   "fb(xStop := FALSE, iDiv := d, iN => n);", _COUNTER)  # fmt: skip
    prog.scan()
    prog["fb.iN"] = 1000  # between scans, from outside
    prog["d"] = 25
    prog.scan()
    assert prog["n"] == 1000 + 1 + 4


def test_the_running_program_named_by_its_own_name_is_the_same_variable():
    prog = run("k : INT; m : INT;", "k := k + 1; Main.k := Main.k + 10; m := k;", scans=2)
    assert (prog["k"], prog["m"]) == (22, 22)


def test_members_of_an_fb_reachable_from_a_gvl_stay_on_the_instance(tmp_path):
    (tmp_path / "GVL.st").write_text("VAR_GLOBAL\n  fb : FB_Peek;\nEND_VAR\n")
    (tmp_path / "FB_Peek.st").write_text(
        "FUNCTION_BLOCK FB_Peek\nVAR_OUTPUT q : INT; END_VAR\n"
        "q := 5;\nq := FC_Read() + 1;\nEND_FUNCTION_BLOCK\n"
        "FUNCTION FC_Read : INT\nFC_Read := GVL.fb.q;\nEND_FUNCTION\n"
    )
    (tmp_path / "Main.st").write_text(
        "PROGRAM Main\nVAR n : INT; END_VAR\nGVL.fb(q => n);\nEND_PROGRAM\n"
    )
    prog = compile_st(tmp_path).instance("Main")
    prog.scan()
    assert prog["n"] == 6  # FC_Read saw q = 5 written by the running body
