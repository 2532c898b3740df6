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

For the ``iec`` dialect (a strict IEC compiler such as MATIEC) it also warns of what CODESYS,
the AC500's compiler, accepts and a strict one refuses, reading declared types from the
parsed declarations (:mod:`.declared_types`):

- an enumeration with values or a base type (``(A := 0, B := 1) INT``);
- a qualified enumeration value (``E.A``; strict IEC writes ``E#A``), an ordering comparison
  of enumerations, and an enumeration converted to or from an integer (``TO_INT(e)``, or
  implicitly: an assignment, an argument, an initial value, ``=`` or ``<>``);
- an array of one named type given one of an unnamed or another named type (strict IEC
  types are nominal, CODESYS compares shapes);
- a global used by a PROGRAM or FUNCTION_BLOCK, which declares no ``VAR_EXTERNAL`` (the
  soft-PLC, like CODESYS, has none): once per POU and global, at its first use (a FUNCTION's
  globals are warned of in both dialects).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from . import nodes as n
from .declared_types import Declarations, conversion_target
from .dialects import DEFAULT_DIALECT, check_dialect
from .expressions import describe
from .parser import parse_source
from .source import load_sources
from .standard_names import (
    STANDARD_FUNCTION_BLOCKS,
    STANDARD_FUNCTIONS,
    declared_names,
    standard_kind,
)
from .symbols import IN_KINDS, key

_CALC_OPS = frozenset(("+", "-", "*", "/", "**", "=", "<>", "<", ">", "<=", ">="))
_NUMERIC_FUNCTIONS = frozenset(STANDARD_FUNCTIONS - {"AND", "OR", "XOR", "NOT", "MOVE"})
_INTERFACE = ("VAR_INPUT", "VAR_OUTPUT", "VAR_IN_OUT")
_ORDERING = frozenset(("<", ">", "<=", ">="))
_STRICT = "strict IEC (MATIEC)"
_NO_CONVERSION = f"{_STRICT} converts no enumeration"


@dataclass(frozen=True)
class Finding:
    """One finding: where, and what."""

    pos: n.Pos
    message: str

    def __str__(self) -> str:
        return f"{self.pos.file}:{self.pos.line}:{self.pos.column}: warning: {self.message}"


def check_items(items: list[n.Item], dialect: str = DEFAULT_DIALECT) -> list[Finding]:
    """The warnings for the AST items of a project, in source order.

    Parameters
    ----------
    items
        The AST items of every source of the project.
    dialect
        ``codesys`` or ``iec`` (:mod:`.dialects`); ``iec`` adds what a strict IEC compiler
        refuses and CODESYS accepts.
    """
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
    if check_dialect(dialect) == "iec":
        found += _strict(items, Declarations(items))
    return sorted(found, key=lambda w: (w.pos.file, w.pos.line, w.pos.column))


def check_project(spec: str | Path, dialect: str = DEFAULT_DIALECT) -> list[Finding]:
    """The warnings for the ST (or PLCopen XML) at ``spec`` in ``dialect``; raises StError on
    bad sources."""
    return check_items([i for src in load_sources(spec) for i in parse_source(src)], dialect)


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


# ---- what a strict IEC compiler refuses (the iec dialect) ------------------------


def _strict(items: list[n.Item], decls: Declarations) -> list[Finding]:
    """The iec dialect's warnings: enumeration forms and uses, nominal array types and
    globals without ``VAR_EXTERNAL``."""
    found: list[Finding] = []
    for item in items:
        pou = item if isinstance(item, n.Pou) else None
        if isinstance(item, n.EnumDef):
            found += _enum_form(item)
        for node in _walk(item):
            found += _enum_use(node, pou, decls)
            for where, dst, given, src, pos in _stores(node, pou, decls):
                found += _mixed(where, dst, src, pos, decls)
                found += _nominal(where, dst, given, src, pos, decls)
        if pou is not None and pou.kind != "FUNCTION":
            found += _externals(pou, decls)
    return found


def _enum_form(d: n.EnumDef) -> list[Finding]:
    """An enumeration declared with values or a base type (CODESYS' forms)."""
    given = [
        *(["values"] if any(v is not None for _, v in d.values) else []),
        *([f"the base type {d.base}"] if d.base is not None else []),
    ]
    if not given:
        return []
    names = ", ".join(name for name, _ in d.values)
    return [
        Finding(
            d.pos,
            f"enumeration {d.name} gives {' and '.join(given)} (CODESYS):"
            f" {_STRICT} takes only ({names})",
        )
    ]


def _enum_use(node: object, pou: n.Pou | None, decls: Declarations) -> list[Finding]:
    """A qualified enumeration value, an ordering comparison of enumerations, an explicit
    conversion of one, and ``=`` or ``<>`` between an enumeration and an integer."""
    if isinstance(node, n.Member) and (enum := decls.qualified_enum(node, pou)) is not None:
        value = f"{enum.name}.{node.name}"
        return [
            Finding(
                _start(node),
                f"qualified enumeration value {value}: {_STRICT} writes {enum.name}#{node.name}",
            )
        ]
    if isinstance(node, n.Binary) and node.op in _ORDERING:
        enum = _first_enum([node.left, node.right], pou, decls)
        if enum is not None:
            return [
                Finding(
                    node.pos,
                    f"ordering comparison (operator {node.op}) of the enumeration {enum.name}:"
                    f" {_STRICT} compares enumerations only with = and <>",
                )
            ]
    if isinstance(node, n.Binary) and node.op in ("=", "<>"):
        left, right = decls.type_of(node.left, pou), decls.type_of(node.right, pou)
        return _mixed(f"operator {node.op}", left, right, node.pos, decls)
    if isinstance(node, n.Call) and conversion_target(node.func) is not None:
        enum = _first_enum([a.value for a in node.args], pou, decls)
        if enum is not None:
            return [
                Finding(
                    node.pos,
                    f"{node.func.upper()} of the enumeration {enum.name}: {_NO_CONVERSION}",
                )
            ]
    return []


def _first_enum(exprs: list[n.Expr], pou: n.Pou | None, decls: Declarations) -> n.EnumDef | None:
    enums = (decls.enum(decls.type_of(e, pou)) for e in exprs)
    return next((e for e in enums if e is not None), None)


_Store = tuple[str, n.TypeRef | None, str, n.TypeRef | None, n.Pos]
"""A value stored into a declared place: (what stores it, the place's type, the value as
written, the value's type, where)."""


def _stores(node: object, pou: n.Pou | None, decls: Declarations) -> list[_Store]:
    """The stores ``node`` makes: an assignment, an initial value, the arguments of a call
    of a user FUNCTION or FUNCTION_BLOCK (an output argument stores the output)."""
    if isinstance(node, n.Assign):
        where = "the assignment"
        return [(where, decls.type_of(node.target, pou), _text(node.value),
                 decls.type_of(node.value, pou), _start(node.value))]  # fmt: skip
    if isinstance(node, n.VarDecl) and isinstance(node.init, n.Expr):
        where = f"the initial value of '{node.name}'"
        return [(where, node.type, _text(node.init), decls.type_of(node.init, pou),
                 _start(node.init))]  # fmt: skip
    if isinstance(node, n.Call):
        callee = decls.pous.get(key(node.func))
    elif isinstance(node, n.CallStmt):
        callee = decls.fb_of(node.target, pou)
    else:
        return []
    if callee is None or callee.kind == "PROGRAM":
        return []
    positional = [d for d in callee.decls if d.kind in IN_KINDS]
    stores = []
    for i, arg in enumerate(node.args):
        if arg.name is not None:
            param = next((d for d in callee.decls if key(d.name) == key(arg.name)), None)
        else:
            param = positional[i] if i < len(positional) else None
        if param is None:
            continue
        value, pos = decls.type_of(arg.value, pou), _start(arg.value)
        if arg.output:
            output = f"the output {callee.name}.{param.name}"
            stores.append((f"'{_text(arg.value)}'", value, output, param.type, pos))
        else:
            where = f"argument '{param.name}' of {callee.name}"
            stores.append((where, param.type, _text(arg.value), value, pos))
    return stores


def _mixed(
    where: str, a: n.TypeRef | None, b: n.TypeRef | None, pos: n.Pos, decls: Declarations
) -> list[Finding]:
    """An enumeration meeting an integer type (either way round) at ``pos``."""
    for enum_ref, other in ((a, b), (b, a)):
        enum = decls.enum(enum_ref)
        if enum is not None and decls.is_integer(other):
            return [
                Finding(
                    pos,
                    f"{where} mixes the enumeration {enum.name} and {other.name}: {_NO_CONVERSION}",
                )
            ]
    return []


def _nominal(
    where: str,
    dst: n.TypeRef | None,
    given: str,
    src: n.TypeRef | None,
    pos: n.Pos,
    decls: Declarations,
) -> list[Finding]:
    """An array of one type given an array of another by name (unnamed counts as its own)."""
    if decls.array(dst) is None or decls.array(src) is None:
        return []
    names = [key(r.name) if isinstance(r, n.NamedType) else None for r in (dst, src)]
    if names[0] == names[1]:
        return []
    return [
        Finding(
            pos,
            f"{where} is {_type_text(dst)}, given {given} {_type_text(src)}: {_STRICT} types"
            " are nominal (CODESYS compares shapes): declare both with one TYPE",
        )
    ]


def _type_text(ref: n.TypeRef) -> str:
    return f"of type {ref.name}" if isinstance(ref, n.NamedType) else "of an unnamed array type"


def _externals(pou: n.Pou, decls: Declarations) -> list[Finding]:
    """Each global ``pou`` uses, at its first use (no POU here declares ``VAR_EXTERNAL``)."""
    uses = [
        (_start(node), found)
        for node in _walk(pou)
        if isinstance(node, n.Name | n.Member) and (found := decls.global_var(node, pou))
    ]
    first: dict[tuple[str, str], tuple[n.Pos, str]] = {}
    for pos, (gvl, decl) in sorted(uses, key=lambda use: (use[0].line, use[0].column)):
        first.setdefault((key(gvl), key(decl.name)), (pos, f"{gvl}.{decl.name}"))
    return [
        Finding(
            pos,
            f"{pou.kind} {pou.name} uses the global {name} without VAR_EXTERNAL:"
            " strict IEC needs it declared VAR_EXTERNAL in the POU",
        )
        for pos, name in first.values()
    ]


def _start(e: n.Expr) -> n.Pos:
    """Where ``e`` begins in the source: a member or index at its base, an operation at
    its left operand."""
    while isinstance(e, n.Member | n.Index | n.Binary):
        e = e.left if isinstance(e, n.Binary) else e.base
    return e.pos


def _text(e: n.Expr) -> str:
    """``e`` as written, for a variable (``GVL.arX``, ``fb.ar[...]``); else ``a value``."""
    return describe(e, "a value")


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
