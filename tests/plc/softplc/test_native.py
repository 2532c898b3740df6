"""The compiled backend's C build against its numba code and the Python backend.

The C is a translation of the numba module (``plc/softplc/native_codegen.py``); where the
machine has no C compiler, or a program holds what the translation does not take, the
numba code runs. Both ways must give the Python backend's values, counts and error sites.
The regulator's bit-identity on C is ``test_backends.py``'s (it runs on C wherever a
compiler exists); here: which engine runs, the fallbacks, and the translation's own
hard cases against values computed by hand.
"""

from __future__ import annotations

import numpy as np
import pytest

from plc.softplc import StError, compile_st, native
from plc.softplc.compile_cache import ENV_DIR
from plc.softplc.native_codegen import NotTranslatableError, Translator

needs_cc = pytest.mark.skipif(native.compiler() is None, reason="no C compiler on this machine")

ORDER = """VAR_GLOBAL
  c : INT;
END_VAR
FUNCTION Bump : INT
VAR_INPUT n : INT; END_VAR
c := c + n;
Bump := c;
END_FUNCTION

PROGRAM Main
VAR
  x : INT; y : INT; q : DINT; m : DINT;
  r : REAL; big : DINT := 16777217; k : INT; w : WORD := 16#F0F0;
END_VAR
c := 0;
x := c + Bump(5);
y := Bump(1) * 10 + c;
q := DINT#-7 / DINT#2;
m := DINT#-7 MOD DINT#2;
r := DINT_TO_REAL(big + 2);
FOR k := 10 TO 1 BY -3 DO
  c := c + 1;
END_FOR;
w := SHL(w, 4) OR SHR(w, 2);
END_PROGRAM
"""
NAMES = ["GVL.c", "x", "y", "q", "m", "r", "k", "w"]


def engine(project) -> str:
    """The engine running ``project``, and why not the C where it is not."""
    module = project._module
    return f"{project.engine}: {project.fallback or (module.why_numba if module else '')}"


def outcome(project, program: str, names: list[str], scans: int = 2) -> list:
    prog = project.instance(program)
    values = []
    for _ in range(scans):
        prog.scan()
        values.append([prog[n] for n in names] + [prog.last_scan_counts])
    return values


@needs_cc
def test_the_regulator_runs_in_c_where_there_is_a_compiler():
    project = compile_st("plc/st")
    assert project.engine == "C", engine(project)


@needs_cc
def test_evaluation_order_and_integer_semantics_are_pythons():
    """Python evaluates left to right; C's operands are unordered. ``Bump`` changes the
    global ``c`` as a side effect, so the order shows in the values."""
    c_project, py_project = compile_st(ORDER, backend="compiled"), compile_st(ORDER)
    assert c_project.engine == "C", engine(c_project)
    got, want = outcome(c_project, "Main", NAMES), outcome(py_project, "Main", NAMES)
    assert got == want
    first = got[0]
    # by hand: c=0; x = 0 + Bump(5) = 0 + 5; Bump(1) makes c 6: y = 6*10 + 6
    assert first[:3] == [6 + 4, 5, 66]  # and the FOR adds 4 (10, 7, 4, 1)
    assert first[3:5] == [-3, -1]  # IEC: truncated division, MOD with the dividend's sign
    assert first[5] == float(np.float32(16777219))  # REAL rounds it to 16777220
    assert first[6] == -2  # the FOR's variable after its last step: 1 - 3
    assert first[7] == ((0xF0F0 << 4) & 0xFFFF) | (0xF0F0 >> 2)


def test_without_a_compiler_the_numba_code_runs_and_agrees(monkeypatch):
    monkeypatch.setenv(native.ENV_NATIVE, "0")
    project = compile_st(ORDER, backend="compiled")
    assert project.engine == "numba", engine(project)
    assert outcome(project, "Main", NAMES) == outcome(compile_st(ORDER), "Main", NAMES)


def test_a_c_compiler_that_fails_leaves_the_numba_code_running(monkeypatch, tmp_path):
    monkeypatch.setenv(ENV_DIR, str(tmp_path))  # not the C build cached by another test
    monkeypatch.setenv("CC", "false")  # a "compiler" that exits 1
    project = compile_st(ORDER, backend="compiled")
    assert project.engine == "numba", engine(project)
    assert project._module.why_numba.startswith("C compile failed")
    assert outcome(project, "Main", NAMES) == outcome(compile_st(ORDER), "Main", NAMES)


