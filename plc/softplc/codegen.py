"""Generation of the Python module of a project: STRUCT classes, POUs and globals."""

from __future__ import annotations

from . import iectypes as t
from . import nodes as n
from .emitter import Emitter
from .errors import StNameError, StTypeError
from .expressions import ExprCompiler, initial_code
from .lang import PY, clone_code, copy_code
from .runtime import Faults
from .scope import Scope
from .statements import StatementCompiler
from .symbols import Model, PouInfo, Var, error_at, key, label
from .values import const_code

_DEFAULTS = {"bool": False, "int": 0, "real": 0.0, "time": 0, "string": ""}


def default_value(typ: t.Elementary | t.EnumType) -> object:
    """The default (zero) value of a scalar of ``typ``: an enumeration's first value."""
    if isinstance(typ, t.EnumType):
        return next(iter(typ.values.values()))
    return _DEFAULTS[typ.kind]


def struct_class(typ: t.StructType) -> str:
    return f"S_{key(typ.name)}"


class Generator:
    """Writes the Python source of a whole project into one ``Emitter``."""

    def __init__(self, model: Model, faults: Faults) -> None:
        self.model = model
        self.faults = faults
        self.out = Emitter()

    def generate(self) -> str:
        """The module source: classes and functions, then globals and PROGRAM instances."""
        for typ in self.model.struct_types():
            self._struct(typ)
        for pou in self.model.pous.values():
            if pou.kind == "FUNCTION":
                self._function(pou)
            else:
                self._instance_class(pou)
        self.out.origin, self.out.label = None, label(None)
        for gvl in self.model.gvls.values():
            for var in gvl.vars.values():
                self.declare(0, var.py, var)
        for pou in self.model.pous.values():
            if pou.kind == "PROGRAM":
                self.out.line(0, f"prg_{key(pou.name)} = {pou.py}()")
        return self.out.source()

    # ---- values ---------------------------------------------------------------
    def new_code(self, typ: t.IecType) -> str:
        """Expression creating the default (zero) value of ``typ``."""
        if isinstance(typ, (t.Elementary, t.EnumType)):
            return const_code(default_value(typ))
        if isinstance(typ, t.StructType):
            return f"{struct_class(typ)}()"
        if isinstance(typ, t.PouType):
            return f"{typ.pou.py}()"
        element = self.new_code(typ.element)
        if isinstance(typ.element, (t.Elementary, t.EnumType)):
            return f"[{element}] * {typ.size}"
        return f"[{element} for _ in range({typ.size})]"

    def declare(self, indent: int, target: str, var: Var) -> None:
        """Lines declaring ``var`` as ``target``, with its initial value."""
        typ = self.model.var_type(var)
        self.model.size(typ, var.decl.pos)
        init = var.decl.init
        self.out.origin = var.decl.pos
        whole = isinstance(t.base_of(typ), t.Elementary) or (
            isinstance(typ, t.ArrayType) and isinstance(typ.element, (t.Elementary, t.EnumType))
        )
        if init is None or not whole:
            self.out.line(indent, f"{target} = {self.new_code(typ)}")
        self._init(indent, target, typ, init, var.owner)

    def _init(self, indent: int, target: str, typ: t.IecType, init: n.Init | None, pou) -> None:
        """Lines applying a declared initializer to ``target``."""
        if init is None:
            return
        base = t.base_of(typ)
        if isinstance(init, n.ArrayInit):
            if not isinstance(base, t.ArrayType):
                raise error_at(StTypeError, f"array initializer for a {typ}", init.pos)
            self._array_init(indent, target, base, init, pou)
        elif isinstance(init, n.StructInit):
            self._struct_init(indent, target, base, init, pou)
        else:
            self.out.line(indent, f"{target} = {self._scalar(init, typ, pou)}")

    def _scalar(self, init: n.Expr, typ: t.IecType, pou: PouInfo | None) -> str:
        if not isinstance(t.base_of(typ), t.Elementary):
            raise error_at(StTypeError, f"a {typ} needs a [..] or (..) initializer", init.pos)
        return initial_code(self.model, self.faults, init, typ, pou)

    def _array_init(self, indent, target: str, typ: t.ArrayType, init: n.ArrayInit, pou) -> None:
        total = sum(count for count, _ in init.items)
        if total > typ.size:
            raise error_at(
                StTypeError, f"{total} initial values for {typ.size} array elements", init.pos
            )
        items: list[n.Init | None] = []
        for count, item in init.items:
            items.extend([item] * count)
        if isinstance(typ.element, (t.Elementary, t.EnumType)):
            default = self.new_code(typ.element)
            codes = [default if i is None else self._scalar(i, typ.element, pou) for i in items]
            rest = f" + [{default}] * {typ.size - len(codes)}" if len(codes) < typ.size else ""
            self.out.line(indent, f"{target} = [{', '.join(codes)}]{rest}")
            return
        for i, item in enumerate(items):
            self._init(indent, f"{target}[{i}]", typ.element, item, pou)

    def _struct_init(self, indent, target: str, typ: t.IecType, init: n.StructInit, pou) -> None:
        for name, value in init.fields:
            if isinstance(typ, t.StructType) and key(name) in typ.fields:
                field_type = typ.fields[key(name)][1]
            elif isinstance(typ, t.PouType) and key(name) in typ.pou.vars:
                field_type = self.model.var_type(typ.pou.vars[key(name)])
            else:
                raise error_at(StNameError, f"{typ} has no member '{name}'", init.pos)
            self._init(indent, f"{target}.v_{key(name)}", field_type, value, pou)

    # ---- classes ----------------------------------------------------------------
    def _struct(self, typ: t.StructType) -> None:
        cls = struct_class(typ)
        decl = self.model.struct_def(typ)
        self.out.origin, self.out.label = decl.pos, f"STRUCT {typ.name}"
        names = [f"v_{k}" for k in typ.fields]
        self.out.line(0, f"class {cls}:")
        self.out.line(1, f"__slots__ = {tuple(names)!r}")
        self.out.line(1, "def __init__(s):")
        for f in decl.fields:
            ftype = typ.fields[key(f.name)][1]
            self.out.line(2, f"s.v_{key(f.name)} = {self.new_code(ftype)}")
            self._init(2, f"s.v_{key(f.name)}", ftype, f.init, None)
        if not names:
            self.out.line(2, "pass")
        self.out.line(1, "def _set(s, o):")
        for k, (_, ftype) in typ.fields.items():
            if isinstance(t.base_of(ftype), t.Elementary):
                self.out.line(2, f"s.v_{k} = o.v_{k}")
            else:
                self.out.line(2, copy_code(f"s.v_{k}", f"o.v_{k}", t.base_of(ftype)))
        if not names:
            self.out.line(2, "pass")
        self.out.line(1, "def _copy(s):")
        self.out.line(2, f"c = {cls}()")
        self.out.line(2, "c._set(s)")
        self.out.line(2, "return c")

    def _instance_class(self, pou: PouInfo) -> None:
        self.out.origin, self.out.label = pou.node.pos, label(pou)
        members = [v for v in pou.vars.values() if v.kind != "VAR_TEMP"]
        self.out.line(0, f"class {pou.py}:")
        self.out.line(1, f"__slots__ = {tuple(v.py for v in members)!r}")
        self.out.line(1, "def __init__(s):")
        for var in members:
            self.declare(2, f"s.{var.py}", var)
        if not members:
            self.out.line(2, "pass")
        self.out.origin = pou.node.pos
        self.out.line(1, "def body(s):")
        self._body(pou, 2, "s", "return", [])

    def _function(self, pou: PouInfo) -> None:
        self.out.origin, self.out.label = pou.node.pos, label(pou)
        for var in pou.vars.values():
            if var.kind == "VAR_OUTPUT":
                raise error_at(
                    StTypeError, "VAR_OUTPUT in a FUNCTION is not supported", var.decl.pos
                )
        params = [v.py for v in pou.inputs]
        self.out.line(0, f"def {pou.py}({', '.join(params)}):")
        prologue = [v for v in pou.inputs if v.kind == "VAR_INPUT"]
        self._body(pou, 1, None, "return result", prologue)
        self.out.line(1, "return result")

    def _body(self, pou: PouInfo, indent: int, self_code, ret: str, inputs: list[Var]) -> None:
        scope = Scope(self.model, pou, self_code)
        expr = ExprCompiler(scope, self.faults, label(pou))
        globals_line = self.out.reserve(indent)
        if pou.result is not None:
            result_type = self.model.var_type(pou.result)
            self.model.size(result_type, pou.node.return_type.pos)
            self.out.line(indent, f"result = {self.new_code(result_type)}")
        for var in inputs:
            typ = t.base_of(self.model.var_type(var))
            if not isinstance(typ, t.Elementary):
                self.out.line(indent, f"{var.py} = {clone_code(var.py, typ)}")
        for var in pou.vars.values():
            if var.kind == "VAR_TEMP" or (self_code is None and var.kind == "VAR"):
                self.declare(indent, var.py, var)
        StatementCompiler(expr, self.out, ret).block(pou.node.body, indent)
        self.out.fill(globals_line, PY.globals_line(sorted(scope.stored_globals)))
