"""Function calls: user FUNCTIONs, IEC standard functions and X_TO_Y conversions."""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import replace
from typing import Protocol

from . import iectypes as t
from . import nodes as n
from .errors import StNameError, StTypeError
from .lang import PyLang
from .recursion import record_call
from .runtime import Faults, Site
from .scope import Scope
from .symbols import Model, PouInfo, error_at, key
from .values import Value, op_class

_CONVERSION = re.compile(r"^(?:([A-Z]+)_)?TO_([A-Z]+)$")
_MATH = {
    "SQRT": "sqrt", "LN": "log", "LOG": "log10", "EXP": "exp", "SIN": "sin", "COS": "cos",
    "TAN": "tan", "ASIN": "asin", "ACOS": "acos", "ATAN": "atan",
}  # fmt: skip


class CallCompiler(Protocol):
    """What a call needs of the expression compiler (:class:`~.expressions.ExprCompiler`)."""

    model: Model
    scope: Scope
    lang: PyLang
    faults: Faults
    label: str
    ops: int  # the packed operation count of the current block

    def value(self, e: n.Expr) -> Value: ...
    def coerce(self, v: Value, dst: t.IecType, pos: n.Pos, what: str) -> str: ...
    def to_real(self, v: Value, dst: t.Elementary) -> str: ...
    def fold(self, code: str, typ: t.IecType, parts: list[Value], pos: n.Pos) -> Value: ...
    def power(self, e: n.Binary, a: Value, b: Value) -> Value: ...
    def temp(self) -> str: ...
    def initial(self, init: n.Expr, typ: t.IecType, pou: PouInfo | None) -> str: ...


Handler = Callable[[CallCompiler, n.Call, list[Value]], Value]


def compile_call(c: CallCompiler, call: n.Call) -> Value:
    """A function call in an expression."""
    name = call.func.upper()
    pou = c.model.pous.get(key(call.func))
    if pou is not None:
        if pou.kind != "FUNCTION":
            raise error_at(
                StTypeError,
                f"{pou.name} is a {pou.kind}: call an instance as a statement",
                call.pos,
            )
        return _user_function(c, pou, call)
    if c.scope.pou is not None and key(call.func) in c.scope.pou.vars:
        raise error_at(
            StTypeError, f"'{call.func}' is an instance: call it as a statement", call.pos
        )
    if name in _STANDARD:
        params, handler = _STANDARD[name]
        return handler(c, call, _arguments(c, call, params))
    m = _CONVERSION.match(name)
    if m and (m.group(1) in t.ELEMENTARY or m.group(1) is None) and m.group(2) in t.ELEMENTARY:
        (arg,) = _arguments(c, call, ("IN",))
        return convert(c, arg, m.group(1), t.ELEMENTARY[m.group(2)], call.pos)
    raise error_at(StNameError, f"unknown function '{call.func}'", call.pos)


def _arguments(c: CallCompiler, call: n.Call, params: tuple[str, ...] | None) -> list[Value]:
    """Argument values in parameter order; ``params`` None: any number, positional only."""
    if any(a.output for a in call.args):
        raise error_at(StTypeError, f"{call.func} has no outputs", call.pos)
    named = [a for a in call.args if a.name is not None]
    if params is None or not named:
        if params is not None and len(call.args) != len(params):
            raise error_at(
                StTypeError,
                f"{call.func.upper()} takes {len(params)} argument(s), got {len(call.args)}",
                call.pos,
            )
        if named:
            raise error_at(StTypeError, f"{call.func.upper()} takes positional arguments", call.pos)
        return [c.value(a.value) for a in call.args]
    by_name = {a.name.upper(): a for a in named}
    if len(named) != len(call.args) or set(by_name) != set(params):
        raise error_at(
            StTypeError, f"{call.func.upper()} takes the arguments {', '.join(params)}", call.pos
        )
    return [c.value(by_name[p].value) for p in params]


