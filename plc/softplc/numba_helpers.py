"""The helpers the compiled backend's code calls, numba-compiled, and their Python twins.

Each faulting helper writes its error site (and a failed access its indices) into the
scan registers of ``K`` (:mod:`.layout`) before it raises, with the exception class and
message the Python backend's code raises at the same operation, so that the compiled
instance reports the same POU, file:line and text. :data:`FOLD` holds the Python twins
constant folding evaluates with, so a folded constant is the Python backend's value.
"""

from __future__ import annotations

import math
import time

import numba
import numpy as np

from .layout import (
    COST_BIN,
    COST_FLOAT,
    COST_WORD,
    INDEX,
    LIMIT_MS,
    OPS_BIN,
    OPS_FLOAT,
    OPS_WORD,
    SITE,
    START_S,
    TICK,
    WALL,
    WORK,
)
from .runtime import f32, idiv, imod
from .watchdog import TICK_WORK, ScanWatchdogError

jit = numba.njit(cache=True)
_TWO64 = 18446744073709551616.0
_TWO63 = 9223372036854775808.0


@jit
def _r32(x):
    return np.float64(np.float32(x))


@jit
def _fdiv(K, site, a, b):
    if b == 0.0:
        K[SITE] = site
        raise ZeroDivisionError("float division by zero")
    return a / b


@jit
def _trunc_div(a, b):
    q = abs(a) // abs(b)
    return -q if (a < 0) != (b < 0) else q


@jit
def _idivs(K, site, a, b):
    if b == 0:
        K[SITE] = site
        raise ZeroDivisionError("division by zero")
    return _trunc_div(a, b)


@jit
def _idiv(K, site, a, b):
    if b == 0:
        K[SITE] = site
        raise ZeroDivisionError("integer division or modulo by zero")
    return _trunc_div(a, b)


@jit
def _imod(K, site, a, b):
    if b == 0:
        K[SITE] = site
        raise ZeroDivisionError("integer modulo by zero")
    r = a % b
    return r - b if r != 0 and (a < 0) != (b < 0) else r


@jit
def _domain(K, site, r, x, can_overflow):
    """CPython's rule for a math function of one float: NaN from a number is a domain
    error, an infinity from a finite number an overflow (or a domain error)."""
    if math.isnan(r) and not math.isnan(x):
        K[SITE] = site
        raise ValueError("math domain error")
    if math.isinf(r) and math.isfinite(x):
        K[SITE] = site
        if can_overflow:
            raise OverflowError("math range error")
        raise ValueError("math domain error")
    return r


MATH = ("sqrt", "log", "log10", "exp", "sin", "cos", "tan", "asin", "acos", "atan")
"""The functions of :mod:`math` the ST's standard functions are, by their index in ``_math``."""


@jit
def _math(K, site, fn, x):
    """``math.<MATH[fn]>(x)`` with CPython's errors (``fn`` a constant of each call site)."""
    if fn == 0:
        r = math.sqrt(x)
    elif fn == 1:
        r = math.log(x)
    elif fn == 2:
        r = math.log10(x)
    elif fn == 3:
        r = math.exp(x)
    elif fn == 4:
        r = math.sin(x)
    elif fn == 5:
        r = math.cos(x)
    elif fn == 6:
        r = math.tan(x)
    elif fn == 7:
        r = math.asin(x)
    elif fn == 8:
        r = math.acos(x)
    else:
        r = math.atan(x)
    return _domain(K, site, r, x, fn == 3)


@jit
def _pow(K, site, a, b):
    """``math.pow`` with CPython's errors: for finite operands a NaN result or a zero
    to a negative power is a domain error, another infinity an overflow."""
    r = math.pow(a, b)
    if math.isfinite(a) and math.isfinite(b):
        if math.isnan(r):
            K[SITE] = site
            raise ValueError("math domain error")
        if math.isinf(r):
            K[SITE] = site
            if a == 0.0:
                raise ValueError("math domain error")
            raise OverflowError("math range error")
    return r


@jit
def _modular(K, site, r):
    """Integer-valued float ``r`` as an int64, modulo 2**64 beyond its range."""
    if math.isnan(r):
        K[SITE] = site
        raise ValueError("cannot convert float NaN to integer")
    if math.isinf(r):
        K[SITE] = site
        raise OverflowError("cannot convert float infinity to integer")
    if -_TWO63 <= r < _TWO63:
        return np.int64(r)
    m = np.fmod(r, _TWO64)
    if m >= _TWO63:
        m -= _TWO64
    elif m < -_TWO63:
        m += _TWO64
    return np.int64(m)


@jit
def _round(K, site, x):
    return _modular(K, site, np.rint(x))


@jit
def _trunc(K, site, x):
    return _modular(K, site, np.trunc(x))


@jit
def _shl(K, site, a, n):
    if n < 0:
        K[SITE] = site
        raise ValueError("negative shift count")
    return a << n if n < 64 else 0


@jit
def _shr(K, site, a, n):
    if n < 0:
        K[SITE] = site
        raise ValueError("negative shift count")
    if n < 64:
        return a >> n
    return -1 if a < 0 else 0


