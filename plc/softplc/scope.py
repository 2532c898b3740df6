"""Name lookup inside a POU: own variables, globals, GVLs, enumerations and POUs."""

from __future__ import annotations

from dataclasses import dataclass

from . import iectypes as t
from . import nodes as n
from .errors import StNameError
from .lang import PY, PyLang
from .symbols import Gvl, Model, PouInfo, Var, error_at, key


@dataclass(frozen=True)
class VarRef:
    """A variable and the Python expression that loads or stores it."""

    var: Var
    code: str


@dataclass(frozen=True)
class EnumValueRef:
    type: t.EnumType
    value: int


Symbol = VarRef | Gvl | EnumValueRef | t.EnumType | PouInfo


class Scope:
    """Lookup of names as seen from the body of ``pou`` (``None``: a global initializer).

    Parameters
    ----------
    model
        The project's declarations.
    pou
        The POU whose body or declarations are compiled.
    self_code
        Python expression of the POU instance (``"s"`` in FB/PROGRAM bodies); ``None``
        in a FUNCTION, whose variables are Python locals.
    lang
        The language of the codes (:mod:`.lang`).
    """

    def __init__(
        self, model: Model, pou: PouInfo | None, self_code: str | None, lang: PyLang = PY
    ) -> None:
        self.lang = lang
        self.model = model
        self.pou = pou
        self.self_code = self_code
        self.stored_globals: set[str] = set()

    def lookup(self, name: str, pos: n.Pos) -> Symbol:
        """The symbol ``name`` refers to; raises StNameError if there is none."""
        k = key(name)
        pou = self.pou
        if pou is not None:
            if pou.result is not None and k == key(pou.name):
                return VarRef(pou.result, self.lang.own_var(pou.result, None))
            if k in pou.vars:
                return self.member(pou.vars[k])
        candidates = self.model.globals.get(k, [])
        if len(candidates) > 1:
            gvls = ", ".join(sorted(v.gvl for v in candidates))
            raise error_at(StNameError, f"'{name}' is ambiguous: declared in {gvls}", pos)
        if candidates:
            return VarRef(candidates[0], self.lang.global_var(candidates[0]))
        if k in self.model.gvls:
            return self.model.gvls[k]
        enum_values = self.model.enum_values.get(k, [])
        if len(enum_values) == 1:
            return EnumValueRef(*enum_values[0])
        if k in self.model.pous:
            return self.model.pous[k]
        try:
            named = self.model.named_type(name, pos)
        except StNameError:
            named = None
        if isinstance(named, t.EnumType):
            return named
        raise error_at(StNameError, f"unknown variable '{name}'", pos)

    def member(self, var: Var) -> VarRef:
        """Reference to a variable of this scope's own POU."""
        return VarRef(var, self.lang.own_var(var, self.self_code))

    def global_member(self, gvl: Gvl, name: str, pos: n.Pos) -> VarRef:
        """``GVL.name``."""
        var = gvl.vars.get(key(name))
        if var is None:
            raise error_at(StNameError, f"unknown variable '{gvl.name}.{name}'", pos)
        return VarRef(var, self.lang.global_var(var))