def _user_function(c: CallCompiler, pou: PouInfo, call: n.Call) -> Value:
    record_call(c.model, c.scope.pou, pou, call.pos)
    inputs = pou.inputs
    if any(a.output for a in call.args):
        raise error_at(
            StTypeError, f"FUNCTION {pou.name}: outputs (=>) are not supported", call.pos
        )
    if all(a.name is None for a in call.args):
        if len(call.args) > len(inputs):
            raise _arity(pou, call)
        given = dict(zip((key(v.name) for v in inputs), call.args, strict=False))
    elif any(a.name is None for a in call.args):
        raise error_at(StTypeError, "mix of positional and named arguments", call.pos)
    else:
        given = {key(a.name): a for a in call.args}
        for a in call.args:
            if key(a.name) not in {key(v.name) for v in inputs}:
                raise error_at(StNameError, f"FUNCTION {pou.name} has no input '{a.name}'", a.pos)
    codes = []
    for var in inputs:
        typ = c.model.var_type(var)
        arg = given.get(key(var.name))
        if arg is None:
            if var.decl.init is None or var.kind == "VAR_IN_OUT":
                raise _arity(pou, call)
            codes.append(c.initial(var.decl.init, typ, pou))
            continue
        v = c.value(arg.value)
        if var.kind == "VAR_IN_OUT" and isinstance(t.base_of(typ), t.Elementary):
            raise error_at(
                StTypeError, f"FUNCTION {pou.name}: scalar VAR_IN_OUT is not supported", arg.pos
            )
        codes.append(c.coerce(v, typ, arg.pos, f"for input '{var.name}'"))
    result = c.model.var_type(pou.result)
    c.ops += op_class(result)
    return Value(c.lang.call(pou, codes), result)


def _arity(pou: PouInfo, call: n.Call) -> StTypeError:
    count = len(pou.inputs)
    return error_at(
        StTypeError,
        f"FUNCTION {pou.name} takes {count} argument(s), got {len(call.args)}",
        call.pos,
    )


# ---- conversions ------------------------------------------------------------


def convert(
    c: CallCompiler, v: Value, src_name: str | None, dst: t.Elementary, pos: n.Pos
) -> Value:
    """``SRC_TO_DST(v)`` (``src_name`` None: ``TO_DST``)."""
    src = t.base_of(v.type)
    if src_name is not None:
        declared = t.ELEMENTARY[src_name]
        if not t.assignable(v.type, declared, v.const):
            raise error_at(
                StTypeError, f"{src_name}_TO_{dst} needs a {src_name}, not {v.type}", pos
            )
        src = declared if getattr(src, "literal", False) else src
    if not isinstance(src, t.Elementary) or "string" in (src.kind, dst.kind):
        raise error_at(StTypeError, f"no conversion from {v.type} to {dst}", pos)
    code = _convert_code(c, v, src, dst)
    if v.const is not None:
        return c.fold(code, dst, [v], pos)
    c.ops += op_class(dst if dst.kind == "real" or src.kind != "real" else src)
    return Value(code, dst)


def _convert_code(c: CallCompiler, v: Value, src: t.Elementary, dst: t.Elementary) -> str:
    if dst.kind == "bool":
        c.lang.exact(v, None)
        return f"({v.code} != 0)"
    if dst.kind == "real":
        if src.kind == "bool":
            return "1.0" if v.const else "0.0" if v.const is not None else f"({v.code} + 0.0)"
        if src.kind == "real":
            return c.lang.r32(v.code) if dst == t.REAL and src != t.REAL else v.code
        return c.to_real(replace(v, type=src if src.kind == "int" else t.UDINT), dst)
    code = (
        c.lang.round_int(v.code)
        if src.kind == "real"
        else f"int({v.code})"
        if src.kind == "bool"
        else v.code
    )
    if src.kind in ("int", "time", "bool") and v.wrapped and dst.lo <= src.lo and src.hi <= dst.hi:
        return code
    return c.lang.wrap(code, dst)


# ---- standard functions -------------------------------------------------------


