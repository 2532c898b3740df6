"""The target language of the code generator: every piece of code the compiler steps emit.

The expression, statement and FOR-loop compilers decide types, conversions, folding and
operation counts once, for every backend; what they write goes through a ``PyLang``:
this class writes the Python of the ``python`` backend, :class:`~.numba_lang.NumbaLang`
the numba-compilable code of the ``compiled`` one.
"""

from __future__ import annotations

import re
from collections.abc import Callable

from . import iectypes as t
from . import nodes as n
from .runtime import Faults, f32_code, helpers
from .symbols import PouInfo, Var
from .values import Value, const_code, wrap_code

_SIMPLE = re.compile(r"[A-Za-z_][\w.]*")  # a name or attribute chain: no call, no index

IndexPart = tuple[str, int, int, int, "str | None"]
"""One array index: its code, bounds lo and hi, stride, and its unchecked offset term."""


def copy_code(dst: str, src: str, typ: t.IecType) -> str:
    """Statement copying the array or STRUCT value ``src`` into ``dst`` (evaluated first)."""
    if isinstance(typ, t.StructType):
        return f"{dst}._set({src})"
    if isinstance(typ.element, (t.Elementary, t.EnumType)) and _SIMPLE.fullmatch(dst):
        return f"{dst}[:] = {src}"
    return f"_assign({dst}, {src})"


def clone_code(code: str, typ: t.IecType) -> str:
    """Expression of a deep copy of the array or STRUCT value ``code``."""
    if isinstance(typ, t.StructType):
        return f"{code}._copy()"
    if isinstance(typ, t.ArrayType) and isinstance(typ.element, (t.Elementary, t.EnumType)):
        return f"list({code})"
    return f"_clone({code})"


