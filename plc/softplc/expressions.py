"""Compilation of ST expressions to typed Python expressions, with constant folding."""

from __future__ import annotations

from dataclasses import dataclass, replace

from . import iectypes as t
from . import nodes as n
from .builtins import compile_call
from .errors import StNameError, StTypeError
from .lang import PY, PyLang
from .runtime import Faults, Site, f32
from .scope import EnumValueRef, Scope, VarRef
from .symbols import Gvl, Model, PouInfo, Var, error_at, key, label
from .values import WORD, Value, magnitude, op_class, wrap_value

_COMPARE = {"=": "==", "<>": "!=", "<": "<", ">": ">", "<=": "<=", ">=": ">="}
_ARITH = ("+", "-", "*", "/", "MOD")
MAX_CONST_BITS = 128  # integer constants, intermediate values included (exact, unwrapped)


@dataclass
class LoopRange:
    """A FOR variable watched while its loop's body compiles: ``modified`` if the body
    assigns it. In an ``unchecked`` version, indices using it go unchecked, and ``lo``,
    ``hi`` grow to the bounds it must then stay within."""

    unchecked: bool = True
    lo: int = -(1 << 64)
    hi: int = 1 << 64
    used: bool = False
    modified: bool = False


@dataclass(frozen=True)
class Target:
    """A compiled assignment target: the Python store expression and the stored type."""

    code: str
    type: t.IecType
    name: str


def initial_code(
    model: Model,
    faults: Faults,
    init: n.Expr,
    typ: t.IecType,
    pou: PouInfo | None,
    lang: PyLang = PY,
) -> str:
    """Code of the constant initial value ``init`` of a variable of type ``typ`` in ``pou``."""
    scope = Scope(model, pou, None, lang)
    compiler = ExprCompiler(scope, faults, label(pou), const_only=True, lang=lang)
    return compiler.coerce(compiler.constant(init), typ, init.pos, "as initial value")


