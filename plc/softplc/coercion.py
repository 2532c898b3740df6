"""Values from outside (tags, tests) converted to the IEC type of the variable they set."""

from __future__ import annotations

import math
import operator

import numpy as np

from . import iectypes as t
from .errors import StTypeError
from .runtime import f32


def coerce(value: object, typ: t.IecType, path: str) -> bool | int | float | str:
    """``value`` converted to the Python value of IEC type ``typ``; raises StTypeError."""
    base = t.base_of(typ)
    if not isinstance(base, t.Elementary):
        raise StTypeError(f"'{path}' is a {typ}, not a scalar")
    if base.kind == "bool":
        if isinstance(value, (bool, int, np.bool_, np.integer)) and value in (0, 1):
            return bool(value)
        raise StTypeError(f"'{path}' is BOOL: {value!r} is not a BOOL (True/False/0/1)")
    if base.kind in ("int", "time"):
        try:
            number = operator.index(value)
        except TypeError:
            raise StTypeError(f"'{path}' is {typ}: {value!r} is not an integer") from None
        if isinstance(value, bool) or not t.fits(number, base):
            raise StTypeError(
                f"'{path}' is {typ}: {value!r} is outside its range {base.lo}..{base.hi}"
            )
        if isinstance(typ, t.EnumType) and number not in typ.values.values():
            raise StTypeError(f"'{path}' is {typ}: {number} is not one of its values")
        return number
    if base.kind == "real":
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise StTypeError(f"'{path}' is {typ}: {value!r} is not a number") from None
        return f32(number) if base == t.REAL and math.isfinite(number) else number
    if not isinstance(value, str):
        raise StTypeError(f"'{path}' is STRING: {value!r} is not a str")
    return value
