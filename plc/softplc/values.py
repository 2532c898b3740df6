"""The compiled value of an expression and the code helpers every compiler step shares."""

from __future__ import annotations

import math
from dataclasses import dataclass

from . import iectypes as t

BIN, WORD, FLOAT = 1, 1 << 32, 1 << 64  # packed operation counters


def unpack_ops(ops: int) -> tuple[int, int, int]:
    """Packed operation counts as (binary, word, float)."""
    return ops & (WORD - 1), (ops >> 32) & (WORD - 1), ops >> 64


@dataclass(frozen=True)
class Value:
    """A compiled expression.

    ``const`` is its compile-time value (``None`` if not constant); ``wrapped`` tells an
    integer value is certainly within its type's range (else a store must wrap it), and
    ``bits`` bounds an unwrapped one: ``|value| <= 2**bits`` (``None``: unknown).
    REAL values are always already rounded to float32.
    """

    code: str
    type: t.IecType
    const: object = None
    wrapped: bool = True
    bits: int | None = None


UNKNOWN_BITS = 1 << 10


def magnitude(v: Value) -> int:
    """A bound on the bits of an integer value: ``|value| <= 2**magnitude(v)``."""
    if isinstance(v.const, int):
        return max(1, abs(v.const).bit_length())
    base = t.base_of(v.type)
    if v.wrapped and isinstance(base, t.Elementary) and base.kind in ("int", "time", "bool"):
        return max(1, base.bits - 1 if base.signed else base.bits)
    return UNKNOWN_BITS if v.bits is None else v.bits


def op_class(typ: t.IecType) -> int:
    """The operation counter (BIN, WORD or FLOAT) for operations on ``typ``."""
    if t.is_kind(typ, "bool"):
        return BIN
    return FLOAT if t.is_kind(typ, "real") else WORD


def const_code(value: object) -> str:
    """Python source of a constant."""
    if isinstance(value, float) and not math.isfinite(value):
        return f"float('{value}')"
    text = repr(value)
    return f"({text})" if text.startswith("-") else text


def wrap_code(code: str, typ: t.Elementary) -> str:
    """Expression wrapping integer ``code`` two's-complement into ``typ``."""
    mask = (1 << typ.bits) - 1
    if typ.signed:
        half = 1 << (typ.bits - 1)
        return f"((({code}) + {half} & {mask}) - {half})"
    return f"(({code}) & {mask})"


def wrap_value(value: int, typ: t.Elementary) -> int:
    mask = (1 << typ.bits) - 1
    value &= mask
    return value - (1 << typ.bits) if typ.signed and value >> (typ.bits - 1) else value
