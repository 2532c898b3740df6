"""IEC 61131-3 forbids recursion: a POU that calls itself, directly or through others
(functions, FB instances, PROGRAMs), is refused at compile time at the
call that closes the cycle, on both backends (was "call nesting too deep" at run time on
the Python backend, a numba TypingError traceback on the compiled one)."""

from __future__ import annotations

import pytest

from plc.softplc import StTypeError, compile_st

MAIN = "PROGRAM Main\nVAR i : INT; END_VAR\ni := Fact(3);\nEND_PROGRAM\n"
CASES = {
    "direct": (
        "FUNCTION Fact : INT\nVAR_INPUT n : INT; END_VAR\n"
        "IF n > 1 THEN\n  Fact := n * Fact(n - 1);\nELSE\n  Fact := 1;\nEND_IF;\nEND_FUNCTION\n",
        (4, 15),
        "recursive call of Fact (Fact -> Fact)",
    ),
    "mutual": (
        "FUNCTION Fact : INT\nVAR_INPUT n : INT; END_VAR\nFact := Half(n);\nEND_FUNCTION\n"
        "FUNCTION Half : INT\nVAR_INPUT n : INT; END_VAR\nHalf := Fact(n - 1);\nEND_FUNCTION\n",
        (7, 9),
        "recursive call of Fact (Fact -> Half -> Fact)",
    ),
    "through an FB": (
        "FUNCTION_BLOCK Fb\nVAR_OUTPUT q : INT; END_VAR\nq := Fact(1);\nEND_FUNCTION_BLOCK\n"
        "FUNCTION Fact : INT\nVAR_INPUT n : INT; END_VAR\nVAR b : Fb; END_VAR\n"
        "b();\nFact := b.q;\nEND_FUNCTION\n",
        (8, 1),
        "recursive call of Fb (Fb -> Fact -> Fb)",
    ),
    "programs": (
        "PROGRAM Other\nVAR k : INT; END_VAR\nk := k + 1;\nIF k < 3 THEN\n  Main();\nEND_IF;\n"
        "END_PROGRAM\nFUNCTION Fact : INT\nVAR_INPUT n : INT; END_VAR\nOther();\nFact := n;\n"
        "END_FUNCTION\n",
        (10, 1),
        "recursive call of Other (Other -> Main -> Fact -> Other)",
    ),
}


@pytest.mark.parametrize("backend", ["python", "compiled"])
@pytest.mark.parametrize("case", list(CASES))
def test_recursion_is_refused_at_the_call(case, backend):
    pous, position, message = CASES[case]
    with pytest.raises(StTypeError) as info:
        compile_st(pous + MAIN, backend=backend)
    err = info.value
    assert ((err.line, err.column), err.message) == (position, f"{message}: IEC forbids recursion")


def test_a_call_chain_without_a_cycle_compiles():
    src = (
        "FUNCTION Half : INT\nVAR_INPUT n : INT; END_VAR\nHalf := n / 2;\nEND_FUNCTION\n"
        "FUNCTION Fact : INT\nVAR_INPUT n : INT; END_VAR\nFact := Half(n) * 2;\nEND_FUNCTION\n"
    )
    prog = compile_st(src + MAIN).instance("Main")
    prog.scan()
    assert prog["i"] == 2  # 3 / 2 * 2