def _numeric(call: n.Call, args: list[Value], kinds: tuple[str, ...] = ("int", "real")) -> None:
    for v, a in zip(args, call.args, strict=True):
        if not t.is_kind(v.type, *kinds):
            raise error_at(
                StTypeError, f"{call.func.upper()} needs numbers, not {v.type}", a.value.pos
            )


def _common(call: n.Call, args: list[Value]) -> t.Elementary:
    typ = t.base_of(args[0].type)
    for v in args[1:]:
        typ = t.common_numeric(typ, t.base_of(v.type))
    return t.REAL if typ == t.ANY_REAL else t.DINT if typ == t.ANY_INT else typ


def _operands(c: CallCompiler, args: list[Value], typ: t.Elementary) -> list[str]:
    if typ.kind == "real":
        return [c.to_real(v, typ) for v in args]
    return [v.code if v.wrapped else c.lang.wrap(v.code, typ) for v in args]


def _result(c: CallCompiler, code: str, typ: t.IecType, args: list[Value], pos: n.Pos) -> Value:
    return c.fold(code, typ, args or [Value(code, typ)], pos)


def _selection(c: CallCompiler, code: str, typ: t.IecType, args: list[Value], pos: n.Pos) -> Value:
    """Result of MIN/MAX/LIMIT: within range, as ``_operands`` wraps all but constants."""
    v = _result(c, code, typ, args, pos)
    fits = all(not isinstance(a.const, int) or t.fits(a.const, typ) for a in args)
    return Value(v.code, v.type, v.const, v.wrapped or (typ.kind != "time" and fits))


def _abs(c: CallCompiler, call: n.Call, args: list[Value]) -> Value:
    _numeric(call, args)
    typ = _common(call, args)
    (code,) = _operands(c, args, typ)
    v = _result(c, f"abs({code})", typ, args, call.pos)
    return Value(v.code, v.type, v.const, typ.kind == "real")


def _math_fn(name: str) -> Handler:
    def handler(c: CallCompiler, call: n.Call, args: list[Value]) -> Value:
        _numeric(call, args)
        typ = t.LREAL if t.base_of(args[0].type) == t.LREAL else t.REAL
        code = c.lang.math(_MATH[name], c.to_real(args[0], typ))
        if typ == t.REAL:  # a square root or logarithm of a REAL is never below 2**-126
            code = c.lang.r32(code, small_exact=name in ("SQRT", "LN", "LOG"))
        return _result(c, code, typ, args, call.pos)

    return handler


def _expt(c: CallCompiler, call: n.Call, args: list[Value]) -> Value:
    return c.power(n.Binary(call.pos, "**", call.args[0].value, call.args[1].value), *args)


def _ordered_type(call: n.Call, args: list[Value]) -> t.Elementary:
    """The type MIN, MAX and LIMIT compare in: numbers' common type, or TIME if all are."""
    if all(t.is_kind(v.type, "int", "real") for v in args):
        return _common(call, args)
    if all(t.is_kind(v.type, "time") for v in args):
        return t.TIME
    raise error_at(StTypeError, f"{call.func.upper()} cannot mix TIME and numbers", call.pos)


def _min_max(fn: str) -> Handler:
    def handler(c: CallCompiler, call: n.Call, args: list[Value]) -> Value:
        if len(args) < 2:
            raise error_at(StTypeError, f"{fn.upper()} takes at least 2 arguments", call.pos)
        _numeric(call, args, ("int", "real", "time"))
        typ = _ordered_type(call, args)
        code = c.lang.pick(fn == "min", _operands(c, args, typ), c.temp)
        return _selection(c, code, typ, args, call.pos)

    return handler


def _limit(c: CallCompiler, call: n.Call, args: list[Value]) -> Value:
    _numeric(call, args, ("int", "real", "time"))
    typ = _ordered_type(call, args)
    mn, x, mx = _operands(c, args, typ)
    code = c.lang.pick(True, [c.lang.pick(False, [x, mn], c.temp), mx], c.temp)
    return _selection(c, code, typ, args, call.pos)


