"""Where a line stands in a text the test wrote: the independent answer to an error's
file:line."""

from __future__ import annotations


def line_of(text: str, marker: str) -> int:
    """1-based line of the only line of ``text`` holding ``marker``."""
    hits = [k for k, ln in enumerate(text.splitlines(), 1) if marker in ln]
    assert len(hits) == 1, marker
    return hits[0]
