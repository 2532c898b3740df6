"""Mutations of YAML input files, as hypothesis strategies, for the file fuzzers.

Two kinds, both applied to a known-good file:

- structural (:func:`data_mutations`): on the parsed document, then dumped back to YAML:
  delete a key or list item, replace a value by one of another type (string, list,
  mapping, null, huge or negative number, NaN, infinity, bool, date), replace a number
  by an edge one, rename a key, insert a junk key, wrap a value in a list or a mapping;
- textual (:func:`text_mutations`): on the bytes of the file: truncate, insert random
  characters or bytes, duplicate or delete a line (duplicate keys), break a line's
  indentation, insert a snippet of hostile YAML (complex keys, merge keys, aliases,
  tags, tabs, document markers).

:func:`mutated_file` draws either, or both, one to three times over. :func:`data_nudges`
changes one value within its type (or deletes an entry), which mostly keeps a file valid,
for the code behind the validation.
"""

from __future__ import annotations

import copy
import datetime
import math
from collections.abc import Callable
from typing import Any

import yaml
from hypothesis import strategies as st

Path_ = tuple[Any, ...]
"""The keys and list indices from the document's root to a node."""

# ------------------------------------------------------------------ values
_names = st.text(alphabet="abcdefghijklmnopqrstuvwxyz_0123456789", min_size=1, max_size=12)
junk_keys = st.one_of(
    _names,
    st.text(max_size=12),
    st.integers(-5, 5),
    st.sampled_from(["", "null", "true", "~", "<<", "extends", "tags", "name", "1.5", "-"]),
)
"""Keys a file might hold by mistake: names, any text, numbers, YAML-significant words."""

junk_values = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**6), 10**6),
    st.sampled_from([0, -1, 1, 2**31, 2**63, 10**400, -(10**400), 1e308, -1e308, 5e-324]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([math.nan, math.inf, -math.inf]),
    st.text(max_size=20),
    st.sampled_from(["", "psv", "sil", "to_plc", "REAL", "../x.yaml", "/", ".", "a\nb"]),
    st.dates(min_value=datetime.date(1900, 1, 1), max_value=datetime.date(2100, 1, 1)),
    st.lists(st.one_of(st.integers(-3, 3), st.floats(allow_nan=True), _names), max_size=4),
    st.dictionaries(_names, st.one_of(st.integers(-3, 3), _names, st.none()), max_size=3),
)
"""Values of every type YAML can hold, and the edges of each."""

SNIPPETS = (
    "? [a, b]\n: 1\n",
    "? {a: 1}\n: 2\n",
    "<<: 3\n",
    "<<: {name: merged}\n",
    "anchor: &a [1, *a]\n",
    "alias: *nowhere\n",
    "obj: !!python/object:os.system echo\n",
    "bin: !!binary '????'\n",
    "ts: 2001-12-14t21:59:43.10-05:00\n",
    "\ttab: 1\n",
    "---\n",
    "...\n",
    "%YAML 1.1\n",
    "key: 'unterminated\n",
    "key: [1, 2\n",
    "key: {a: 1\n",
    "- item\n",
    ": value\n",
    "key: |\n  block\n text\n",
    "big: 1" + "0" * 400 + "\n",
    "\ufeffbom: 1\n",
    "\x85next\n",
    '"a\\x85b\\nc": 1\n',
    "date: 2001-13-45\n",
    "n: !!int ten\n",
    "x: !!float ten\n",
    "deep: " + "[" * 2000 + "]" * 2000 + "\n",
)
"""Hostile YAML, inserted at the start of a line."""


# ------------------------------------------------------------ structural
def _children(doc: Any, above: frozenset[int]) -> list[tuple[Any, Any]]:
    """Keys and values of a container, none if it is one of its own ancestors (an alias)."""
    if id(doc) in above:
        return []
    if isinstance(doc, dict):
        return list(doc.items())
    return list(enumerate(doc)) if isinstance(doc, list) else []


def node_paths(doc: Any, prefix: Path_ = (), above: frozenset[int] = frozenset()) -> list[Path_]:
    """Every node of ``doc`` below the root, as key paths, in document order."""
    out: list[Path_] = []
    for key, value in _children(doc, above):
        out.append((*prefix, key))
        out.extend(node_paths(value, (*prefix, key), above | {id(doc)}))
    return out


def container_paths(
    doc: Any, prefix: Path_ = (), above: frozenset[int] = frozenset()
) -> list[Path_]:
    """The root and every mapping below it, as key paths."""
    out: list[Path_] = [prefix] if isinstance(doc, dict) and id(doc) not in above else []
    for key, value in _children(doc, above):
        out.extend(container_paths(value, (*prefix, key), above | {id(doc)}))
    return out


def _at(doc: Any, path: Path_) -> Any:
    for key in path:
        doc = doc[key]
    return doc


def _delete(doc: Any, path: Path_, *_: Any) -> None:
    del _at(doc, path[:-1])[path[-1]]


def _replace(doc: Any, path: Path_, value: Any, _key: Any) -> None:
    _at(doc, path[:-1])[path[-1]] = value


def _wrap(doc: Any, path: Path_, _value: Any, key: Any) -> None:
    parent = _at(doc, path[:-1])
    parent[path[-1]] = [parent[path[-1]]] if isinstance(key, int) else {key: parent[path[-1]]}


