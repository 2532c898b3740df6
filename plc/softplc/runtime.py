"""Helpers the generated code calls, float32 rounding, and mapping of Python faults to ST."""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from types import TracebackType
from typing import TYPE_CHECKING

from .errors import StRuntimeError

if TYPE_CHECKING:
    from .nodes import Pos

CODE_FILE = "<softplc>"
_F32 = struct.Struct("<f")
_pack, _unpack = _F32.pack, _F32.unpack

# Veltkamp splitting of a float64 x at 2**29 + 1 (c = x * SPLIT, then c - (c - x)) leaves
# its 24 leading bits, rounded to nearest even: float32 rounding, valid while x is in the
# normal float32 range, checked on c * c (one chained comparison covers both signs), or
# zero; outside it (near the bounds with a margin of a few ulp of x) _f32 rounds. Below
# the normal range the split is also exact for a value with at most 24 significant bits
# and a multiple of 2**-149, as a sum or difference of two float32 numbers is: for those
# the check on the large side is enough (it also sends NaN and infinities to _f32).
SPLIT = 536870913.0
TINY2 = (2.0**-126 * SPLIT) ** 2
HUGE2 = (float.fromhex("0x1.fffffep+127") * SPLIT) ** 2


def f32(x: float) -> float:
    """``x`` rounded to the nearest IEEE float32 (ties to even), as a Python float."""
    try:
        return _unpack(_pack(x))[0]
    except OverflowError:
        return math.copysign(math.inf, x)


def round_real(x: float) -> float:
    """``x`` rounded to float32 as a REAL input is (the inline split, else :func:`f32`;
    non-finite values kept)."""
    c = x * SPLIT
    if TINY2 <= c * c <= HUGE2 or x == 0.0:
        return c - (c - x)
    return f32(x) if math.isfinite(x) else x


def f32_code(code: str, small_exact: bool = False) -> str:
    """Python expression rounding the value of expression ``code`` to float32 inline.

    ``small_exact``: a value of ``code`` below the normal float32 range is a float32
    subnormal already (a sum or difference of REALs), so only the large side is checked.
    """
    split = f"(_c := (_x := {code}) * {SPLIT!r}) * _c"
    normal = f"{split} <= {HUGE2!r}" if small_exact else f"{TINY2!r} <= {split} <= {HUGE2!r}"
    zero = "" if small_exact else " or _x == 0.0"
    return f"((_c - (_c - _x)) if {normal}{zero} else _f32(_x))"


def idiv(a: int, b: int) -> int:
    """Integer division truncating toward zero."""
    q = a // b
    return q + 1 if q < 0 and q * b != a else q


def imod(a: int, b: int) -> int:
    """Remainder with the sign of the dividend (IEC MOD)."""
    r = a % b
    return r - b if r and (a < 0) != (b < 0) else r


def for_check(start: int, stop: int, step: int) -> None:
    """Refuse a FOR range that 64-bit integers cannot count: the value after its last one
    (``end``: ``stop`` plus the step's sign) outside a LINT, or ``|end - start| + |step|``
    (what a 64-bit range computes its length with) beyond a LINT.

    Raises
    ------
    OverflowError
        ``FOR range beyond 64 bits`` (an arithmetic fault at the FOR).
    """
    end = stop + (1 if step > 0 else -1)
    if not -(2**63) <= end < 2**63 or abs(end - start) + abs(step) >= 2**63:
        raise OverflowError("FOR range beyond 64 bits")


def assign(dst: list | object, src: list | object) -> None:
    """Copy an array or STRUCT value into ``dst`` in place (deep for nested values)."""
    if isinstance(dst, list):
        if dst and (isinstance(dst[0], list) or hasattr(dst[0], "_set")):
            for d, s in zip(dst, src, strict=True):
                assign(d, s)
        else:
            dst[:] = src
    else:
        dst._set(src)


def clone(value: list | object) -> list | object:
    """A deep copy of an array or STRUCT value."""
    if isinstance(value, list):
        return [clone(v) for v in value] if value and not _scalar(value[0]) else list(value)
    return value._copy() if hasattr(value, "_copy") else value


def _scalar(value: object) -> bool:
    return isinstance(value, (bool, int, float, str))


@dataclass(frozen=True)
class Site:
    """Compile-time facts about an indexing or MUX site, for the runtime error message."""

    pos: Pos
    pou: str
    what: str
    dims: tuple[tuple[int, int], ...]


class Faults:
    """Runtime-error sites of one compiled project and the code-line → ST-position map."""

    def __init__(self) -> None:
        self.sites: list[Site] = []
        self.lines: dict[int, tuple[Pos, str]] = {}

    def add_site(self, site: Site) -> int:
        self.sites.append(site)
        return len(self.sites) - 1

    def out_of_bounds(self, site_id: int, *indices: int) -> None:
        """Raise the StRuntimeError for an index outside its bounds."""
        site = self.sites[site_id]
        shown = ", ".join(str(i) for i in indices)
        bounds = ", ".join(f"{lo}..{hi}" for lo, hi in site.dims)
        raise StRuntimeError(
            f"index [{shown}] outside the bounds [{bounds}] of {site.what} in {site.pou}",
            site.pos.file,
            site.pos.line,
            site.pos.column,
        )

    def at_site(self, site_id: int, what: str) -> StRuntimeError:
        """The StRuntimeError ``what`` at the site ``site_id`` (the compiled backend's)."""
        site = self.sites[site_id]
        return StRuntimeError(
            f"{what} in {site.pou}", site.pos.file, site.pos.line, site.pos.column
        )

    def translate(self, exc: BaseException) -> StRuntimeError:
        """An StRuntimeError for a Python exception raised by the generated code."""
        pos, pou = self._origin(exc.__traceback__)
        if isinstance(exc, ZeroDivisionError):
            what = "division by zero"
        elif isinstance(exc, RecursionError):
            what = "call nesting too deep (recursive call?)"
        elif isinstance(exc, (ValueError, OverflowError)):
            what = f"arithmetic fault ({exc})"
        else:
            what = f"internal fault {type(exc).__name__}: {exc}"
        if pos is None:
            return StRuntimeError(what)
        return StRuntimeError(f"{what} in {pou}", pos.file, pos.line, pos.column)

    def _origin(self, tb: TracebackType | None) -> tuple[Pos | None, str]:
        found: tuple[Pos | None, str] = (None, "")
        while tb is not None:
            if tb.tb_frame.f_code.co_filename == CODE_FILE and tb.tb_lineno in self.lines:
                found = self.lines[tb.tb_lineno]
            tb = tb.tb_next
        return found


def helpers(faults: Faults) -> dict[str, object]:
    """The names the generated code uses, for its global namespace."""
    return {
        "_f32": f32,
        "_idiv": idiv,
        "_imod": imod,
        "_assign": assign,
        "_clone": clone,
        "_oob": faults.out_of_bounds,
        "_forck": for_check,
        "_pow": math.pow,
        "_math": math,
        "_NOW": 0,
        "_OPS": 0,
    }
