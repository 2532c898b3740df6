"""``hil-bench plc check``: the constructs of an ST project that IEC compilers read differently.

Working on the parsed AST (no type resolution), it warns, with file:line:column, of

- an untyped real literal (``0.5``) in a calculation, a comparison or a standard numeric
  function: CODESYS computes it in LREAL, a strict IEC compiler in the other operand's type
  (see :mod:`.dialects`);
- a global variable used inside a FUNCTION (not every compiler lets a function see one);
- an array of function block instances;
- an array type written out (not named by a ``TYPE``) on a POU's interface: its inputs,
  outputs, in-outs or function result;
- a declaration named after a standard function or function block (the compiler refuses
  those too).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from . import nodes as n
from .parser import parse_source
from .source import load_sources
from .standard_names import (
    STANDARD_FUNCTION_BLOCKS,
    STANDARD_FUNCTIONS,
    declared_names,
    standard_kind,
)
from .symbols import key

_CALC_OPS = frozenset(("+", "-", "*", "/", "**", "=", "<>", "<", ">", "<=", ">="))
_NUMERIC_FUNCTIONS = frozenset(STANDARD_FUNCTIONS - {"AND", "OR", "XOR", "NOT", "MOVE"})
_INTERFACE = ("VAR_INPUT", "VAR_OUTPUT", "VAR_IN_OUT")


@dataclass(frozen=True)
class Finding:
    """One finding: where, and what."""

    pos: n.Pos
    message: str

    def __str__(self) -> str:
        return f"{self.pos.file}:{self.pos.line}:{self.pos.column}: warning: {self.message}"


def check_items(items: list[n.Item]) -> list[Finding]:
    """The warnings for the AST items of a project, in source order."""
    fbs = {key(i.name) for i in items if isinstance(i, n.Pou) and i.kind == "FUNCTION_BLOCK"}
    fbs |= {key(name) for name in STANDARD_FUNCTION_BLOCKS}
    globals_ = {key(d.name) for i in items if isinstance(i, n.GlobalBlock) for d in i.decls}
    gvls = {key(i.gvl) for i in items if isinstance(i, n.GlobalBlock)}
    found: list[Finding] = []
    for item in items:
        if isinstance(item, n.Pou):
            found += _pou(item, fbs, globals_, gvls)
        elif isinstance(item, n.StructDef):
            found += _decls(item.fields, fbs)
        elif isinstance(item, n.GlobalBlock):
            found += _decls(item.decls, fbs)
        _named(found, item)
    return sorted(found, key=lambda w: (w.pos.file, w.pos.line, w.pos.column))


def check_project(spec: str | Path) -> list[Finding]:
    """The warnings for the ST (or PLCopen XML) at ``spec``; raises StError on bad sources."""
    return check_items([i for src in load_sources(spec) for i in parse_source(src)])


def _named(found: list[Finding], item: n.Item) -> None:
    for name, pos in declared_names([item]):
        kind = standard_kind(name)
        if kind is not None:
            found.append(Finding(pos, f"'{name}' is the standard {kind} {name.upper()}"))


def _pou(pou: n.Pou, fbs: set[str], globals_: set[str], gvls: set[str]) -> list[Finding]:
    found = _decls(pou.decls, fbs)
    for d in pou.decls:
        if d.kind in _INTERFACE and isinstance(d.type, n.ArrayType):
            found.append(
                Finding(
                    d.pos,
                    f"{d.kind} '{d.name}' of {pou.name} has an unnamed array type:"
                    " declare it with TYPE ... END_TYPE",
                )
            )
    if isinstance(pou.return_type, n.ArrayType):
        found.append(Finding(pou.pos, f"{pou.name} returns an unnamed array type"))
    for d in pou.decls:
        if d.init is not None:
            found += _literals(d.init)
    for node in _walk(pou.body):
        found += _literal_operands(node)
    if pou.kind == "FUNCTION":
        own = {key(d.name) for d in pou.decls} | {key(pou.name)}
        for node in _walk(pou.body):
            name = key(node.name) if isinstance(node, n.Name) else None
            if name is not None and name not in own and (name in gvls or name in globals_):
                found.append(
                    Finding(
                        node.pos,
                        f"FUNCTION {pou.name} uses the global '{node.name}': pass it as an input",
                    )
                )
    return found


def _decls(decls: list[n.VarDecl], fbs: set[str]) -> list[Finding]:
    found = []
    for d in decls:
        element = d.type
        while isinstance(element, n.ArrayType):
            element = element.element
        if element is not d.type and isinstance(element, n.NamedType) and key(element.name) in fbs:
            found.append(
                Finding(
                    d.pos,
                    f"'{d.name}' is an array of {element.name} instances:"
                    " declare one instance each",
                )
            )
    return found


def _literals(init: object) -> list[Finding]:
    """Literals used in calculations inside an initializer."""
    return [w for node in _walk(init) for w in _literal_operands(node)]


def _literal_operands(node: object) -> list[Finding]:
    if isinstance(node, n.Binary) and node.op in _CALC_OPS:
        operands = [node.left, node.right]
        where = f"operator {node.op}"
    elif isinstance(node, n.Call) and node.func.upper() in _NUMERIC_FUNCTIONS:
        operands = [a.value for a in node.args]
        where = f"{node.func.upper()}"
    else:
        return []
    found = []
    for operand in operands:
        literal = _untyped_real(operand)
        if literal is not None:
            text = repr(literal.value)
            found.append(
                Finding(
                    literal.pos,
                    f"untyped real literal {text} in a REAL expression"
                    f" ({where}): write REAL#{text} or a named REAL constant",
                )
            )
    return found


def _untyped_real(e: object) -> n.Literal | None:
    while isinstance(e, n.Unary) and e.op in ("-", "+"):
        e = e.operand
    if isinstance(e, n.Literal) and e.kind == "real" and e.type_name is None:
        return e
    return None


def _walk(obj: object) -> Iterator[object]:
    """Every AST node inside ``obj`` (a node, or lists and tuples of them), ``obj`` first."""
    stack = [obj]
    while stack:
        node = stack.pop()
        if isinstance(node, (list, tuple)):
            stack.extend(reversed(node))
        elif dataclasses.is_dataclass(node) and not isinstance(node, n.Pos):
            yield node
            stack.extend(reversed([getattr(node, f.name) for f in dataclasses.fields(node)]))
