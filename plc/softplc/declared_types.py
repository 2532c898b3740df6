"""The declared type of an ST expression, read from the parsed declarations alone.

``plc check`` needs to know that a variable is an enumeration, an integer or an array of a
named or unnamed type, as its declaration says (an alias names its type, it is not resolved
to the shape): that is what a nominal compiler compares. Nothing here evaluates constants
or resolves IEC types, so it can neither fail nor alter what the compiler does; an
expression whose type it cannot tell is ``None``.
"""

from __future__ import annotations

import re

from . import nodes as n
from .iectypes import ELEMENTARY
from .symbols import key

_CONVERSION = re.compile(r"^(?:\w+_)?TO_(\w+)$")  # INT_TO_REAL, TO_REAL, ANY_TO_INT


def conversion_target(func: str) -> str | None:
    """The elementary type a conversion call converts to (``TO_INT``, ``DINT_TO_INT``,
    ``ANY_TO_INT``, or a type name called as a function: ``INT(x)``), else ``None``."""
    upper = func.upper()
    found = _CONVERSION.match(upper)
    target = found[1] if found else upper
    return target if target in ELEMENTARY else None


class Declarations:
    """The POUs, global variables and types of a project, by case-insensitive name.

    Parameters
    ----------
    items
        The AST items of every source of the project.
    """

    def __init__(self, items: list[n.Item]) -> None:
        self.pous = {key(i.name): i for i in items if isinstance(i, n.Pou)}
        self.types = {
            key(i.name): i for i in items if isinstance(i, n.EnumDef | n.StructDef | n.AliasDef)
        }
        self.gvls = {key(i.gvl): i.gvl for i in items if isinstance(i, n.GlobalBlock)}
        self.globals: dict[str, tuple[str, n.VarDecl]] = {}
        for item in items:
            if isinstance(item, n.GlobalBlock):
                for d in item.decls:
                    self.globals.setdefault(key(d.name), (item.gvl, d))
                    self.globals.setdefault(f"{key(item.gvl)}.{key(d.name)}", (item.gvl, d))
        self.enum_values: dict[str, n.EnumDef] = {}
        for d in self.types.values():
            if isinstance(d, n.EnumDef):
                for value, _ in d.values:
                    self.enum_values.setdefault(key(value), d)

    # ---- what a type reference is ----------------------------------------
    def enum(self, ref: n.TypeRef | None) -> n.EnumDef | None:
        """The enumeration ``ref`` names, through aliases."""
        found = self._named(ref)
        return found if isinstance(found, n.EnumDef) else None

    def is_integer(self, ref: n.TypeRef | None) -> bool:
        """Whether ``ref`` names an integer type (SINT ... ULINT), through aliases."""
        ref = self._unalias(ref)
        elementary = ELEMENTARY.get(ref.name.upper()) if isinstance(ref, n.NamedType) else None
        return elementary is not None and elementary.kind == "int"

    def array(self, ref: n.TypeRef | None) -> n.ArrayType | None:
        """The array type ``ref`` is or names, through aliases."""
        ref = self._unalias(ref)
        return ref if isinstance(ref, n.ArrayType) else None

    def _unalias(self, ref: n.TypeRef | None) -> n.TypeRef | None:
        """``ref``, or the type the alias it names stands for (through chains of aliases)."""
        while isinstance(ref, n.NamedType) and isinstance(
            alias := self.types.get(key(ref.name)), n.AliasDef
        ):
            ref = alias.type
        return ref

    def _named(self, ref: n.TypeRef | None) -> n.TypeDef | n.Pou | None:
        """The enumeration, STRUCT or FUNCTION_BLOCK ``ref`` names, through aliases."""
        ref = self._unalias(ref)
        if not isinstance(ref, n.NamedType):
            return None
        return self.types.get(key(ref.name)) or self.pous.get(key(ref.name))

    # ---- what a name is --------------------------------------------------
    def local(self, name: str, pou: n.Pou | None) -> n.VarDecl | None:
        """The declaration of ``name`` inside ``pou`` (its variables, and a FUNCTION's
        result), else ``None``."""
        if pou is None:
            return None
        if pou.kind == "FUNCTION" and key(name) == key(pou.name):
            return n.VarDecl(pou.pos, pou.name, pou.return_type, None, "RESULT")
        return next((d for d in pou.decls if key(d.name) == key(name)), None)

    def global_var(self, expr: n.Expr, pou: n.Pou | None) -> tuple[str, n.VarDecl] | None:
        """The (GVL, declaration) of the global variable ``expr`` names: ``rK`` or
        ``GVL.rK``, unless ``pou`` declares a variable of that name."""
        if isinstance(expr, n.Name) and self.local(expr.name, pou) is None:
            return self.globals.get(key(expr.name))
        if (
            isinstance(expr, n.Member)
            and isinstance(expr.base, n.Name)
            and key(expr.base.name) in self.gvls
            and self.local(expr.base.name, pou) is None
        ):
            return self.globals.get(f"{key(expr.base.name)}.{key(expr.name)}")
        return None

    def qualified_enum(self, expr: n.Expr, pou: n.Pou | None) -> n.EnumDef | None:
        """The enumeration of a qualified value ``E.V``, else ``None``."""
        if not isinstance(expr, n.Member) or not isinstance(expr.base, n.Name):
            return None
        if self.local(expr.base.name, pou) is not None or self.global_var(expr.base, pou):
            return None
        found = self.types.get(key(expr.base.name))
        if isinstance(found, n.EnumDef) and key(expr.name) in {key(v) for v, _ in found.values}:
            return found
        return None

    # ---- the type of an expression ----------------------------------------
    def type_of(self, expr: object, pou: n.Pou | None) -> n.TypeRef | None:
        """The declared type of ``expr`` inside ``pou`` (``None``: outside any POU), as
        written in its declaration, or ``None`` when the declarations do not tell."""
        if isinstance(expr, n.Name):
            decl = self.local(expr.name, pou) or self._global_decl(expr, pou)
            if decl is not None:
                return decl.type
            enum = self.enum_values.get(key(expr.name))
            return n.NamedType(expr.pos, enum.name) if enum is not None else None
        if isinstance(expr, n.Member):
            return self._member_type(expr, pou)
        if isinstance(expr, n.Index):
            array = self.array(self.type_of(expr.base, pou))
            return array.element if array and len(array.dims) == len(expr.indices) else None
        if isinstance(expr, n.Call):
            return self._call_type(expr)
        if isinstance(expr, n.Literal) and expr.type_name is not None:
            return n.NamedType(expr.pos, expr.type_name)
        return None

    def _global_decl(self, expr: n.Expr, pou: n.Pou | None) -> n.VarDecl | None:
        found = self.global_var(expr, pou)
        return found[1] if found is not None else None

    def _member_type(self, expr: n.Member, pou: n.Pou | None) -> n.TypeRef | None:
        decl = self._global_decl(expr, pou)
        if decl is not None:
            return decl.type
        enum = self.qualified_enum(expr, pou)
        if enum is not None:
            return n.NamedType(expr.pos, enum.name)
        owner = self._named(self.type_of(expr.base, pou))
        members = owner.decls if isinstance(owner, n.Pou) else getattr(owner, "fields", [])
        return next((d.type for d in members if key(d.name) == key(expr.name)), None)

    def _call_type(self, call: n.Call) -> n.TypeRef | None:
        pou = self.pous.get(key(call.func))
        if pou is not None and pou.kind == "FUNCTION":
            return pou.return_type
        target = conversion_target(call.func)
        return n.NamedType(call.pos, target) if target is not None else None

    def fb_of(self, target: n.Expr, pou: n.Pou | None) -> n.Pou | None:
        """The FUNCTION_BLOCK of the instance ``target`` that a call statement calls."""
        found = self._named(self.type_of(target, pou))
        return found if isinstance(found, n.Pou) else None
