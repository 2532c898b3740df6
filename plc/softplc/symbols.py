"""The declarations of a project: POUs, GVLs and user types, resolved lazily to IEC types."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from . import iectypes as t
from . import nodes as n
from .errors import StNameError, StTypeError

IN_KINDS = ("VAR_INPUT", "VAR_IN_OUT")
MAX_ELEMENTS = 1 << 22  # scalars in one variable (FB instances and STRUCTs: their members)
ConstEvaluator = Callable[[n.Expr, "PouInfo | None"], object]


def key(name: str) -> str:
    """The case-insensitive lookup key of an ST name."""
    return name.lower()


def error_at(cls: type[StTypeError], message: str, pos: n.Pos) -> StTypeError:
    """An error of class ``cls`` located at ``pos``."""
    return cls(message, pos.file, pos.line, pos.column)


def label(pou: PouInfo | None) -> str:
    """A POU as named in messages: ``FUNCTION_BLOCK FB_X``."""
    return f"{pou.kind} {pou.name}" if pou is not None else "global initialization"


@dataclass(eq=False)
class Var:
    """A declared variable; ``py`` is its Python attribute or variable name."""

    decl: n.VarDecl
    py: str
    owner: PouInfo | None = None
    gvl: str | None = None
    type: t.IecType | None = None
    value: object = None

    @property
    def name(self) -> str:
        return self.decl.name

    @property
    def kind(self) -> str:
        return self.decl.kind


@dataclass(eq=False)
class PouInfo:
    """A PROGRAM, FUNCTION_BLOCK or FUNCTION with its variables in declaration order."""

    node: n.Pou
    py: str
    vars: dict[str, Var] = field(default_factory=dict)
    type: t.PouType | None = None
    result: Var | None = None

    @property
    def name(self) -> str:
        return self.node.name

    @property
    def kind(self) -> str:
        return self.node.kind

    @property
    def inputs(self) -> list[Var]:
        return [v for v in self.vars.values() if v.kind in IN_KINDS]


@dataclass(eq=False)
class Gvl:
    name: str
    vars: dict[str, Var] = field(default_factory=dict)


class Model:
    """All declarations of a project, with lazy type and constant resolution.

    Parameters
    ----------
    items
        AST items of every source (user code and the standard library).
    """

    def __init__(self, items: list[n.Item]) -> None:
        self.pous: dict[str, PouInfo] = {}
        self.gvls: dict[str, Gvl] = {}
        self.globals: dict[str, list[Var]] = {}
        self.enum_values: dict[str, list[tuple[t.EnumType, int]]] = {}
        self.evaluate: ConstEvaluator | None = None
        self.dialect = "codesys"  # how untyped real literals are typed (dialects.py)
        self.calls: dict[str, dict[str, n.Pos]] = {}  # caller -> callee -> first call
        self._type_defs: dict[str, n.TypeDef] = {}
        self._types: dict[str, t.IecType] = {}
        self._resolving: set[int] = set()
        self._sizes: dict[str, int] = {}
        for item in items:
            self._register(item)

    # ---- registration ---------------------------------------------------
    def _register(self, item: n.Item) -> None:
        if isinstance(item, n.Pou):
            self._unique(item.name, item.pos)
            prefix = {"FUNCTION": "F_", "PROGRAM": "P_", "FUNCTION_BLOCK": "B_"}[item.kind]
            pou = PouInfo(item, prefix + key(item.name))
            pou.type = t.PouType(item.name, item.kind, pou)
            for decl in item.decls:
                self._add_var(pou.vars, Var(decl, "v_" + key(decl.name), owner=pou))
            if item.kind == "FUNCTION":
                result = n.VarDecl(item.pos, item.name, item.return_type, None, "RESULT")
                pou.result = Var(result, "result", owner=pou)
            self.pous[key(item.name)] = pou
        elif isinstance(item, n.GlobalBlock):
            gvl = self.gvls.setdefault(key(item.gvl), Gvl(item.gvl))
            index = list(self.gvls).index(key(item.gvl))
            for decl in item.decls:
                var = Var(decl, f"g{index}_{key(decl.name)}", gvl=gvl.name)
                self._add_var(gvl.vars, var)
                self.globals.setdefault(key(decl.name), []).append(var)
        else:
            self._unique(item.name, item.pos)
            self._type_defs[key(item.name)] = item

    def _unique(self, name: str, pos: n.Pos) -> None:
        k = key(name)
        if k in self.pous or k in self._type_defs or k in t.ELEMENTARY:
            raise error_at(StNameError, f"'{name}' is declared twice", pos)

    @staticmethod
    def _add_var(table: dict[str, Var], var: Var) -> None:
        if key(var.name) in table:
            raise error_at(StNameError, f"variable '{var.name}' is declared twice", var.decl.pos)
        table[key(var.name)] = var

    def struct_types(self) -> list[t.StructType]:
        """Every declared STRUCT type, resolved."""
        defs = [d for d in self._type_defs.values() if isinstance(d, n.StructDef)]
        return [self.named_type(d.name, d.pos) for d in defs]

    def struct_def(self, typ: t.StructType) -> n.StructDef:
        """The declaration of a STRUCT type."""
        return self._type_defs[key(typ.name)]

    # ---- resolution -----------------------------------------------------
    def var_type(self, var: Var) -> t.IecType:
        """The resolved type of a variable (resolving it on first use)."""
        if var.type is None:
            var.type = self.resolve(var.decl.type, var.owner)
        return var.type

    def const_value(self, var: Var) -> object:
        """The compile-time value of a CONSTANT with an elementary type, else ``None``."""
        if not var.decl.constant or var.value is not None:
            return var.value
        init = var.decl.init
        if init is None or isinstance(init, (n.ArrayInit, n.StructInit)):
            return None
        with self._guard(var, var.decl.pos, f"constant '{var.name}' is defined by itself"):
            var.value = self.evaluate(init, var.owner)
        return var.value

    def resolve(self, ref: n.TypeRef, pou: PouInfo | None) -> t.IecType:
        """The IEC type named by a type reference in the scope of ``pou``."""
        if isinstance(ref, n.StringType):
            return t.STRING
        if isinstance(ref, n.ArrayType):
            dims = tuple((self._bound(lo, pou), self._bound(hi, pou)) for lo, hi in ref.dims)
            for (lo, hi), (lo_ref, _) in zip(dims, ref.dims, strict=True):
                if hi < lo:
                    raise error_at(StTypeError, f"empty array range {lo}..{hi}", lo_ref.pos)
            return t.ArrayType(dims, self.resolve(ref.element, pou))
        return self.named_type(ref.name, ref.pos)

    def named_type(self, name: str, pos: n.Pos) -> t.IecType:
        """The type called ``name`` (elementary, STRUCT, enum, alias or FB)."""
        k = key(name)
        if name.upper() in t.ELEMENTARY:
            return t.ELEMENTARY[name.upper()]
        if k in self._types:
            return self._types[k]
        if k in self.pous and self.pous[k].kind == "FUNCTION_BLOCK":
            return self.pous[k].type
        if k not in self._type_defs:
            raise error_at(StNameError, f"unknown type '{name}'", pos)
        return self._define(self._type_defs[k])

    def _define(self, d: n.TypeDef) -> t.IecType:
        k = key(d.name)
        with self._guard(d, d.pos, f"type '{d.name}' is defined by itself"):
            if isinstance(d, n.AliasDef):
                self._types[k] = self.resolve(d.type, None)
            elif isinstance(d, n.EnumDef):
                self._types[k] = self._enum(d)
            else:
                struct = t.StructType(d.name)
                for f in d.fields:
                    if key(f.name) in struct.fields:
                        raise error_at(StNameError, f"field '{f.name}' is declared twice", f.pos)
                    struct.fields[key(f.name)] = (f.name, self.resolve(f.type, None))
                self._types[k] = struct
        return self._types[k]

    def _enum(self, d: n.EnumDef) -> t.EnumType:
        base = self.named_type(d.base, d.pos) if d.base else t.INT
        if not t.is_kind(base, "int"):
            raise error_at(StTypeError, f"enumeration base type {base} is not an integer", d.pos)
        enum, value = t.EnumType(d.name, base), -1
        for name, expr in d.values:
            value = self._bound(expr, None) if expr is not None else value + 1
            if not t.fits(value, base):
                pos = expr.pos if expr is not None else d.pos
                raise error_at(
                    StTypeError, f"value {value} of '{name}' out of range of {base}", pos
                )
            enum.values[key(name)] = value
            self.enum_values.setdefault(key(name), []).append((enum, value))
        return enum

    def size(self, typ: t.IecType, pos: n.Pos) -> int:
        """The scalars a variable of type ``typ`` declared at ``pos`` holds, at least 1.

        Raises StTypeError beyond ``MAX_ELEMENTS`` or for a FUNCTION_BLOCK holding an
        instance of itself (either would exhaust memory or recursion at instantiation).
        """
        if isinstance(typ, t.ArrayType):
            count = typ.size * self.size(typ.element, pos)
        elif isinstance(typ, t.StructType):
            count = sum(self.size(ftype, pos) for _, ftype in typ.fields.values())
        elif isinstance(typ, t.PouType):
            count = self._sizes.get(key(typ.name))
            if count is None:
                with self._guard(typ, pos, f"{typ.kind} {typ.name} contains an instance of itself"):
                    members = [v for v in typ.pou.vars.values() if v.kind != "VAR_TEMP"]
                    count = sum(self.size(self.var_type(v), v.decl.pos) for v in members)
                self._sizes[key(typ.name)] = count
        else:
            count = 1
        if count > MAX_ELEMENTS:
            raise error_at(
                StTypeError, f"{typ} has {count} elements, more than {MAX_ELEMENTS}", pos
            )
        return max(count, 1)

    def _bound(self, expr: n.Expr, pou: PouInfo | None) -> int:
        value = self.evaluate(expr, pou)
        if not isinstance(value, int) or isinstance(value, bool):
            raise error_at(StTypeError, "expected a constant integer expression", expr.pos)
        return value

    def _guard(self, obj: object, pos: n.Pos, message: str) -> _Guard:
        return _Guard(self._resolving, id(obj), pos, message)


class _Guard:
    """Context manager detecting a declaration that depends on itself."""

    def __init__(self, active: set[int], ident: int, pos: n.Pos, message: str) -> None:
        self.active, self.ident, self.pos, self.message = active, ident, pos, message

    def __enter__(self) -> None:
        if self.ident in self.active:
            raise error_at(StTypeError, self.message, self.pos)
        self.active.add(self.ident)

    def __exit__(self, *exc: object) -> None:
        self.active.discard(self.ident)