class ExprCompiler:
    """Compiles the expressions of one Python function (a POU body or an initializer).

    Parameters
    ----------
    scope
        Name lookup of the POU.
    faults
        Where index sites are registered for runtime error messages.
    label
        The POU as named in runtime errors (``FUNCTION_BLOCK FB_X``).
    const_only
        Constant evaluation: any reference to a non-constant variable is an error.
    lang
        The code written (:mod:`.lang`): Python, or numba-compilable code.
    """

    def __init__(
        self,
        scope: Scope,
        faults: Faults,
        label: str,
        const_only: bool = False,
        lang: PyLang = PY,
    ) -> None:
        self.lang = lang
        self.scope = scope
        self.model = scope.model
        self.faults = faults
        self.label = label
        self.const_only = const_only
        self.ops = 0
        self._temps = 0
        self.loops: dict[Var, LoopRange] = {}  # the FOR variables being watched

    def temp(self) -> str:
        """A fresh Python local name."""
        self._temps += 1
        return f"_t{self._temps}"

    def initial(self, init: n.Expr, typ: t.IecType, pou: PouInfo | None) -> str:
        """Code of the constant initial value ``init`` of a variable of type ``typ`` in ``pou``."""
        return initial_code(self.model, self.faults, init, typ, pou, self.lang)

    # ---- entry points -----------------------------------------------------
    def value(self, e: n.Expr) -> Value:
        """The typed Python expression of ``e``."""
        if isinstance(e, n.Literal):
            return self._literal(e)
        if isinstance(e, n.Name):
            return self._name(e)
        if isinstance(e, n.Member):
            return self._member(e, write=False)
        if isinstance(e, n.Index):
            return self._index(e)
        if isinstance(e, n.Unary):
            return self._unary(e)
        if isinstance(e, n.Binary):
            return self._binary(e)
        return compile_call(self, e)

    def constant(self, e: n.Expr) -> Value:
        """The compiled constant ``e``; raises StTypeError if it is not constant."""
        v = self.value(e)
        if v.const is None:
            raise error_at(StTypeError, "expected a constant expression", e.pos)
        return v

    def condition(self, e: n.Expr, what: str) -> str:
        """Code of a BOOL condition (IF, WHILE, ...)."""
        v = self.value(e)
        if not t.is_kind(v.type, "bool"):
            raise error_at(StTypeError, f"{what} must be BOOL, not {v.type}", e.pos)
        return v.code

    def target(self, e: n.Expr) -> Target:
        """The store expression for assigning to ``e``."""
        if isinstance(e, n.Name):
            sym = self.scope.lookup(e.name, e.pos)
            if not isinstance(sym, VarRef):
                raise error_at(StTypeError, f"cannot assign to '{e.name}': not a variable", e.pos)
            return self._var_target(sym, e)
        if isinstance(e, n.Member):
            base = self._static_base(e.base)
            if isinstance(base, Gvl):
                return self._var_target(self.scope.global_member(base, e.name, e.pos), e)
            return self._member(e, write=True)
        if isinstance(e, n.Index):
            v = self._index(e)
            return Target(v.code, v.type, describe(e))
        raise error_at(StTypeError, "cannot assign to an expression", e.pos)

    def _var_target(self, ref: VarRef, e: n.Expr) -> Target:
        var = ref.var
        if var.decl.constant:
            raise error_at(StTypeError, f"cannot assign to constant '{var.name}'", e.pos)
        if var.gvl is not None:
            self.scope.stored_globals.add(var.py)
        if var in self.loops:
            self.loops[var].modified = True
        return Target(ref.code, self.model.var_type(var), var.name)

    def coerce(self, v: Value, dst: t.IecType, pos: n.Pos, what: str) -> str:
        """Code of ``v`` converted for a store into ``dst``; raises on a forbidden conversion."""
        if not (t.assignable(v.type, dst, v.const) or self._narrows_real(v.type, dst)):
            if isinstance(v.const, int) and t.is_kind(dst, "int") and t.is_kind(v.type, "int"):
                raise error_at(StTypeError, f"constant {v.const} out of range of {dst} {what}", pos)
            raise error_at(StTypeError, f"cannot assign {v.type} to {dst} {what}", pos)
        base = t.base_of(dst)
        if not isinstance(base, t.Elementary):
            return v.code
        if base.kind == "real":
            return self.to_real(v, base)
        if v.const is not None:
            return self.lang.const(v.const)
        if base.kind in ("int", "time") and not v.wrapped:
            return self.lang.wrap(v.code, base)
        return v.code

    def to_real(self, v: Value, dst: t.Elementary) -> str:
        """Code of numeric ``v`` as a REAL (rounded to float32) or LREAL float."""
        if v.const is not None:
            value = float(v.const)
            return self.lang.const(f32(value) if dst == t.REAL else value)
        src = t.base_of(v.type)
        if src.kind == "real":
            return self.lang.r32(v.code) if dst == t.REAL and src == t.LREAL else v.code
        limit = 24 if dst == t.REAL else 53
        if src.bits <= limit and v.wrapped:
            return f"({v.code} + 0.0)"
        self.lang.exact(v, None)
        return self.lang.r32(f"{v.code} + 0.0") if dst == t.REAL else f"float({v.code})"

    # ---- leaves -----------------------------------------------------------
    def _literal(self, e: n.Literal) -> Value:
        if e.type_name is None:
            typ = {"int": t.ANY_INT, "real": t.ANY_REAL, "bool": t.BOOL}.get(e.kind, t.STRING)
            _check_size(e.value, e.pos, "integer literal")
            return Value(self.lang.const(e.value), typ, e.value)
        typ = self.model.named_type(e.type_name, e.pos)
        if e.kind == "enum":
            if not isinstance(typ, t.EnumType) or key(e.value) not in typ.values:
                raise error_at(StNameError, f"'{e.value}' is not a value of {typ}", e.pos)
            return Value(self.lang.const(typ.values[key(e.value)]), typ, typ.values[key(e.value)])
        base = t.base_of(typ)
        value = e.value
        if not isinstance(base, t.Elementary) or base.kind == "string":
            raise error_at(StTypeError, f"no literals of type {typ}", e.pos)
        if base.kind == "time":
            value = wrap_value(int(value), base)
        elif base.kind == "bool":
            if value not in (0, 1):
                raise error_at(StTypeError, f"{value} is not a BOOL", e.pos)
            value = bool(value)
        elif base.kind == "real":
            value = f32(float(value)) if base == t.REAL else float(value)
        elif not isinstance(value, int) or not t.fits(value, base):
            raise error_at(StTypeError, f"{value} is out of range of {typ}", e.pos)
        return Value(self.lang.const(value), typ, value)

    def _name(self, e: n.Name) -> Value:
        sym = self.scope.lookup(e.name, e.pos)
        if isinstance(sym, EnumValueRef):
            return Value(self.lang.const(sym.value), sym.type, sym.value)
        if not isinstance(sym, VarRef):
            raise error_at(StTypeError, f"'{e.name}' is not a variable", e.pos)
        return self._var_value(sym, e.pos)

    def _var_value(self, ref: VarRef, pos: n.Pos) -> Value:
        var = ref.var
        typ = self.model.var_type(var)
        value = self.model.const_value(var)
        if value is not None:
            return Value(self.lang.const(value), typ, value)
        if self.const_only:
            raise error_at(StTypeError, f"'{var.name}' is not a constant", pos)
        return Value(ref.code, typ)

    def _static_base(self, e: n.Expr) -> object:
        """The GVL, enumeration or POU a name stands for, else ``None``."""
        if isinstance(e, n.Name):
            sym = self.scope.lookup(e.name, e.pos)
            if isinstance(sym, (Gvl, t.EnumType, PouInfo)):
                return sym
        return None

    def _member(self, e: n.Member, write: bool) -> Value | Target:
        base = self._static_base(e.base)
        if isinstance(base, Gvl):
            return self._var_value(self.scope.global_member(base, e.name, e.pos), e.pos)
        if isinstance(base, t.EnumType):
            if key(e.name) not in base.values:
                raise error_at(StNameError, f"'{e.name}' is not a value of {base}", e.pos)
            value = base.values[key(e.name)]
            return Value(self.lang.const(value), base, value)
        if isinstance(base, PouInfo):
            if base.kind != "PROGRAM":
                raise error_at(
                    StTypeError, f"'{base.name}' is a {base.kind}, not an instance", e.pos
                )
            return self._pou_member(f"prg_{key(base.name)}", base, e, write)
        owner = self.value(e.base)
        typ = t.base_of(owner.type)
        if isinstance(typ, t.StructType):
            field = typ.fields.get(key(e.name))
            if field is None:
                raise error_at(StNameError, f"STRUCT {typ} has no member '{e.name}'", e.pos)
            code = self.lang.field(owner.code, typ, key(e.name))
            return Target(code, field[1], describe(e)) if write else Value(code, field[1])
        if isinstance(typ, t.PouType):
            return self._pou_member(owner.code, typ.pou, e, write)
        raise error_at(StTypeError, f"'{describe(e.base)}' of type {typ} has no members", e.pos)

    def _pou_member(self, code: str, pou: PouInfo, e: n.Member, write: bool) -> Value | Target:
        var = pou.vars.get(key(e.name))
        if var is None:
            raise error_at(StNameError, f"{pou.name} has no member '{e.name}'", e.pos)
        own = self.scope.pou is pou
        if not own and var.kind not in ("VAR_INPUT", "VAR_OUTPUT"):
            raise error_at(
                StNameError, f"'{e.name}' is not an input or output of {pou.name}", e.pos
            )
        ref = VarRef(var, self.lang.instance_member(code, pou, var))
        if not write:
            return self._var_value(ref, e.pos)
        if not own:
            what = "input" if var.kind == "VAR_INPUT" else "output"
            raise error_at(
                StTypeError,
                f"cannot assign to {what} '{e.name}' of {describe(e.base)} outside its call",
                e.pos,
            )
        return self._var_target(ref, e)

    def _index(self, e: n.Index) -> Value:
        arr = self.value(e.base)
        typ = t.base_of(arr.type)
        if not isinstance(typ, t.ArrayType):
            raise error_at(StTypeError, f"'{describe(e.base)}' is not an array", e.pos)
        if len(e.indices) != len(typ.dims):
            raise error_at(
                StTypeError,
                f"'{describe(e.base)}' has {len(typ.dims)} dimension(s), "
                f"indexed with {len(e.indices)}",
                e.pos,
            )
        indices = [self.value(i) for i in e.indices]
        for v, ie in zip(indices, e.indices, strict=True):
            if not t.is_kind(v.type, "int"):
                raise error_at(StTypeError, f"array index must be an integer, not {v.type}", ie.pos)
        self.ops += WORD * len(indices)
        code = self.lang.element(arr.code, typ, self._offset(typ, indices, e))
        return Value(code, typ.element)

    def _offset(self, typ: t.ArrayType, indices: list[Value], e: n.Index) -> str:
        """Flat-list offset of ``indices``, checked against the bounds."""
        strides, stride = [], 1
        for lo, hi in reversed(typ.dims):
            strides.insert(0, stride)
            stride *= hi - lo + 1
        if all(v.const is not None for v in indices):
            for v, (lo, hi), ie in zip(indices, typ.dims, e.indices, strict=True):
                if not lo <= v.const <= hi:
                    raise error_at(
                        StTypeError, f"index {v.const} outside the bounds {lo}..{hi}", ie.pos
                    )
            return str(
                sum(
                    (v.const - lo) * s
                    for v, (lo, _), s in zip(indices, typ.dims, strides, strict=True)
                )
            )
        parts = []
        for v, ie, (lo, hi), stride in zip(indices, e.indices, typ.dims, strides, strict=True):
            unchecked = self._loop_index(ie, lo, hi)
            if unchecked is None:
                self.lang.exact(v, ie.pos)
            parts.append((v.code, lo, hi, stride, unchecked))

        def site() -> int:
            what = f"array '{describe(e.base)}'"
            return self.faults.add_site(Site(e.pos, self.label, what, typ.dims))

        return self.lang.offset(parts, site, self.temp)

    def _loop_index(self, ie: n.Expr, lo: int, hi: int) -> str | None:
        """Offset code of index ``ie`` from ``lo``, unchecked, if ``ie`` is ``k``, ``k + c`` or
        ``k - c`` for a FOR variable ``k`` of an unchecked loop version; its range then
        grows to keep ``ie`` within ``lo..hi``. ``None`` for any other index."""
        name, shift = ie, 0
        if isinstance(ie, n.Binary) and ie.op in ("+", "-"):
            name, lit = ie.left, ie.right
            if ie.op == "+" and isinstance(name, n.Literal):
                name, lit = lit, name
            if not (isinstance(lit, n.Literal) and lit.kind == "int" and lit.type_name is None):
                return None
            shift = lit.value if ie.op == "+" else -lit.value
        if not isinstance(name, n.Name):
            return None
        ref = self.scope.lookup(name.name, name.pos)
        loop = self.loops.get(ref.var) if isinstance(ref, VarRef) else None
        if loop is None or not loop.unchecked:
            return None
        loop.lo, loop.hi, loop.used = max(loop.lo, lo - shift), min(loop.hi, hi - shift), True
        offset = shift - lo
        if offset == 0:
            return ref.code
        return f"({ref.code} {'+' if offset > 0 else '-'} {abs(offset)})"

    # ---- operators ----------------------------------------------------------
    def fold(self, code: str, typ: t.IecType, parts: list[Value], pos: n.Pos) -> Value:
        if any(p.const is None for p in parts):
            self.ops += op_class(parts[0].type if typ == t.BOOL else typ)
            wrapped = not t.is_kind(typ, "int", "time")
            return Value(code, typ, None, wrapped)
        try:
            value = eval(code, self.lang.fold_namespace())
        except (ZeroDivisionError, ValueError, OverflowError) as exc:
            raise error_at(StTypeError, f"constant expression fails: {exc}", pos) from None
        _check_size(value, pos, "constant expression")
        base = t.base_of(typ)
        if isinstance(base, t.Elementary) and base.kind in ("int", "time") and not base.literal:
            value = wrap_value(value, base) if base.kind == "time" else value
            return Value(self.lang.const(value), typ, value, t.fits(value, base))
        return Value(self.lang.const(value), typ, value)

    def _unary(self, e: n.Unary) -> Value:
        v = self.value(e.operand)
        typ = t.base_of(v.type)
        if e.op == "NOT":
            if t.is_kind(typ, "bool"):
                return self.fold(f"(not {v.code})", t.BOOL, [v], e.pos)
            if t.is_kind(typ, "int") and not typ.literal:
                code = f"(~{v.code})" if typ.signed else f"({v.code} ^ {typ.hi})"
                result = _bounded(self.fold(code, typ, [v], e.pos), magnitude(v) + 1)
                return self._keep_wrapped(result, v.wrapped)
            raise error_at(StTypeError, f"NOT needs a BOOL or integer, not {v.type}", e.pos)
        if not t.is_kind(typ, "int", "real"):
            raise error_at(StTypeError, f"cannot negate a {v.type}", e.pos)
        result = self.fold(f"(-{v.code})", typ, [v], e.pos)
        if typ.kind == "real":
            return self._keep_wrapped(result, True)
        return _bounded(result, magnitude(v))

    @staticmethod
    def _keep_wrapped(v: Value, wrapped: bool) -> Value:
        return replace(v, wrapped=v.wrapped or wrapped)

    def _binary(self, e: n.Binary) -> Value:
        a, b = self.value(e.left), self.value(e.right)
        if e.op in ("AND", "OR", "XOR"):
            return self._logic(e, a, b)
        if e.op in _COMPARE:
            return self._compare(e, a, b)
        if e.op == "**":
            return self.power(e, a, b)
        ta, tb = t.base_of(a.type), t.base_of(b.type)
        if t.is_kind(ta, "time") or t.is_kind(tb, "time"):
            return self._time_arith(e, a, b)
        if not (t.is_kind(ta, "int", "real") and t.is_kind(tb, "int", "real")):
            raise error_at(
                StTypeError, f"operator {e.op} needs numbers, not {a.type} and {b.type}", e.pos
            )
        typ = self._calc_type(t.common_numeric(ta, tb), ta, tb)
        if typ.kind == "real":
            if e.op == "MOD":
                raise error_at(StTypeError, "MOD needs integer operands", e.pos)
            ca, cb = self._as_real(a, typ), self._as_real(b, typ)
            code = self.lang.arith(e.op, ca, cb)
            if typ == t.REAL:
                code = self.lang.r32(code, small_exact=e.op in ("+", "-"))
            return self.fold(code, typ, [a, b], e.pos)
        return self._int_arith(e.op, a, b, typ, e.pos)

    def _calc_type(self, typ: t.Elementary, ta: t.IecType, tb: t.IecType) -> t.Elementary:
        """The type a REAL calculation runs in: LREAL under the codesys dialect when one
        operand is an untyped real literal (see :mod:`.dialects`), else ``typ``."""
        if typ == t.REAL and self.model.dialect == "codesys" and t.ANY_REAL in (ta, tb):
            return t.LREAL
        return typ

    def _narrows_real(self, src: t.IecType, dst: t.IecType) -> bool:
        """An LREAL stored in a REAL: implicit (rounded once) under the codesys dialect."""
        return self.model.dialect == "codesys" and src == t.LREAL and dst == t.REAL

    def _as_real(self, v: Value, typ: t.Elementary) -> str:
        return self.to_real(v, t.LREAL if typ.literal else typ)

    def _int_arith(self, op: str, a: Value, b: Value, typ: t.Elementary, pos: n.Pos) -> Value:
        if op in ("MOD", "/"):
            self.lang.exact(a, pos)
            self.lang.exact(b, pos)
        if op == "MOD":
            return self._keep_wrapped(
                self.fold(self.lang.imod(a.code, b.code), typ, [a, b], pos), True
            )
        if op == "/":
            small = typ.bits <= 32 and a.wrapped and b.wrapped and not typ.literal
            v = self.fold(self.lang.idiv(a.code, b.code, small), typ, [a, b], pos)
            return _bounded(v, magnitude(a))
        v = self.fold(f"({a.code} {op} {b.code})", typ, [a, b], pos)
        grow = magnitude(a) + magnitude(b) if op == "*" else max(magnitude(a), magnitude(b)) + 1
        return _bounded(v, grow)

    def _time_arith(self, e: n.Binary, a: Value, b: Value) -> Value:
        ka, kb = (
            "time" if t.is_kind(v.type, "time") else "int" if t.is_kind(v.type, "int") else "x"
            for v in (a, b)
        )
        allowed = {("time", "time"): "+-", ("time", "int"): "*/", ("int", "time"): "*"}
        if e.op not in allowed.get((ka, kb), ""):
            raise error_at(
                StTypeError, f"operator {e.op} not defined for {a.type} and {b.type}", e.pos
            )
        if e.op == "/":
            self.lang.exact(a, e.pos)
            self.lang.exact(b, e.pos)
            v = self.fold(self.lang.idiv(a.code, b.code, False), t.TIME, [a, b], e.pos)
            return _bounded(v, magnitude(a))
        v = self.fold(f"({a.code} {e.op} {b.code})", t.TIME, [a, b], e.pos)
        grow = magnitude(a) + magnitude(b) if e.op == "*" else max(magnitude(a), magnitude(b)) + 1
        return _bounded(v, grow)

    def power(self, e: n.Binary, a: Value, b: Value) -> Value:
        if not (t.is_kind(a.type, "int", "real") and t.is_kind(b.type, "int", "real")):
            raise error_at(StTypeError, f"** needs numbers, not {a.type} and {b.type}", e.pos)
        ta, tb = t.base_of(a.type), t.base_of(b.type)
        typ = self._calc_type(t.LREAL if t.LREAL in (ta, tb) else t.REAL, ta, tb)
        code = self.lang.power(self.to_real(a, typ), self.to_real(b, typ))
        return self.fold(self.lang.r32(code) if typ == t.REAL else code, typ, [a, b], e.pos)

    def _logic(self, e: n.Binary, a: Value, b: Value) -> Value:
        ta, tb = t.base_of(a.type), t.base_of(b.type)
        if t.is_kind(ta, "bool") and t.is_kind(tb, "bool"):
            code = (
                f"({a.code} != {b.code})"
                if e.op == "XOR"
                else f"({a.code} {e.op.lower()} {b.code})"
            )
            return self.fold(code, t.BOOL, [a, b], e.pos)
        if t.is_kind(ta, "int") and t.is_kind(tb, "int"):
            typ = t.common_int(ta, tb)
            op = {"AND": "&", "OR": "|", "XOR": "^"}[e.op]
            result = self.fold(f"({a.code} {op} {b.code})", typ, [a, b], e.pos)
            result = _bounded(result, max(magnitude(a), magnitude(b)) + 1)
            return self._keep_wrapped(result, a.wrapped and b.wrapped)
        raise error_at(
            StTypeError, f"{e.op} needs BOOL or integer operands, not {a.type} and {b.type}", e.pos
        )

    def _compare(self, e: n.Binary, a: Value, b: Value) -> Value:
        ta, tb = t.base_of(a.type), t.base_of(b.type)
        op = _COMPARE[e.op]
        if t.is_kind(ta, "int", "real") and t.is_kind(tb, "int", "real"):
            typ = self._calc_type(t.common_numeric(ta, tb), ta, tb)
            if typ.kind == "real":
                ca, cb = self._as_real(a, typ), self._as_real(b, typ)
            else:
                self.lang.exact(a, e.pos)
                self.lang.exact(b, e.pos)
                ca, cb = a.code, b.code
            return self.fold(f"({ca} {op} {cb})", t.BOOL, [Value(ca, typ, a.const), b], e.pos)
        same = isinstance(ta, t.Elementary) and isinstance(tb, t.Elementary) and ta.kind == tb.kind
        if not same:
            raise error_at(StTypeError, f"cannot compare {a.type} with {b.type}", e.pos)
        self.lang.exact(a, e.pos)
        self.lang.exact(b, e.pos)
        return self.fold(f"({a.code} {op} {b.code})", t.BOOL, [a, b], e.pos)


def _bounded(v: Value, bits: int) -> Value:
    """``v`` with the magnitude bound ``bits`` (a non-constant integer result)."""
    return v if v.const is not None else replace(v, bits=bits)


def _check_size(value: object, pos: n.Pos, what: str) -> None:
    """Refuse an integer constant beyond ``MAX_CONST_BITS`` bits (no IEC type holds it; a
    larger one would overflow a float and, past 4300 digits, Python's ``repr``)."""
    if isinstance(value, int) and value.bit_length() > MAX_CONST_BITS:
        raise error_at(StTypeError, f"{what} exceeds {MAX_CONST_BITS} bits", pos)


def describe(e: n.Expr, other: str = "expression") -> str:
    """ST text of a variable access (``GVL.arX``, ``fb.ar[...]``), for messages; ``other``
    for anything else."""
    if isinstance(e, n.Name):
        return e.name
    if isinstance(e, n.Member):
        return f"{describe(e.base, other)}.{e.name}"
    if isinstance(e, n.Index):
        return f"{describe(e.base, other)}[...]"
    return other
