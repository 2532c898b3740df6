"""Bit-identity of two runs' PLC outputs, and where they first diverge.

The outputs compared are the ``plc.<tag>`` columns of ``log.csv`` of every tag the PLC
writes (``dir: from_plc``) that is not a runtime status (``runtime: true``: scan counts
and cycle times, the PLC's cost, compared on their own). They are compared as the text
``log.csv`` holds, six significant digits, row by row: bit for bit as recorded. A
difference below the sixth digit in every row is not seen; in closed loop one grows past
it within a few scans.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from plc.tags import FROM_PLC, load_tags

PREFIX = "plc."


@dataclass(frozen=True)
class Divergence:
    """The first row where two logs' outputs differ: its time (s), the first tag that
    differs there (in column order), and both values as logged ("" where missing)."""

    t_s: float
    tag: str
    base: str
    new: str


def output_tags(tags_file: Path) -> list[str]:
    """The program's output tags of a tag file (not the runtime's status)."""
    return [t.tag for t in load_tags(tags_file) if t.direction == FROM_PLC and not t.runtime]


def first_divergence(base_log: Path, new_log: Path, tags: list[str]) -> Divergence | None:
    """Where the ``tags`` columns of two ``log.csv`` files first differ; None if never.

    A tag missing from one log differs at its first row; a log that ends earlier differs at
    the first row it lacks.
    """
    with open(base_log, encoding="utf-8") as fb, open(new_log, encoding="utf-8") as fn:
        head_b, head_n = (
            fb.readline().rstrip("\n").split(","),
            fn.readline().rstrip("\n").split(","),
        )
        cols_b = {name: k for k, name in enumerate(head_b)}
        cols_n = {name: k for k, name in enumerate(head_n)}
        pairs = [(tag, cols_b.get(PREFIX + tag), cols_n.get(PREFIX + tag)) for tag in tags]
        for line_b, line_n in _zip_longest(fb, fn):
            row_b = line_b.rstrip("\n").split(",") if line_b else None
            row_n = line_n.rstrip("\n").split(",") if line_n else None
            t_s = float((row_b or row_n)[0])
            for tag, kb, kn in pairs:
                vb = "" if row_b is None or kb is None else row_b[kb]
                vn = "" if row_n is None or kn is None else row_n[kn]
                if vb != vn:
                    return Divergence(t_s, tag, vb, vn)
    return None


def _zip_longest(a, b):
    """Lines of two files side by side, None for a file that has ended."""
    while True:
        x, y = a.readline(), b.readline()
        if not x and not y:
            return
        yield x or None, y or None
