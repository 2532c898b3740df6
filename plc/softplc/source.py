"""Loading ST sources and blanking out comments and pragmas (line/column preserving)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from .errors import StSyntaxError

MAX_SOURCE = 4_000_000
"""Characters of one source (file or text); the regulator's largest file has 16,000."""
MAX_STRING = 65_535
"""Characters of a string literal between its quotes (CODESYS' longest STRING)."""
MAX_NAME = 255
"""Characters of a name or a number literal: a run of letters, digits, ``_``, ``#``, ``.``."""

_TOKEN = re.compile(r"\(\*|\*\)|//|\{|'|\"")
_NOT_NEWLINE = re.compile(r"[^\n]")
_LONG_WORD = re.compile(rf"[\w#.]{{{MAX_NAME + 1},}}")


@dataclass(frozen=True)
class Source:
    """One ST text: its display name, the GVL name its VAR_GLOBAL blocks get, and its text."""

    name: str
    gvl: str
    text: str


def load_sources(spec: str | Path) -> list[Source]:
    """Sources of a folder (all ``*.st``, sorted), a file (``.st``, or ``.xml``: a PLCopen XML
    project, one source per object), or ST source text.

    A ``str`` without any whitespace is taken as a path, anything else as ST text.
    """
    if is_source_text(spec):
        return [Source("<string>", "GVL", str(spec))]
    path = Path(spec)
    if path.is_dir():
        files = sorted(path.glob("*.st"))
        if not files:
            raise StSyntaxError(f"no *.st files in folder '{path}'")
        return [_read(f) for f in files]
    if not path.is_file():
        raise StSyntaxError(f"no such ST file or folder '{path}'")
    if path.suffix.lower() == ".xml":
        from .plcopen_import import read_sources  # the importer builds Sources itself

        return read_sources(path)
    return [_read(path)]


def is_source_text(spec: str | Path) -> bool:
    """Whether ``load_sources`` takes ``spec`` as ST text rather than a path."""
    return isinstance(spec, str) and (not spec or any(c.isspace() for c in spec))


def _read(path: Path) -> Source:
    with path.open(encoding="utf-8-sig") as f:
        text = f.read(MAX_SOURCE + 1)  # never more: the file may be a device or huge
    return Source(str(path), path.stem, text)


def check_size(src: Source) -> None:
    """Raise StSyntaxError at the first line of ``src`` if it is longer than ``MAX_SOURCE``."""
    if len(src.text) > MAX_SOURCE:
        raise StSyntaxError(f"source longer than {MAX_SOURCE} characters", src.name, 1, 1)


def strip_comments(src: Source) -> str:
    """The text with ``(* *)`` (nestable), ``//`` comments and ``{ }`` pragmas blanked.

    Every blanked character becomes a space, newlines are kept, so positions reported by
    the parser are those of the original text.

    Raises
    ------
    StSyntaxError
        At an unclosed comment or pragma, at a string literal longer than ``MAX_STRING``
        or a name or number longer than ``MAX_NAME`` (before the lexer reads it).
    """
    text = src.text
    out: list[str] = []
    pos = 0
    while True:
        m = _TOKEN.search(text, pos)
        if m is None:
            out.append(_checked_code(text, pos, len(text), src))
            return "".join(out)
        out.append(_checked_code(text, pos, m.start(), src))
        tok, start = m.group(), m.start()
        if tok == "//":
            end = text.find("\n", start)
            end = len(text) if end < 0 else end
        elif tok == "(*":
            end = _comment_end(text, start, src)
        elif tok == "{":
            end = text.find("}", start) + 1
            if end == 0:
                raise _unclosed(text, start, src, "pragma '{'")
        elif tok in "'\"":
            end = _string_end(text, start, tok)
            if end - start > MAX_STRING + 2:
                message = f"string literal longer than {MAX_STRING} characters"
                raise StSyntaxError(message, src.name, *_position(text, start))
            out.append(text[start:end])
            pos = end
            continue
        else:
            raise _unclosed(text, start, src, "'*)' without an opening '(*'")
        out.append(_NOT_NEWLINE.sub(" ", text[start:end]))
        pos = end


def _comment_end(text: str, start: int, src: Source) -> int:
    depth, pos = 0, start
    pattern = re.compile(r"\(\*|\*\)")
    while True:
        m = pattern.search(text, pos)
        if m is None:
            raise _unclosed(text, start, src, "comment '(*'")
        depth += 1 if m.group() == "(*" else -1
        pos = m.end()
        if depth == 0:
            return pos


def _string_end(text: str, start: int, quote: str) -> int:
    pos = start + 1
    while pos < len(text) and text[pos] not in (quote, "\n"):
        pos += 2 if text[pos] == "$" else 1
    return min(pos + 1, len(text))


def _checked_code(text: str, start: int, end: int, src: Source) -> str:
    """``text[start:end]`` (code between comments and strings), refused at a name or
    number longer than ``MAX_NAME``."""
    m = _LONG_WORD.search(text, start, end)
    if m is not None:
        message = f"name or literal longer than {MAX_NAME} characters"
        raise StSyntaxError(message, src.name, *_position(text, m.start()))
    return text[start:end]


def _position(text: str, start: int) -> tuple[int, int]:
    line = text.count("\n", 0, start) + 1
    return line, start - (text.rfind("\n", 0, start) + 1) + 1


def _unclosed(text: str, start: int, src: Source, what: str) -> StSyntaxError:
    message = what if what.startswith("'") else f"unclosed {what}"
    return StSyntaxError(message, src.name, *_position(text, start))
