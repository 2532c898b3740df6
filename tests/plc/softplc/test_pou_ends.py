"""Every POU needs its END_ keyword: refused at the POU's name, whether the text ends
there or the next POU begins (both were accepted)."""

from __future__ import annotations

import pytest

from plc.softplc import StSyntaxError, compile_st

NEXT = "\nFUNCTION Other : INT\nOther := 1;\nEND_FUNCTION\n"


@pytest.mark.parametrize(
    ("head", "kind", "column"),
    [
        ("PROGRAM Main", "PROGRAM", 9),
        ("FUNCTION_BLOCK Fb", "FUNCTION_BLOCK", 16),
        ("FUNCTION Fn : INT", "FUNCTION", 10),
    ],
)
@pytest.mark.parametrize("after", ["", NEXT], ids=["end of file", "next POU"])
def test_a_pou_without_its_end_keyword_is_refused_at_its_name(head, kind, column, after):
    src = f"\n{head}\nVAR i : INT; END_VAR\ni := 1;\n{after}"
    with pytest.raises(StSyntaxError) as info:
        compile_st(src)
    name = head.split()[1]
    assert (info.value.line, info.value.column) == (2, column)
    assert info.value.message == f"{kind} {name} without END_{kind}"


def test_end_keywords_with_and_without_semicolons_compile():
    src = (
        "FUNCTION Fn : INT\nFn := 2;\nEND_FUNCTION;\n"
        "FUNCTION_BLOCK Fb\nVAR_OUTPUT q : INT; END_VAR\nq := Fn();\nEND_FUNCTION_BLOCK\n"
        "PROGRAM Main\nVAR b : Fb; i : INT; END_VAR\nb();\ni := b.q;\nEND_PROGRAM;\n"
    )
    prog = compile_st(src).instance("Main")
    prog.scan()
    assert prog["i"] == 2
