"""IEC 61131-3 data types and the implicit conversion rules between them."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Elementary:
    """An elementary type; ``kind`` is bool, int, real, time or string.

    ``literal`` marks the type of an untyped numeric literal (``ANY_INT``/``ANY_REAL``),
    which adapts to the type of the other operand or of the assignment target.
    """

    name: str
    kind: str
    bits: int = 0
    signed: bool = False
    literal: bool = False

    @property
    def lo(self) -> int:
        return -(1 << (self.bits - 1)) if self.signed else 0

    @property
    def hi(self) -> int:
        return (1 << (self.bits - 1)) - 1 if self.signed else (1 << self.bits) - 1

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class ArrayType:
    """``ARRAY[lo..hi, ...] OF element``, stored row-major in one flat Python list."""

    dims: tuple[tuple[int, int], ...]
    element: IecType

    @property
    def size(self) -> int:
        size = 1
        for lo, hi in self.dims:
            size *= hi - lo + 1
        return size

    def __str__(self) -> str:
        bounds = ", ".join(f"{lo}..{hi}" for lo, hi in self.dims)
        return f"ARRAY[{bounds}] OF {self.element}"


@dataclass(eq=False)
class StructType:
    """A user STRUCT; ``fields`` maps lower-case names to (declared name, type)."""

    name: str
    fields: dict[str, tuple[str, IecType]] = field(default_factory=dict)

    def __str__(self) -> str:
        return self.name


@dataclass(eq=False)
class EnumType:
    """A user enumeration, stored as its integer base type."""

    name: str
    base: Elementary
    values: dict[str, int] = field(default_factory=dict)

    def __str__(self) -> str:
        return self.name


@dataclass(eq=False)
class PouType:
    """The type of a FUNCTION_BLOCK instance (or a PROGRAM), filled in by ``symbols.py``."""

    name: str
    kind: str
    pou: object = None

    def __str__(self) -> str:
        return self.name


IecType = Elementary | ArrayType | StructType | EnumType | PouType


def _int(name: str, bits: int, signed: bool) -> Elementary:
    return Elementary(name, "int", bits, signed)


BOOL = Elementary("BOOL", "bool", 1)
SINT, INT, DINT, LINT = (
    _int(n, 8 << i, True) for i, n in enumerate(("SINT", "INT", "DINT", "LINT"))
)
USINT, UINT, UDINT, ULINT = (
    _int(n, 8 << i, False) for i, n in enumerate(("USINT", "UINT", "UDINT", "ULINT"))
)
BYTE, WORD, DWORD, LWORD = (
    _int(n, 8 << i, False) for i, n in enumerate(("BYTE", "WORD", "DWORD", "LWORD"))
)
REAL = Elementary("REAL", "real", 32, True)
LREAL = Elementary("LREAL", "real", 64, True)
TIME = Elementary("TIME", "time", 32, False)
STRING = Elementary("STRING", "string")
ANY_INT = Elementary("ANY_INT", "int", 64, True, literal=True)
ANY_REAL = Elementary("ANY_REAL", "real", 64, True, literal=True)

_ALL = (BOOL, SINT, INT, DINT, LINT, USINT, UINT, UDINT, ULINT, BYTE, WORD, DWORD, LWORD)
ELEMENTARY: dict[str, Elementary] = {t.name: t for t in (*_ALL, REAL, LREAL, TIME, STRING)}
_INT_LADDER = (SINT, USINT, INT, UINT, DINT, UDINT, LINT, ULINT)


def base_of(t: IecType) -> IecType:
    """The storage type: enums are their integer base, everything else itself."""
    return t.base if isinstance(t, EnumType) else t


def is_kind(t: IecType, *kinds: str) -> bool:
    t = base_of(t)
    return isinstance(t, Elementary) and t.kind in kinds


def fits(value: int, t: Elementary) -> bool:
    return t.lo <= value <= t.hi


def common_int(a: Elementary, b: Elementary) -> Elementary:
    """Result type of integer arithmetic: the smallest type holding both operand ranges."""
    if a.literal:
        return b
    if b.literal or a == b:
        return a
    for t in _INT_LADDER:
        if t.lo <= min(a.lo, b.lo) and max(a.hi, b.hi) <= t.hi:
            return t
    return LINT


def common_numeric(a: Elementary, b: Elementary) -> Elementary:
    """Result type of arithmetic between two numeric (int or real) types."""
    if a.kind == b.kind == "int":
        return common_int(a, b)
    if a.kind == b.kind == "real":
        if a.literal:
            return b
        if b.literal:
            return a
        return LREAL if LREAL in (a, b) else REAL
    real = a if a.kind == "real" else b
    return REAL if real.literal else real


def assignable(src: IecType, dst: IecType, const: object = None) -> bool:
    """Whether a value of type ``src`` may be stored in ``dst`` without explicit conversion.

    Widening only: integers into integer types holding their whole range (a constant
    into any type holding its value), integers into REAL/LREAL, REAL into LREAL; an
    enumeration value into an integer type holding its base type.
    """
    if src == dst:
        return True
    if isinstance(dst, EnumType):
        return False
    src = base_of(src)
    if isinstance(src, ArrayType) and isinstance(dst, ArrayType):
        return src.dims == dst.dims and src.element == dst.element
    if not (isinstance(src, Elementary) and isinstance(dst, Elementary)):
        return False
    if src.kind == "int" and dst.kind == "int":
        if isinstance(const, int):
            return fits(const, dst)
        return not src.literal and dst.lo <= src.lo and src.hi <= dst.hi
    if src.kind == "int" and dst.kind == "real":
        return True
    if src.kind == dst.kind == "real":
        return src.literal or dst == LREAL or src == dst
    return src.kind == dst.kind and src.kind in ("bool", "time", "string")
