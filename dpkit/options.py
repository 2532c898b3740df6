"""Numeric command-line options, checked as they are parsed.

Every numeric option of every command takes ``action=within(low, high)``: a value that is
not finite or lies outside its range is refused at once, in one line naming the option
and the value (exit status 2), before anything is built from it (a heading step of
1e-9 deg would otherwise be a list of 3.6e11 headings).
"""

from __future__ import annotations

import argparse
import math
from typing import Any

SPEED_RANGE = (0.01, 1000.0)
"""The slowest and the fastest real-time factor a command takes (``--speed``)."""
WORKERS_RANGE = (1, 256)
"""How many worker processes a command may start (``--workers``)."""


def _interval(low: float, high: float, low_open: bool, high_open: bool) -> str:
    return f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"


def within(
    low: float, high: float, *, low_open: bool = False, high_open: bool = False
) -> type[argparse.Action]:
    """An argparse ``action`` (with ``type=float`` or ``type=int``) that stores a finite
    number in ``[low, high]`` and refuses any other.

    Parameters
    ----------
    low, high : float
        The range, in the option's own unit.
    low_open, high_open : bool
        Whether ``low`` (``high``) itself is outside the range.

    Returns
    -------
    type
        The action class; its refusal is ``error: OPTION VALUE: must be a finite number
        in [low, high]`` on stderr and exit status 2.
    """

    class Within(argparse.Action):
        def __call__(
            self,
            parser: argparse.ArgumentParser,
            namespace: argparse.Namespace,
            value: Any,
            option_string: str | None = None,
        ) -> None:
            inside = math.isfinite(value) and (
                (low < value if low_open else low <= value)
                and (value < high if high_open else value <= high)
            )
            if not inside:
                whole = isinstance(value, int)
                kind, shown = (
                    ("a whole number", value) if whole else ("a finite number", f"{value:g}")
                )
                where = _interval(low, high, low_open, high_open)
                parser.exit(2, f"error: {option_string} {shown}: must be {kind} in {where}\n")
            setattr(namespace, self.dest, value)

    return Within
