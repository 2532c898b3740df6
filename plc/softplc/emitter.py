"""Accumulates generated Python lines and the ST position each line comes from."""

from __future__ import annotations

from .nodes import Pos


class Emitter:
    """Lines of Python source, each tagged with the current ST origin."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self.origins: list[tuple[Pos, str] | None] = []
        self.origin: Pos | None = None
        self.label = ""

    def line(self, indent: int, text: str) -> int:
        """Append a line; returns its index."""
        self.lines.append("    " * indent + text)
        self.origins.append((self.origin, self.label) if self.origin else None)
        return len(self.lines) - 1

    def reserve(self, indent: int) -> int:
        """Append a placeholder line to be set by ``fill`` (dropped if never filled)."""
        return self.line(indent, "")

    def fill(self, index: int, text: str) -> None:
        self.lines[index] += text

    def truncate(self, length: int) -> None:
        """Drop every line from index ``length`` on."""
        del self.lines[length:], self.origins[length:]

    def dedent(self, start: int) -> None:
        """Move the lines from index ``start`` on one level left."""
        self.lines[start:] = [ln.removeprefix("    ") for ln in self.lines[start:]]

    @property
    def last(self) -> int:
        return len(self.lines) - 1

    def source(self) -> str:
        """The source, placeholders removed; origins are kept in step."""
        kept = [(ln, o) for ln, o in zip(self.lines, self.origins, strict=True) if ln.strip()]
        self.lines = [ln for ln, _ in kept]
        self.origins = [o for _, o in kept]
        return "\n".join(self.lines) + "\n"