NSW = "numba adds int64s with LLVM's nsw flag: an overflow is undefined, not wrapped"


@pytest.mark.parametrize(
    "flavour", ["C", pytest.param("numba", marks=pytest.mark.xfail(strict=True, reason=NSW))]
)
def test_an_lint_sum_past_64_bits_wraps_as_on_the_python_backend(flavour, monkeypatch):
    """-2**63 + -2**63 wraps to 0 in IEC's LINT and on the Python backend; numba's code gives
    -2**63 (LLVM may assume a signed add never overflows), the C (-fwrapv) gives 0."""
    if flavour == "numba":
        monkeypatch.setenv(native.ENV_NATIVE, "0")
    elif native.compiler() is None:
        pytest.skip("no C compiler on this machine")
    src = "PROGRAM Main\nVAR i : LINT; END_VAR\ni := LINT#-9223372036854775808 + i;\nEND_PROGRAM\n"
    project = compile_st(src, backend="compiled")
    assert project.engine == flavour, engine(project)
    got = outcome(project, "Main", ["i"])
    assert got == outcome(compile_st(src), "Main", ["i"])
    assert [scan[0] for scan in got] == [-(2**63), 0]  # -2**63, then -2**64 wrapped


@needs_cc
@pytest.mark.parametrize(
    ("body", "line", "what"),
    [
        ("i := 10 / d;", 4, "division by zero"),
        ("r := SQRT(-1.0 - r);", 4, "arithmetic fault (math domain error)"),
        ("r := EXP(1000.0 + r);", 4, "arithmetic fault (math range error)"),
        ("i := a[k];", 4, "index [5] outside the bounds [1..3] of array 'a'"),
    ],
)
def test_a_fault_in_c_names_the_line_and_the_message_of_the_python_backend(body, line, what):
    src = (
        "PROGRAM Main\nVAR i : INT; d : INT; r : REAL; k : INT := 5;"
        f" a : ARRAY[1..3] OF INT; END_VAR\n\n{body}\nEND_PROGRAM\n"
    )
    c_project = compile_st(src, backend="compiled")
    assert c_project.engine == "C", engine(c_project)
    errors = []
    for project in (c_project, compile_st(src)):
        with pytest.raises(StError) as err:
            project.instance("Main").scan()
        errors.append((type(err.value).__name__, err.value.line, err.value.message))
    assert errors[0] == errors[1]
    assert errors[0][1] == line and errors[0][2].startswith(what)


def test_the_translation_refuses_what_it_does_not_know():
    with pytest.raises(NotTranslatableError, match="print"):
        Translator("def P_main(F, K, B, s):\n    print(1)\n").units(1024, ["P_main"])
    with pytest.raises(NotTranslatableError, match="unchecked integer division"):
        Translator("def P_main(F, K, B, s):\n    K[s] = K[s] // 3\n").units(1024, ["P_main"])


@needs_cc
@pytest.mark.parametrize(
    ("a", "b", "c"), [(0, 10, 3), (10, 0, -3), (5, 5, 1), (-(2**62), 2**62, 2**61), (3, -3, -1)]
)
def test_a_loop_over_a_range_runs_as_often_as_pythons(a, b, c, tmp_path):
    """The C of a one-loop module against Python's own ``len(range(a, b, c))``."""
    module = tmp_path / "m.py"
    module.write_text(
        f"def P_main(F, K, B, s):\n    _t1 = range({a}, {b}, {c})\n    K[s] = len(_t1)\n"
        "    K[s + 1] = 0\n    for _t2 in _t1:\n        K[s + 1] += 1\n",
        encoding="utf-8",
    )
    library, why = native.build(module, ["P_main"])
    assert library is not None, why
    F, K, B = np.zeros(20), np.zeros(20, np.int64), np.zeros(20, np.bool_)
    native.scanner(library, "P_main", F, K, B, 16)()
    assert K[16] == K[17] == len(range(a, b, c))
