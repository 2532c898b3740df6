"""The names of IEC 61131-3's standard functions and function blocks, which no declaration
may take: identifiers are case-insensitive, so a variable ``rS`` is the bistable ``RS``, and a
strict compiler (or CODESYS, where ``LIMIT`` is an operator) rejects it."""

from __future__ import annotations

import re
from collections.abc import Iterator

from . import nodes as n
from .errors import StNameError
from .iectypes import ELEMENTARY

STANDARD_FUNCTIONS = frozenset((
    "ABS", "SQRT", "LN", "LOG", "EXP", "SIN", "COS", "TAN", "ASIN", "ACOS", "ATAN", "EXPT",
    "ADD", "SUB", "MUL", "DIV", "MOD", "MOVE", "SHL", "SHR", "ROL", "ROR", "AND", "OR", "XOR",
    "NOT", "SEL", "MAX", "MIN", "LIMIT", "MUX", "GT", "GE", "EQ", "LE", "LT", "NE", "LEN",
    "LEFT", "RIGHT", "MID", "CONCAT", "INSERT", "DELETE", "REPLACE", "FIND", "TRUNC",
))  # fmt: skip
STANDARD_FUNCTION_BLOCKS = frozenset(
    ("SR", "RS", "R_TRIG", "F_TRIG", "CTU", "CTD", "CTUD", "TP", "TON", "TOF")
)
_TYPES = "|".join(
    [*ELEMENTARY, "LTIME", "DATE", "TOD", "TIME_OF_DAY", "DT", "DATE_AND_TIME", "WSTRING", "BCD"]
)
_CONVERSION = re.compile(rf"^(?:(?:{_TYPES})_)?TO_(?:{_TYPES})$")  # INT_TO_REAL, TO_REAL


def standard_kind(name: str) -> str | None:
    """``"function"`` or ``"function block"`` if ``name`` (any case) is a standard one."""
    upper = name.upper()
    if upper in STANDARD_FUNCTION_BLOCKS:
        return "function block"
    if upper in STANDARD_FUNCTIONS or _CONVERSION.match(upper):
        return "function"
    return None


def check_declarations(items: list[n.Item]) -> None:
    """Refuse the first POU, type, enumeration value, variable or STRUCT field of ``items``
    named after a standard function or function block.

    Raises
    ------
    StNameError
        With the file, line and column of the declaration.
    """
    for name, pos in declared_names(items):
        kind = standard_kind(name)
        if kind is not None:
            raise StNameError(
                f"'{name}' is the standard {kind} {name.upper()} (names are case-insensitive):"
                " rename it",
                pos.file,
                pos.line,
                pos.column,
            )


def declared_names(items: list[n.Item]) -> Iterator[tuple[str, n.Pos]]:
    """Every name ``items`` declare, with where: POUs, types, enumeration values, variables
    and STRUCT fields."""
    for item in items:
        if isinstance(item, n.GlobalBlock):
            yield from ((d.name, d.pos) for d in item.decls)
            continue
        yield item.name, item.pos
        if isinstance(item, n.Pou):
            yield from ((d.name, d.pos) for d in item.decls)
        elif isinstance(item, n.StructDef):
            yield from ((f.name, f.pos) for f in item.fields)
        elif isinstance(item, n.EnumDef):
            yield from ((value, item.pos) for value, _ in item.values)