def _sel(c: CallCompiler, call: n.Call, args: list[Value]) -> Value:
    g, a, b = args
    if not t.is_kind(g.type, "bool"):
        raise error_at(StTypeError, f"SEL needs a BOOL selector, not {g.type}", call.args[0].pos)
    typ = _pick_type(call, [a, b])
    ca, cb = (c.coerce(v, typ, call.pos, "in SEL") for v in (a, b))
    return _result(c, f"({cb} if {g.code} else {ca})", typ, args, call.pos)


def _mux(c: CallCompiler, call: n.Call, args: list[Value]) -> Value:
    if len(args) < 2:
        raise error_at(StTypeError, "MUX takes a selector and at least one input", call.pos)
    k, inputs = args[0], args[1:]
    if not t.is_kind(k.type, "int"):
        raise error_at(StTypeError, f"MUX needs an integer selector, not {k.type}", call.pos)
    typ = _pick_type(call, inputs)
    codes = [c.coerce(v, typ, call.pos, "in MUX") for v in inputs]
    if k.const is not None and not 0 <= k.const < len(inputs):
        raise error_at(
            StTypeError, f"MUX selector {k.const} outside 0..{len(inputs) - 1}", call.args[0].pos
        )
    c.lang.exact(k, call.pos)
    site = c.faults.add_site(Site(call.pos, c.label, "MUX", ((0, len(inputs) - 1),)))
    return _result(c, c.lang.mux(codes, k.code, site, c.temp), typ, args, call.pos)


def _pick_type(call: n.Call, args: list[Value]) -> t.IecType:
    if all(t.is_kind(v.type, "int", "real") for v in args):
        return _common(call, args)
    first = args[0].type
    if any(v.type != first for v in args):
        raise error_at(StTypeError, f"{call.func.upper()} inputs must have one type", call.pos)
    return first


def _trunc(c: CallCompiler, call: n.Call, args: list[Value]) -> Value:
    _numeric(call, args, ("real",))
    code = c.lang.wrap(c.lang.trunc_int(args[0].code), t.DINT)
    return _result(c, code, t.DINT, args, call.pos)


def _move(c: CallCompiler, call: n.Call, args: list[Value]) -> Value:
    return args[0]


def _shift(op: str) -> Handler:
    def handler(c: CallCompiler, call: n.Call, args: list[Value]) -> Value:
        _numeric(call, args, ("int",))
        typ = t.base_of(args[0].type)
        typ = t.DWORD if typ.literal else typ
        shift = args[1]
        c.lang.exact(shift, call.pos)
        if op == ">>":
            c.lang.exact(args[0], call.pos)
        count = shift.code
        if op == "<<" and t.base_of(shift.type).hi > 0xFFFF:  # no 2**31-bit intermediate value
            if shift.const is None:
                count = f"min({count}, {typ.bits})"
            elif shift.const > typ.bits:
                count = str(typ.bits)
        code = c.lang.shift(op, args[0].code, count)
        v = _result(c, code if op == ">>" else c.lang.wrap(code, typ), typ, args, call.pos)
        return Value(v.code, v.type, v.const, True)

    return handler


def _time(c: CallCompiler, call: n.Call, args: list[Value]) -> Value:
    return Value(c.lang.now(), t.TIME)


_STANDARD: dict[str, tuple[tuple[str, ...] | None, Handler]] = {
    "ABS": (("IN",), _abs),
    "EXPT": (("IN1", "IN2"), _expt),
    "MIN": (None, _min_max("min")),
    "MAX": (None, _min_max("max")),
    "LIMIT": (("MN", "IN", "MX"), _limit),
    "SEL": (("G", "IN0", "IN1"), _sel),
    "MUX": (None, _mux),
    "TRUNC": (("IN",), _trunc),
    "MOVE": (("IN",), _move),
    "SHL": (("IN", "N"), _shift("<<")),
    "SHR": (("IN", "N"), _shift(">>")),
    "TIME": ((), _time),
    **{name: (("IN",), _math_fn(name)) for name in _MATH},
}
