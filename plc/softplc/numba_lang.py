"""The code of the ``compiled`` backend: numba-compilable Python over the flat state.

Values are float64 (REAL rounded to float32 after every operation by ``_r32``), int64 and
bool; arrays, STRUCTs and FB instances are slot numbers in the state arrays ``F``, ``K``
and ``B`` (:mod:`.layout`). Integer intermediates are int64, which wrap where the Python
backend's are exact; that only matters where the exact value is used (a comparison, a
division, a conversion, an index), so there an intermediate that could pass 63 bits makes
the program :class:`NotCompilableError` and it runs on the Python backend.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from . import iectypes as t
from . import nodes as n
from .emitter import Emitter
from .errors import NotCompilableError
from .lang import IndexPart, PyLang
from .layout import (
    NOW,
    OPS_BIN,
    OPS_FLOAT,
    OPS_WORD,
    Layout,
    buffer,
    by_reference,
    is_scalar,
)
from .numba_helpers import FOLD, MATH
from .runtime import Faults, Site
from .symbols import PouInfo, Var
from .values import Value, const_code, magnitude, unpack_ops, wrap_code

_INT64 = (-(1 << 63), (1 << 63) - 1)


class NumbaLang(PyLang):
    """Writes the numba code of one project.

    Parameters
    ----------
    layout
        The slots of the project's variables.
    faults
        The project's runtime-error sites.
    out
        The emitter of the code (a fault's site is the origin of the line being written).
    """

    name = "compiled"

    def __init__(self, layout: Layout, faults: Faults, out: Emitter) -> None:
        self.layout = layout
        self.model = layout.model
        self.faults = faults
        self.out = out
        self.label = ""
        self.strings: dict[str, str] = {}  # value -> its name in the module

    def fold_namespace(self) -> dict[str, object]:
        return {**FOLD, **{name: value for value, name in self.strings.items()}}

    def _site(self, what: str) -> int:
        return self.faults.add_site(Site(self.out.origin, self.label, what, ()))

    # ---- values -------------------------------------------------------------
    def const(self, value: object) -> str:
        if isinstance(value, str):
            return self.strings.setdefault(value, f"_S{len(self.strings)}")
        if isinstance(value, float) and not math.isfinite(value):
            return "_NAN" if math.isnan(value) else "_INF" if value > 0 else "(-_INF)"
        if isinstance(value, int) and not _INT64[0] <= value <= _INT64[1]:
            raise NotCompilableError(f"integer constant {value} beyond 64 bits")
        return const_code(value)

    def wrap(self, code: str, typ: t.Elementary) -> str:
        if typ.bits < 64:
            return wrap_code(code, typ)
        if not typ.signed:
            raise NotCompilableError(f"{typ} (unsigned 64-bit)")
        return code  # int64 arithmetic wraps at 64 bits

    def r32(self, code: str, small_exact: bool = False) -> str:
        return f"_r32({code})"

    def exact(self, v: Value, pos: n.Pos | None) -> None:
        if t.is_kind(v.type, "int", "time") and not v.wrapped and magnitude(v) > 62:
            where = () if pos is None else (pos.file, pos.line, pos.column)
            raise NotCompilableError("an integer intermediate may pass 64 bits", *where)

    # ---- variables ------------------------------------------------------------
    def _slot(self, address: str, typ: t.IecType, var: Var | None = None) -> str:
        """The code of the value at slot ``address``: a scalar, or a slot number."""
        if is_scalar(typ):
            base = t.base_of(typ)
            if base.kind == "int" and base.bits == 64 and not base.signed:
                raise NotCompilableError(f"{base} (unsigned 64-bit)")
            return f"{buffer(typ)}[{address}]"
        if var is not None and by_reference(var, self.model):
            return f"K[{address}]"
        return f"({address})"

    def own_var(self, var: Var, self_code: str | None) -> str:
        typ = self.model.var_type(var)
        if self_code is None or var.kind == "VAR_TEMP":
            if is_scalar(typ):
                return var.py
            if var.kind == "RESULT":
                raise NotCompilableError("a FUNCTION returning an array or STRUCT")
            if var.kind == "VAR_IN_OUT":
                return var.py  # the slot number passed
            return str(self.layout.frame(var)[0])
        return self.instance_member(self_code, var.owner, var)

    def global_var(self, var: Var) -> str:
        return self._slot(str(self.layout.globals[var]), self.model.var_type(var))

    def instance_member(self, inst: str, pou: PouInfo, var: Var) -> str:
        offset, typ, _ = self.layout.members(pou.type)[var.py]
        return self._slot(f"{inst} + {offset}", typ, var)

    def field(self, owner: str, typ: t.StructType, name_key: str) -> str:
        offset, ftype, _ = self.layout.members(typ)[f"v_{name_key}"]
        return self._slot(f"{owner} + {offset}", ftype)

    def element(self, array: str, typ: t.ArrayType, offset: str) -> str:
        size = self.layout.size(typ.element)
        scaled = f"({offset})" if size == 1 else f"({offset}) * {size}"
        return self._slot(f"{array} + {scaled}", typ.element)

    def offset(
        self, parts: list[IndexPart], site: Callable[[], int], temp: Callable[[], str]
    ) -> str:
        if all(unchecked is not None for *_, unchecked in parts):
            return super().offset(parts, site, temp)
        if len(parts) > 3:
            raise NotCompilableError(f"an array of {len(parts)} dimensions (at most 3)")
        args = ", ".join(f"{code}, {lo}, {hi}, {stride}" for code, lo, hi, stride, _ in parts)
        return f"_ix{len(parts)}(K, {site()}, {args})"

    def program(self, pou: PouInfo) -> str:
        return str(self.layout.programs[pou])

    # ---- operators and functions ------------------------------------------------
    def arith(self, op: str, a: str, b: str) -> str:
        if op == "/":
            return f"_fdiv(K, {self._site('division')}, {a}, {b})"
        return super().arith(op, a, b)

    def idiv(self, a: str, b: str, small: bool) -> str:
        return f"_idiv{'s' if small else ''}(K, {self._site('division')}, {a}, {b})"

    def imod(self, a: str, b: str) -> str:
        return f"_imod(K, {self._site('MOD')}, {a}, {b})"

    def power(self, a: str, b: str) -> str:
        return f"_pow(K, {self._site('power')}, {a}, {b})"

    def math(self, fn: str, arg: str) -> str:
        return f"_math(K, {self._site(fn)}, {MATH.index(fn)}, {arg})"

    def round_int(self, code: str) -> str:
        return f"_round(K, {self._site('conversion')}, {code})"

    def trunc_int(self, code: str) -> str:
        return f"_trunc(K, {self._site('conversion')}, {code})"

    def shift(self, op: str, a: str, count: str) -> str:
        helper = "_shl" if op == "<<" else "_shr"
        return f"{helper}(K, {self._site('shift')}, {a}, {count})"

    def pick(self, smaller: bool, codes: list[str], temp: Callable[[], str]) -> str:
        kept = codes[0]
        for code in codes[1:]:
            kept = f"{'_pmin' if smaller else '_pmax'}({kept}, {code})"
        return kept

    def mux(self, codes: list[str], k: str, site: int, temp: Callable[[], str]) -> str:
        return f"({', '.join(codes)},)[_ix1(K, {site}, {k}, 0, {len(codes) - 1}, 1)]"

    def now(self) -> str:
        return f"K[{NOW}]"

    def call(self, pou: PouInfo, args: list[str]) -> str:
        return f"{pou.py}({', '.join(['F', 'K', 'B', *args])})"

    # ---- statements -------------------------------------------------------------
    def copy(self, dst: str, src: str, typ: t.IecType) -> str:
        return f"_copy(F, K, B, {dst}, {src}, {self.layout.size(typ)})"

    def call_body(self, pou: PouInfo, inst: str) -> str:
        return f"{pou.py}(F, K, B, {inst})"

    def count(self, ops: int, times: str | None = None) -> str:
        parts = []
        for slot, count in zip((OPS_BIN, OPS_WORD, OPS_FLOAT), unpack_ops(ops), strict=True):
            if count:
                parts.append(f"K[{slot}] += {count}" + ("" if times is None else f" * {times}"))
        return "; ".join(parts) if parts else "pass"

    def tick(self, work: str, site: int) -> str:
        return f"_tick(F, K, {work}, {site})"

    def globals_line(self, stored: list[str]) -> str:
        return ""

    def for_range(
        self, rng: str, bounds: tuple[str, str, str | None], sign: int, temp: Callable[[], str]
    ) -> list[str]:
        start, stop, step = bounds
        if step is None or sign:
            return super().for_range(rng, bounds, sign, temp)
        a, b, c = temp(), temp(), temp()  # evaluated in the Python backend's order
        return [
            f"{a} = {start}",
            f"{b} = {stop}",
            f"{c} = _step(K, {self._site('FOR loop')}, {step})",
            f"{rng} = range({a}, {b} + (1 if {c} > 0 else -1), {c})",
        ]

    def for_check(self, start: str, stop: str, step: str) -> str:
        return f"_forck(K, {self._site('FOR loop')}, {start}, {stop}, {step})"

    def for_head(self, target: str, rng: str, temp: Callable[[], str]) -> tuple[str, str | None]:
        k = temp()
        return f"for {k} in {rng}:", f"{target} = {k}"
