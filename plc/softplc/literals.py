"""Decoding of literal tokens: based integers, reals, durations and typed literals."""

from __future__ import annotations

import math
import re

_HEX2 = re.compile(r"[0-9a-fA-F]{2}")
_DURATION = re.compile(r"(\d+(?:\.\d+)?)(ms|us|ns|d|h|m|s)")
_UNIT_MS = {
    "d": 86_400_000,
    "h": 3_600_000,
    "m": 60_000,
    "s": 1000,
    "ms": 1,
    "us": 1e-3,
    "ns": 1e-6,
}


def parse_int(text: str) -> int:
    """Value of a decimal or based (``16#FF``, ``2#1010``, ``8#17``) integer literal.

    Raises
    ------
    ValueError
        For a digit outside the base, no digits, or a base other than 2, 8 and 16.
    """
    text = text.replace("_", "")
    if "#" in text:
        base, digits = text.split("#", 1)
        if base not in ("2", "8", "16") or not digits.isalnum():
            raise ValueError(f"'{text}' is not a based integer")
        return int(digits, int(base))
    return int(text)


def parse_real(text: str) -> float:
    """Value of a real literal such as ``1.5E3``."""
    return float(text.replace("_", ""))


def parse_duration(text: str) -> int:
    """Milliseconds of a duration body such as ``1m30s``, ``1.5s`` or ``-500ms``.

    Raises
    ------
    ValueError
        If the text is not a duration.
    """
    body = text.replace("_", "").lower()
    sign = -1 if body.startswith("-") else 1
    body = body.lstrip("+-")
    pos, total = 0, 0.0
    for m in _DURATION.finditer(body):
        if m.start() != pos:
            break
        total += float(m.group(1)) * _UNIT_MS[m.group(2)]
        pos = m.end()
    if pos != len(body) or not body or not math.isfinite(total):
        raise ValueError(f"'{text}' is not a duration")
    return sign * round(total)


def parse_string(text: str) -> str:
    """Value of a quoted STRING literal with ``$`` escapes (``$N``, ``$'``, ``$0A``, ...).

    Raises
    ------
    ValueError
        For a ``$`` followed by neither an escape letter nor two hex digits.
    """
    escapes = {"$": "$", "'": "'", "L": "\n", "N": "\n", "P": "\f", "R": "\r", "T": "\t"}
    out, i, body = [], 0, text[1:-1]
    while i < len(body):
        ch = body[i]
        if ch == "$" and i + 1 < len(body):
            nxt = body[i + 1]
            if nxt.upper() in escapes:
                out.append(escapes[nxt.upper()])
                i += 2
                continue
            code = body[i + 1 : i + 3]
            if not _HEX2.fullmatch(code):
                raise ValueError(f"'${code}' is not an escape")
            out.append(chr(int(code, 16)))
            i += 3
            continue
        out.append(ch)
        i += 1
    return "".join(out)