@jit
def _step(K, site, step):
    """A FOR's step, which ``range`` refuses if zero."""
    if step == 0:
        K[SITE] = site
        raise ValueError("range() arg 3 must not be zero")
    return step


@jit
def _forck(K, site, start, stop, step):
    """``runtime.for_check`` in 64 bits: the distances as uint64, which holds them exactly."""
    top = np.uint64(9223372036854775808)
    if step > 0:
        over = stop == 9223372036854775807
        size = np.uint64(step)
    else:
        over = stop == -9223372036854775808
        size = np.uint64(0) - np.uint64(step)
    if not over:
        end = stop + 1 if step > 0 else stop - 1
        if end >= start:
            span = np.uint64(end) - np.uint64(start)
        else:
            span = np.uint64(start) - np.uint64(end)
        over = span >= top - size
    if over:
        K[SITE] = site
        raise OverflowError("FOR range beyond 64 bits")


@jit
def _pmin(a, b):
    return b if a > b else a


@jit
def _pmax(a, b):
    return b if a < b else a


@jit
def _oob(K, site, i, lo, hi, dim):
    if not lo <= i <= hi:
        K[SITE] = site
        K[INDEX + dim] = i
        return True
    K[INDEX + dim] = i
    return False


@jit
def _ix1(K, site, i, lo, hi, s):
    if _oob(K, site, i, lo, hi, 0):
        raise IndexError("index out of bounds")
    return (i - lo) * s


@jit
def _ix2(K, site, i, lo, hi, s, j, lo2, hi2, s2):
    bad = _oob(K, site, i, lo, hi, 0)
    if _oob(K, site, j, lo2, hi2, 1) or bad:
        raise IndexError("index out of bounds")
    return (i - lo) * s + (j - lo2) * s2


@jit
def _ix3(K, site, i, lo, hi, s, j, lo2, hi2, s2, k, lo3, hi3, s3):
    bad = _oob(K, site, i, lo, hi, 0)
    bad = _oob(K, site, j, lo2, hi2, 1) or bad
    if _oob(K, site, k, lo3, hi3, 2) or bad:
        raise IndexError("index out of bounds")
    return (i - lo) * s + (j - lo2) * s2 + (k - lo3) * s3


@jit
def _copy(F, K, B, dst, src, n):
    """Copy the ``n`` slots from ``src`` on to ``dst`` (an array or STRUCT value)."""
    F[dst : dst + n] = F[src : src + n]
    K[dst : dst + n] = K[src : src + n]
    B[dst : dst + n] = B[src : src + n]


@jit
def _wall_s():
    with numba.objmode(now="float64"):
        now = time.perf_counter()
    return now


@jit
def _tick(F, K, work, site):
    """Pay ``work`` into the scan budget; past it, raise :class:`ScanWatchdogError`."""
    K[TICK] -= work
    if K[TICK] >= 0:
        return
    K[WORK] += TICK_WORK - K[TICK]
    K[TICK] = TICK_WORK
    if F[WALL] != 0.0:
        spent_ms = (_wall_s() - F[START_S]) * 1000.0
    else:
        ops_us = K[OPS_BIN] * F[COST_BIN] + K[OPS_WORD] * F[COST_WORD]
        ops_us += K[OPS_FLOAT] * F[COST_FLOAT]
        spent_ms = max(ops_us, K[WORK] * F[COST_WORD]) / 1000.0
    if spent_ms > F[LIMIT_MS]:
        K[SITE] = site
        raise ScanWatchdogError()


def _index_twin(K, site, *parts):
    """``_ix1`` for a constant MUX selector (constant array indices never reach it)."""
    offset = 0
    for d in range(0, len(parts), 4):
        i, lo, hi, s = parts[d : d + 4]
        if not lo <= i <= hi:
            raise IndexError("index out of bounds")
        offset += (i - lo) * s
    return offset


FOLD: dict[str, object] = {
    "K": np.zeros(INDEX + 4, np.int64),
    "_INF": math.inf,
    "_NAN": math.nan,
    "_r32": f32,
    "_fdiv": lambda K, site, a, b: a / b,
    "_idivs": lambda K, site, a, b: int(a / b),
    "_idiv": lambda K, site, a, b: idiv(a, b),
    "_imod": lambda K, site, a, b: imod(a, b),
    "_pow": lambda K, site, a, b: math.pow(a, b),
    "_round": lambda K, site, x: round(x),
    "_trunc": lambda K, site, x: int(x),
    "_shl": lambda K, site, a, n: a << n,
    "_shr": lambda K, site, a, n: a >> n,
    "_pmin": lambda a, b: b if a > b else a,
    "_pmax": lambda a, b: b if a < b else a,
    "_ix1": _index_twin,
    "_math": lambda K, site, fn, x: getattr(math, MATH[fn])(x),
}
"""Python twins of the helpers, for constant folding (the Python backend's semantics)."""

JITTED = tuple(
    name
    for name, value in list(globals().items())
    if isinstance(value, numba.core.registry.CPUDispatcher)
)
"""The names of the compiled helpers (what a generated module imports)."""
