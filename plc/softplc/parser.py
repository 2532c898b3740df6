"""Parsing ST text into AST items with the lark LALR parser of ``st.lark``."""

from __future__ import annotations

from functools import cache
from pathlib import Path

from lark import Lark, Tree, UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken
from lark.exceptions import VisitError

from . import nodes as n
from .errors import StError, StSyntaxError
from .source import Source, check_size, strip_comments
from .transformer import AstBuilder

_TOKEN_NAMES = {
    "SEMICOLON": "';'", "COLON": "':'", "LPAR": "'('", "RPAR": "')'", "LSQB": "'['",
    "RSQB": "']'", "COMMA": "','", "DOT": "'.'", "IDENT": "a name", "$END": "end of file",
    "INT_LIT": "an integer", "REAL_LIT": "a real number",
}  # fmt: skip
MAX_DEPTH = 150  # parse-tree levels; the regulator needs 21, the recursive compiler ~4 frames each


@cache
def _parser() -> Lark:
    """The LALR parser; its tables are kept in the compile cache (lark checks that they
    are of this grammar and lark version), which saves building them in each process."""
    from .compile_cache import cache_dir  # a leaf module at import time (no cycle)

    grammar = (Path(__file__).with_name("st.lark")).read_text(encoding="utf-8")
    options = {"parser": "lalr", "propagate_positions": True, "maybe_placeholders": True}
    tables = cache_dir() / "st-grammar.lark-cache"
    try:
        tables.parent.mkdir(parents=True, exist_ok=True)
        return Lark(grammar, cache=str(tables), **options)
    except OSError:  # a read-only cache folder: build the tables each time
        return Lark(grammar, **options)


def parse_source(src: Source) -> list[n.Item]:
    """AST items (POUs, type definitions, global blocks) of one source.

    Raises
    ------
    StSyntaxError
        With the position of the first token the grammar does not accept, or of the first
        limit of :mod:`.source` the text passes.
    """
    check_size(src)
    text = strip_comments(src)
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as exc:
        raise _syntax_error(exc, text, src.name) from None
    _check_depth(tree, src.name)
    try:
        items = AstBuilder(src.name, src.gvl).transform(tree)
    except VisitError as exc:
        if isinstance(exc.orig_exc, StError):
            raise exc.orig_exc from None
        raise
    return _flatten(items)


def _check_depth(tree: Tree, file: str) -> None:
    """Raise StSyntaxError at the first construct nested deeper than ``MAX_DEPTH`` levels
    (expressions and statements), before the recursive transformer and compiler see it."""
    stack = [(tree, 1, 1, 1)]
    while stack:
        node, depth, line, column = stack.pop()
        line, column = getattr(node.meta, "line", line), getattr(node.meta, "column", column)
        if depth > MAX_DEPTH:
            raise StSyntaxError(
                f"nested too deeply (more than {MAX_DEPTH} levels of statements and operators)",
                file,
                line,
                column,
            )
        stack.extend((c, depth + 1, line, column) for c in node.children if isinstance(c, Tree))


def _flatten(items: list) -> list[n.Item]:
    out: list[n.Item] = []
    for item in items:
        out.extend(item if isinstance(item, list) else [item])
    return out


def _syntax_error(exc: UnexpectedInput, text: str, file: str) -> StSyntaxError:
    line, column = exc.line, exc.column
    if isinstance(exc, UnexpectedToken):
        tok = exc.token
        if tok.type == "$END":
            line, column = _end_position(text)
            found = "end of file"
        else:
            found = f"'{tok}'"
        expected = sorted(_TOKEN_NAMES.get(t, _keyword(t)) for t in exc.expected)
        hint = f"; expected {', '.join(expected[:8])}" if len(expected) <= 8 else ""
        return StSyntaxError(f"syntax error: unexpected {found}{hint}", file, line, column)
    if isinstance(exc, UnexpectedCharacters):
        char = text[exc.pos_in_stream] if exc.pos_in_stream < len(text) else "?"
        return StSyntaxError(f"syntax error: unexpected character '{char}'", file, line, column)
    if isinstance(exc, UnexpectedEOF):
        line, column = _end_position(text)
    return StSyntaxError("syntax error: unexpected end of file", file, line, column)


def _keyword(terminal: str) -> str:
    return terminal if terminal.isupper() and not terminal.startswith("__") else repr(terminal)


def _end_position(text: str) -> tuple[int, int]:
    stripped = text.rstrip()
    line = stripped.count("\n") + 1
    return line, len(stripped) - (stripped.rfind("\n") + 1) + 1