def _rename(doc: Any, path: Path_, _value: Any, key: Any) -> None:
    parent = _at(doc, path[:-1])
    if isinstance(parent, dict):
        # keep the order of keys: the renamed one stays where it was
        items = [(key if k == path[-1] else k, v) for k, v in parent.items()]
        parent.clear()
        parent.update(items)


def _insert(doc: Any, path: Path_, value: Any, key: Any) -> None:
    target = _at(doc, path)
    if isinstance(target, dict):
        target[key] = value
    elif isinstance(target, list):
        target.append(value)


DATA_OPS: dict[str, Callable[[Any, Path_, Any, Any], None]] = {
    "delete": _delete,
    "replace": _replace,
    "edge": _replace,
    "wrap": _wrap,
    "rename": _rename,
    "insert": _insert,
}
"""Each takes the document, a path, a junk value and a junk key. ``edge`` replaces a
number (where the document has one) by an edge value of :data:`edge_numbers`."""

edge_numbers = st.sampled_from(
    [0, -1, 1, 0.0, -0.0, 1e-9, -1e-9, 5e-324, 1e308, -1e308, 2**31, 2**63, 10**400,
     -(10**400), math.nan, math.inf, -math.inf, 0.5, 1.5]
)  # fmt: skip
"""Numbers at the edges: zero, signs, the smallest and largest floats, ints beyond them."""


@st.composite
def data_mutations(draw: st.DrawFn, doc: Any) -> Any:
    """A deep copy of ``doc`` with one structural mutation applied."""
    doc = copy.deepcopy(doc)
    op = draw(st.sampled_from(sorted(DATA_OPS)))
    if op == "insert":
        paths = container_paths(doc) or [()]
    else:
        paths = node_paths(doc)
        if op == "edge":
            numbers = [p for p in paths if _is_number(_at(doc, p))]
            paths = numbers or paths
        if not paths:
            return draw(junk_values)
    path = draw(st.sampled_from(paths))
    value = draw(edge_numbers if op == "edge" else junk_values)
    DATA_OPS[op](doc, path, value, draw(junk_keys))
    return doc


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


@st.composite
def data_nudges(draw: st.DrawFn, doc: Any) -> Any:
    """A deep copy of ``doc`` with one leaf changed within its type, or an entry deleted.

    A number is scaled (by 0, a half, 2, 10 or -1) or set to 1, a bool flipped: mostly
    still valid files, with values the shipped ones never hold, for what comes after
    validation (a run, a vessel's step).
    """
    doc = copy.deepcopy(doc)
    paths = node_paths(doc)
    if not paths:
        return doc
    path = draw(st.sampled_from(paths))
    parent = _at(doc, path[:-1])
    value = parent[path[-1]]
    if isinstance(value, bool):
        parent[path[-1]] = not value
    elif isinstance(value, int | float) and draw(st.booleans()):
        factor = draw(st.sampled_from([0, 0.5, 2, 10, -1, None]))
        new = 1 if factor is None else value * factor
        parent[path[-1]] = type(value)(new) if isinstance(value, int) else new
    else:
        del parent[path[-1]]
    return doc


def dump(doc: Any) -> bytes:
    """``doc`` as YAML text, keys in their order, one line per key where it fits."""
    return yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=200).encode("utf-8")


# --------------------------------------------------------------- textual
def _lines(data: bytes) -> list[bytes]:
    return data.splitlines(keepends=True) or [b""]


@st.composite
def text_mutations(draw: st.DrawFn, data: bytes) -> bytes:
    """``data`` (a file's bytes) with one textual mutation applied."""
    op = draw(
        st.sampled_from(
            ["truncate", "chars", "bytes", "duplicate", "delete_line", "indent", "snippet"]
        )
    )
    if op == "truncate":
        return data[: draw(st.integers(0, len(data)))]
    if op in ("chars", "bytes"):
        at = draw(st.integers(0, len(data)))
        if op == "chars":
            junk = draw(st.text(min_size=1, max_size=8)).encode("utf-8", "surrogatepass")
        else:
            junk = draw(st.binary(min_size=1, max_size=8))
        return data[:at] + junk + data[at:]
    lines = _lines(data)
    k = draw(st.integers(0, len(lines) - 1))
    if op == "duplicate":
        lines.insert(k + 1, lines[k] if lines[k].endswith(b"\n") else lines[k] + b"\n")
    elif op == "delete_line":
        del lines[k]
    elif op == "indent":
        body = lines[k].lstrip(b" \t")
        lines[k] = draw(st.sampled_from([b"", b" ", b"   ", b"\t", b"        "])) + body
    else:
        lines.insert(k, draw(st.sampled_from(SNIPPETS)).encode("utf-8"))
    return b"".join(lines)


@st.composite
def mutated_file(draw: st.DrawFn, text: str) -> bytes:
    """The bytes of a file ``text`` after one to three mutations, structural or textual.

    Structural mutations apply to the document while it still parses; once a textual one
    has broken it, only textual ones follow.
    """
    data = text.encode("utf-8")
    for _ in range(draw(st.integers(1, 3))):
        if draw(st.booleans()):
            try:
                doc = yaml.safe_load(data)
            except (yaml.YAMLError, RecursionError, ValueError, TypeError):  # "2001-13-45"
                doc = None
            if isinstance(doc, dict | list):
                try:
                    data = dump(draw(data_mutations(doc)))
                    continue
                except (yaml.YAMLError, RecursionError):  # not dumpable: mutate the text
                    pass
        data = draw(text_mutations(data))
    return data