class PyLang:
    """The Python of the ``python`` backend (the semantic reference)."""

    name = "python"

    def fold_namespace(self) -> dict[str, object]:
        """Names constant code is evaluated with at compile time."""
        return helpers(Faults())

    # ---- values -------------------------------------------------------------
    def const(self, value: object) -> str:
        return const_code(value)

    def wrap(self, code: str, typ: t.Elementary) -> str:
        return wrap_code(code, typ)

    def r32(self, code: str, small_exact: bool = False) -> str:
        return f32_code(code, small_exact)

    def exact(self, v: Value, pos: n.Pos) -> None:
        """``v`` is used where its exact value counts (compare, divide, convert)."""

    # ---- variables ------------------------------------------------------------
    def own_var(self, var: Var, self_code: str | None) -> str:
        if self_code is None or var.kind == "VAR_TEMP":
            return var.py
        return f"{self_code}.{var.py}"

    def global_var(self, var: Var) -> str:
        return var.py

    def instance_member(self, inst: str, pou: PouInfo, var: Var) -> str:
        return f"{inst}.{var.py}"

    def field(self, owner: str, typ: t.StructType, name_key: str) -> str:
        return f"{owner}.v_{name_key}"

    def element(self, array: str, typ: t.ArrayType, offset: str) -> str:
        return f"{array}[{offset}]"

    def offset(
        self, parts: list[IndexPart], site: Callable[[], int], temp: Callable[[], str]
    ) -> str:
        """Flat offset of checked indices (``site()`` registers the error site)."""
        checks, terms, raw = [], [], []
        for code, lo, hi, stride, unchecked in parts:
            if unchecked is not None:
                term = unchecked
                raw.append(code)
            else:
                tmp = temp()
                checks.append(f"{lo} <= ({tmp} := {code}) <= {hi}")
                term = tmp if lo == 0 else f"({tmp} - {lo})" if lo > 0 else f"({tmp} + {-lo})"
                raw.append(tmp)
            terms.append(term if stride == 1 else f"{term} * {stride}")
        if not checks:
            return " + ".join(terms)
        # every index evaluated once (then ``_oob`` reports their temporaries): the code
        # of an index nested in an index must not appear twice, or it doubles per level
        test = checks[0] if len(checks) == 1 else " & ".join(f"({c})" for c in checks)
        return f"{' + '.join(terms)} if {test} else _oob({site()}, {', '.join(raw)})"

    def program(self, pou: PouInfo) -> str:
        return f"prg_{pou.py[2:]}"

    # ---- operators and functions ------------------------------------------------
    def arith(self, op: str, a: str, b: str) -> str:
        """A REAL/LREAL ``+ - * /`` (before any float32 rounding)."""
        return f"({a} {op} {b})"

    def idiv(self, a: str, b: str, small: bool) -> str:
        """Integer division truncating toward zero (``small``: both within 32 bits)."""
        return f"int({a} / {b})" if small else f"_idiv({a}, {b})"

    def imod(self, a: str, b: str) -> str:
        return f"_imod({a}, {b})"

    def power(self, a: str, b: str) -> str:
        return f"_pow({a}, {b})"

    def math(self, fn: str, arg: str) -> str:
        """A function of :mod:`math` (``sqrt``, ``log``, ...) of a float."""
        return f"_math.{fn}({arg})"

    def round_int(self, code: str) -> str:
        """A float rounded half to even to an (unwrapped) integer."""
        return f"round({code})"

    def trunc_int(self, code: str) -> str:
        return f"int({code})"

    def shift(self, op: str, a: str, count: str) -> str:
        return f"({a} {op} {count})"

    def pick(self, smaller: bool, codes: list[str], temp: Callable[[], str]) -> str:
        """``min`` (``smaller``) or ``max`` of ``codes`` inline, as the builtins decide:
        left to right, an operand replacing the one kept only if strictly smaller (larger)."""
        kept = codes[0]
        for code in codes[1:]:
            a, b = temp(), temp()
            kept = f"({b} if ({a} := {kept}) {'>' if smaller else '<'} ({b} := {code}) else {a})"
        return kept

    def mux(self, codes: list[str], k: str, site: int, temp: Callable[[], str]) -> str:
        tmp = temp()
        check = f"{tmp} if 0 <= ({tmp} := {k}) <= {len(codes) - 1} else _oob({site}, {tmp})"
        return f"({', '.join(codes)},)[{check}]"

    def now(self) -> str:
        return "_NOW"

    def call(self, pou: PouInfo, args: list[str]) -> str:
        return f"{pou.py}({', '.join(args)})"

    # ---- statements -------------------------------------------------------------
    def copy(self, dst: str, src: str, typ: t.IecType) -> str:
        """Statement copying the array or STRUCT value ``src`` into ``dst``."""
        return copy_code(dst, src, typ)

    def call_body(self, pou: PouInfo, inst: str) -> str:
        return f"{inst}.body()"

    def count(self, ops: int, times: str | None = None) -> str:
        """Statement adding packed ``ops`` (times ``times``) to the scan's counts."""
        return f"_OPS += {ops}" if times is None else f"_OPS += {ops} * {times}"

    def tick(self, work: str, site: int) -> str:
        """Statement paying ``work`` into the scan budget (see :mod:`~.watchdog`)."""
        return f"if (_TICK := _TICK - {work}) < 0: _watch({site})"

    def globals_line(self, stored: list[str]) -> str:
        return f"global {', '.join(['_OPS', '_TICK', *stored])}"

    def for_range(
        self, rng: str, bounds: tuple[str, str, str | None], sign: int, temp: Callable[[], str]
    ) -> list[str]:
        """Lines binding ``rng`` to the range of a FOR from its (start, stop, step) codes;
        ``sign`` is the constant step's sign, 0 if the step is not constant."""
        start, stop, step = bounds
        if step is None:
            return [f"{rng} = range({start}, {stop} + 1)"]
        if sign:
            return [f"{rng} = range({start}, {stop} {'+' if sign > 0 else '-'} 1, {step})"]
        tmp = temp()
        end = f"{stop} + (1 if ({tmp} := {step}) > 0 else -1)"
        return [f"{rng} = range({start}, {end}, {tmp})"]

    def for_check(self, start: str, stop: str, step: str) -> str:
        """Statement refusing a 64-bit FOR range that cannot be counted (``runtime.for_check``)."""
        return f"_forck({start}, {stop}, {step})"

    def for_head(self, target: str, rng: str, temp: Callable[[], str]) -> tuple[str, str | None]:
        """The ``for`` line over ``rng`` and the first line of its body, if any."""
        return f"for {target} in {rng}:", None


PY = PyLang()
