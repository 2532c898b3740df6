"""Generation of the compiled backend's module: one numba function per POU, over the
flat state (:mod:`.layout`), from the same AST and compiler steps as the Python backend.

An FB or PROGRAM body is ``def B_x(F, K, B, s)`` with ``s`` the instance's first slot; a
FUNCTION is ``def F_x(F, K, B, <inputs>)`` returning its result, with its scalars as
locals and its arrays and STRUCTs in a frame of slots of its own (IEC forbids recursion).
"""

from __future__ import annotations

from . import iectypes as t
from . import nodes as n
from .codegen import default_value
from .emitter import Emitter
from .errors import NotCompilableError
from .expressions import ExprCompiler, initial_code
from .layout import Layout, is_scalar
from .numba_helpers import JITTED
from .numba_lang import NumbaLang
from .runtime import Faults
from .scope import Scope
from .statements import StatementCompiler
from .symbols import Model, PouInfo, Var, label

HELPERS = "plc.softplc.numba_helpers"


class NumbaGenerator:
    """Writes the numba source of a project (compiled by the Python backend already, so
    its declarations and types are known to be right)."""

    def __init__(self, model: Model) -> None:
        self.model = model
        self.layout = Layout(model)
        self.faults = Faults()
        self.out = Emitter()
        self.lang = NumbaLang(self.layout, self.faults, self.out)

    def generate(self) -> str:
        """The module's functions (the string constants' header comes with ``header``)."""
        for pou in self.model.pous.values():
            self.out.origin, self.out.label = pou.node.pos, label(pou)
            self.out.line(0, "@jit")
            if pou.kind == "FUNCTION":
                params = ", ".join(["F", "K", "B", *(v.py for v in pou.inputs)])
                self.out.line(0, f"def {pou.py}({params}):")
                self._body(pou, None, "return result")
                self.out.line(1, "return result")
            else:
                self.out.line(0, f"def {pou.py}(F, K, B, s):")
                self._body(pou, "s", "return")
        return self.out.source()

    def header(self, ranks: dict[str, int]) -> str:
        """Imports and the string constants (each the rank of its value)."""
        lines = [
            f"from {HELPERS} import {', '.join(('jit', *JITTED))}",
            "from math import inf as _INF",
        ]
        lines.append("from math import nan as _NAN")
        lines += [f"{name} = {ranks[value]}" for value, name in self.lang.strings.items()]
        return "\n".join(lines) + "\n"

    def _default(self, typ: t.IecType) -> str:
        return self.lang.const(default_value(typ))

    def _body(self, pou: PouInfo, self_code: str | None, ret: str) -> None:
        lang, model = self.lang, self.model
        lang.label = label(pou)
        scope = Scope(model, pou, self_code, lang)
        expr = ExprCompiler(scope, self.faults, label(pou), lang=lang)
        if pou.result is not None:
            result_type = model.var_type(pou.result)
            if not is_scalar(result_type):
                raise NotCompilableError("a FUNCTION returning an array or STRUCT")
            self.out.line(1, f"result = {self._default(result_type)}")
        if self_code is None:
            for var in pou.inputs:
                typ = model.var_type(var)
                if var.kind == "VAR_INPUT" and not is_scalar(typ):
                    self.out.line(1, lang.copy(str(self.layout.frame(var)[0]), var.py, typ))
        for var in pou.vars.values():
            if var.kind == "VAR_TEMP" or (self_code is None and var.kind == "VAR"):
                self._declare(pou, var)
        StatementCompiler(expr, self.out, ret).block(pou.node.body, 1)

    def _declare(self, pou: PouInfo, var: Var) -> None:
        """A FUNCTION's VAR or a VAR_TEMP, set to its initial value on every call."""
        typ = self.model.var_type(var)
        self.out.origin = var.decl.pos
        if is_scalar(typ):
            init = var.decl.init
            code = self._default(typ) if init is None else self._initial(init, typ, pou)
            self.out.line(1, f"{var.py} = {code}")
        else:
            frame, initial = self.layout.frame(var)
            self.out.line(1, self.lang.copy(str(frame), str(initial), typ))

    def _initial(self, init: n.Expr, typ: t.IecType, pou: PouInfo) -> str:
        return initial_code(self.model, self.faults, init, typ, pou, self.lang)
