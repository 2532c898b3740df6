"""The AST of Structured Text: small dataclasses built by ``transformer.py``."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Pos:
    """A location in the ST source."""

    file: str
    line: int
    column: int


# ---- expressions ----------------------------------------------------------


@dataclass
class Literal:
    """A literal; ``kind`` is int, real, bool, time, string or typed (``type_name`` set)."""

    pos: Pos
    kind: str
    value: object
    type_name: str | None = None


@dataclass
class Name:
    pos: Pos
    name: str


@dataclass
class Member:
    pos: Pos
    base: Expr
    name: str


@dataclass
class Index:
    pos: Pos
    base: Expr
    indices: list[Expr]


@dataclass
class Unary:
    pos: Pos
    op: str
    operand: Expr


@dataclass
class Binary:
    pos: Pos
    op: str
    left: Expr
    right: Expr


@dataclass
class Arg:
    """A call argument: positional (``name`` None), ``name := value`` or ``name => value``."""

    pos: Pos
    name: str | None
    value: Expr
    output: bool = False


@dataclass
class Call:
    pos: Pos
    func: str
    args: list[Arg]


Expr = Literal | Name | Member | Index | Unary | Binary | Call


# ---- statements -----------------------------------------------------------


@dataclass
class Assign:
    pos: Pos
    target: Expr
    value: Expr


@dataclass
class CallStmt:
    pos: Pos
    target: Expr
    args: list[Arg]


@dataclass
class If:
    pos: Pos
    branches: list[tuple[Expr, list[Stmt]]]
    orelse: list[Stmt]


@dataclass
class CaseBranch:
    pos: Pos
    labels: list[tuple[Expr, Expr | None]]
    body: list[Stmt] = field(default_factory=list)


@dataclass
class Case:
    pos: Pos
    selector: Expr
    branches: list[CaseBranch]
    orelse: list[Stmt]


@dataclass
class For:
    pos: Pos
    var: Name
    start: Expr
    stop: Expr
    step: Expr | None
    body: list[Stmt]


@dataclass
class While:
    pos: Pos
    cond: Expr
    body: list[Stmt]


@dataclass
class Repeat:
    pos: Pos
    body: list[Stmt]
    cond: Expr


@dataclass
class Jump:
    """EXIT, CONTINUE or RETURN (``kind``)."""

    pos: Pos
    kind: str


@dataclass
class Empty:
    pos: Pos


Stmt = Assign | CallStmt | If | Case | For | While | Repeat | Jump | Empty


# ---- declarations ---------------------------------------------------------


@dataclass
class NamedType:
    pos: Pos
    name: str


@dataclass
class StringType:
    pos: Pos
    length: Expr | None


@dataclass
class ArrayType:
    pos: Pos
    dims: list[tuple[Expr, Expr]]
    element: TypeRef


TypeRef = NamedType | StringType | ArrayType


@dataclass
class ArrayInit:
    """``[a, b, n(c)]``: items as (repeat count, initializer)."""

    pos: Pos
    items: list[tuple[int, Init | None]]


@dataclass
class StructInit:
    pos: Pos
    fields: list[tuple[str, Init]]


Init = Expr | ArrayInit | StructInit


@dataclass
class VarDecl:
    """One declared variable; ``kind`` is the section (VAR, VAR_INPUT, ...)."""

    pos: Pos
    name: str
    type: TypeRef
    init: Init | None
    kind: str = "VAR"
    constant: bool = False


@dataclass
class Pou:
    """A PROGRAM, FUNCTION_BLOCK or FUNCTION (``kind``)."""

    pos: Pos
    kind: str
    name: str
    return_type: TypeRef | None
    decls: list[VarDecl]
    body: list[Stmt]


@dataclass
class StructDef:
    pos: Pos
    name: str
    fields: list[VarDecl]


@dataclass
class EnumDef:
    pos: Pos
    name: str
    values: list[tuple[str, Expr | None]]
    base: str | None


@dataclass
class AliasDef:
    pos: Pos
    name: str
    type: TypeRef


@dataclass
class GlobalBlock:
    """A VAR_GLOBAL section; ``gvl`` is the GVL's name (its file's stem)."""

    pos: Pos
    gvl: str
    decls: list[VarDecl]


TypeDef = StructDef | EnumDef | AliasDef
Item = Pou | TypeDef | GlobalBlock
