"""How the soft-PLC types an untyped real literal (``0.5``) inside a calculation.

``codesys``
    As CODESYS V3 (and so ABB Automation Builder for the AC500 V3) documents typed
    literals: calculations with REAL and LREAL constants always use LREAL. ``rDeg * 0.5``
    is an LREAL product, and the rest of that expression follows in LREAL; storing the
    result in a REAL rounds it once (CODESYS converts LREAL to REAL implicitly).
``iec``
    The literal takes the type of the other operand (IEC 61131-3's ANY_REAL literal), so
    ``rDeg * 0.5`` is a REAL product with the literal rounded to REAL first.

A typed literal (``REAL#0.5``) or a named REAL constant is REAL in both, which is why the
shipped ST uses only those (``hil-bench plc check`` finds the others).

The setting covers the arithmetic operators and comparisons. A literal argument of a
standard function (``SQRT(2.0)``, ``MAX(0.0, r)``) takes the other arguments' type in both
(for MIN, MAX, LIMIT and SEL the result is the same either way); and some targets compile
LREAL itself as REAL, which neither dialect models.
"""

from __future__ import annotations

DIALECTS = ("codesys", "iec")
DEFAULT_DIALECT = "codesys"  # the AC500 V3's compiler is CODESYS V3
BACKENDS = ("compiled", "python")
"""What runs the scans: ``compiled``, numba code over flat state (the default for ST read
from files); ``python``, the semantic reference (the default for ST given as text: a numba
compile costs seconds, and text is not cached)."""


def check_dialect(dialect: str) -> str:
    """``dialect`` if it is one of :data:`DIALECTS`; raises ValueError naming them."""
    if dialect not in DIALECTS:
        raise ValueError(f"unknown dialect {dialect!r} (one of {', '.join(DIALECTS)})")
    return dialect
