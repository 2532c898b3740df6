"""Limits on the size of ST sources, and long constructs compiled without deep recursion.

Every limit is checked one past it and refused at file:line with a short message; a CASE
or ELSIF chain far longer than any real program compiles and runs (was a RecursionError
of Python's compile without an ST position).
"""

from __future__ import annotations

import pytest

from plc.softplc import StError, StSyntaxError, compile_st
from plc.softplc.source import MAX_NAME, MAX_SOURCE, MAX_STRING

from .conftest import program


def main(decls: str, body: str) -> str:
    return f"PROGRAM Main\nVAR\n{decls}\nEND_VAR\n{body}\nEND_PROGRAM\n"


def refused(src: str) -> StError:
    with pytest.raises(StError) as info:
        compile_st(src)
    err = info.value
    assert len(str(err)) < 200, str(err)[:300]
    return err


def test_a_string_literal_at_its_limit_compiles_and_one_past_is_refused():
    prog = program(f"s : STRING({MAX_STRING});", f"s := '{'a' * MAX_STRING}';")
    prog.scan()
    assert len(prog["s"]) == MAX_STRING
    err = refused(main("s : STRING;", "s := '" + "a" * (MAX_STRING + 1) + "';"))
    assert isinstance(err, StSyntaxError) and (err.line, err.column) == (5, 6)
    assert err.message == f"string literal longer than {MAX_STRING} characters"


@pytest.mark.parametrize(
    ("body", "column"),
    [
        ("i := " + "9" * (MAX_NAME + 1) + ";", 6),
        ("i := DINT#" + "1" * MAX_NAME + ";", 6),
        ("i := " + "a" * (MAX_NAME + 1) + ";", 6),
        ("i := 1; i := INT#1" + ".1" * MAX_NAME + ";", 14),
    ],
    ids=["number", "typed", "name", "dotted"],
)
def test_a_name_or_number_past_its_limit_is_refused(body, column):
    err = refused(main("i : DINT;", body))
    assert isinstance(err, StSyntaxError) and (err.line, err.column) == (5, column)
    assert err.message == f"name or literal longer than {MAX_NAME} characters"


def test_a_name_at_its_limit_compiles():
    name = "a" * MAX_NAME
    prog = program(f"{name} : DINT;", f"{name} := 7;")
    prog.scan()
    assert prog[name] == 7


def test_a_source_past_its_size_is_refused_at_its_first_line(tmp_path):
    text = main("i : DINT;", "i := 1;\n" * (MAX_SOURCE // 8 + 1))
    assert len(text) > MAX_SOURCE
    err = refused(text)
    assert (err.file, err.line) == ("<string>", 1)
    assert err.message == f"source longer than {MAX_SOURCE} characters"
    path = tmp_path / "Big.st"
    path.write_text(text)
    err = refused(str(path))
    assert (err.file, err.line) == (str(path), 1)


def test_a_case_of_thousands_of_labels_compiles_and_runs():
    n = 3000
    prog = program(
        "i : INT; k : INT;",
        "CASE i OF\n"
        + "".join(f"{v}: k := {v + 1};\n" for v in range(n))
        + "ELSE k := -1;\nEND_CASE;",
    )
    for i in (0, 1, n // 2, n - 1, n):
        prog["i"] = i
        prog.scan()
        assert prog["k"] == (i + 1 if i < n else -1)


def test_an_elsif_chain_of_thousands_compiles_and_runs():
    n = 3000
    prog = program(
        "i : INT; k : INT;",
        "IF i = 0 THEN k := 1;\n"
        + "".join(f"ELSIF i = {v} THEN k := {v + 1};\n" for v in range(1, n))
        + "ELSE k := -1;\nEND_IF;",
    )
    for i in (0, 1, n // 2, n - 1, n):
        prog["i"] = i
        prog.scan()
        assert prog["k"] == (i + 1 if i < n else -1)


def test_a_long_operator_chain_is_refused_past_the_nesting_depth():
    err = refused(main("i : DINT;", "i := i" + " + i" * 5000 + ";"))
    assert isinstance(err, StSyntaxError) and err.line == 5
    assert err.message.startswith("nested too deeply")
