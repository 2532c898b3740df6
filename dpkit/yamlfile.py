"""YAML loading that remembers where each key was written.

Parameter and scenario files are read through :func:`load_yaml`, so that a
validation error can name the file, the line and the key.
"""

from __future__ import annotations

import math
import re
from collections.abc import Hashable
from pathlib import Path
from typing import Any

import yaml


class ParameterError(ValueError):
    """A parameter or scenario file holds a value that cannot be used."""


class LineDict(dict):
    """A ``dict`` whose ``lines`` maps each key to its 1-based line in the file.

    ``line`` is where the mapping itself starts (for a message about an empty one).
    A mapping merged from several files also has ``origins``: the file of each key.
    """

    lines: dict[str, int]
    origins: dict[str, str]
    line: int | None = None


MAX_DEPTH = 64
"""The deepest nesting of mappings and lists a file may have (ours have under ten)."""
_EXPONENT_FLOAT = re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9][0-9_]*)[eE][-+]?[0-9]+$")
"""A float written with an exponent, as ``1e300`` or ``1.5E-3``: YAML 1.2 reads it as a
number, where YAML 1.1 wants a dot and a signed exponent (``1.0e+300``)."""
_TOO_DEEP = "nested too deeply"
_LIBYAML_TOO_DEEP = "exceeded maximum nesting depth"
"""libyaml's own message for its nesting limit (1000 levels), given as :data:`_TOO_DEEP`."""


class _LineConstructor(yaml.constructor.SafeConstructor):
    def construct_object(self, node: yaml.Node, deep: bool = False) -> Any:
        """As the base class, but a scalar it cannot convert is a YAML error at its node."""
        try:
            return super().construct_object(node, deep)
        except (ValueError, TypeError) as exc:  # "!!int x", "2001-13-45": from int(), date()
            value = node.value if isinstance(node, yaml.ScalarNode) else "..."
            what = repr(value if len(value) <= 40 else value[:37] + "...")
            kind = node.tag.rsplit(":", 1)[-1]
            raise yaml.constructor.ConstructorError(
                None, None, f"cannot read {what} as {kind} ({exc})", node.start_mark
            ) from None


def _construct_mapping(loader: _LineConstructor, node: yaml.MappingNode) -> LineDict:
    loader.flatten_mapping(node)
    out = LineDict()
    out.lines = {}
    out.line = node.start_mark.line + 1
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if not isinstance(key, Hashable):
            raise yaml.constructor.ConstructorError(
                None, None, f"a {type(key).__name__} cannot be a key", key_node.start_mark
            )
        if key in out:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark
            )
        out[key] = loader.construct_object(value_node, deep=True)
        out.lines[key] = key_node.start_mark.line + 1
    return out


def line_loader(base: type) -> type:
    """A loader on the parser of ``base`` (``yaml.CSafeLoader``: libyaml's, or
    ``yaml.SafeLoader``) with our constructor: mappings as :class:`LineDict`, exponent
    floats as numbers."""
    loader = type("LineLoader", (base, _LineConstructor), {})
    loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
    loader.add_implicit_resolver("tag:yaml.org,2002:float", _EXPONENT_FLOAT, list("-+.0123456789"))
    return loader


_LIBYAML = getattr(yaml, "CSafeLoader", None)
"""PyYAML's loader on libyaml's parser, or None where PyYAML was built without it."""
LOADER = line_loader(_LIBYAML or yaml.SafeLoader)
"""The loader :func:`load_yaml` uses: on libyaml's parser where PyYAML has it."""


def _check_tree(node: yaml.Node, text: str) -> None:
    """Refuse an alias (a node met twice: expanding it could take without bound) and
    nesting deeper than :data:`MAX_DEPTH`, before anything is constructed.

    Raises
    ------
    yaml.YAMLError
        At the first alias, or at the node too deep.
    """
    seen: set[int] = set()
    stack = [(node, 1)]
    while stack:
        node, depth = stack.pop()
        if id(node) in seen:
            alias = next(e for e in yaml.parse(text, LOADER) if isinstance(e, yaml.AliasEvent))
            raise yaml.composer.ComposerError(
                None,
                None,
                f"alias *{alias.anchor}: aliases are not allowed in bench files; "
                "write the value out",
                alias.start_mark,
            )
        seen.add(id(node))
        if depth > MAX_DEPTH:
            raise yaml.composer.ComposerError(None, None, _TOO_DEEP, node.start_mark)
        if isinstance(node, yaml.MappingNode):
            stack.extend((child, depth + 1) for pair in node.value for child in pair)
        elif isinstance(node, yaml.SequenceNode):
            stack.extend((child, depth + 1) for child in node.value)


def load_yaml(path: str | Path) -> Any:
    """Read a YAML file; mappings come back as :class:`LineDict`.

    Aliases are refused (see :func:`_check_tree`), and so is nesting deeper than
    :data:`MAX_DEPTH`.

    Raises
    ------
    ParameterError
        If the file is missing or is not valid YAML; the message names the file
        and line.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read file ({exc.strerror})") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise ParameterError(
            f"{path}:{line}: not UTF-8 text (byte 0x{data[exc.start]:02x})"
        ) from None
    cls, loader = LOADER, None
    try:
        loader = cls(text)
        node = loader.get_single_node()
        if node is None:
            return None
        _check_tree(node, text)
        return loader.construct_document(node)
    except yaml.reader.ReaderError as exc:  # a control character: no mark, a position
        # libyaml counts the position in bytes of UTF-8, PyYAML's reader in characters
        c_parser = _LIBYAML is not None and issubclass(cls, _LIBYAML)
        before = data[: exc.position].decode(errors="ignore") if c_parser else text[: exc.position]
        line = before.count("\n") + 1
        raise ParameterError(
            f"{path}:{line}: invalid YAML (character #x{exc.character:04x} is not allowed)"
        ) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        where = f"{path}:{mark.line + 1}" if mark is not None else str(path)
        problem = " ".join(str(getattr(exc, "problem", None) or exc).split())
        problem = _TOO_DEEP if problem == _LIBYAML_TOO_DEEP else problem
        raise ParameterError(f"{where}: invalid YAML ({problem})") from None
    except RecursionError:  # PyYAML's own composer: where its reader had got to
        line = loader.get_mark().line + 1
        raise ParameterError(f"{path}:{line}: invalid YAML ({_TOO_DEEP})") from None
    finally:
        if loader is not None:
            loader.dispose()


def _finite(v: Any) -> bool:
    """Whether ``v`` is a number a float holds: not a bool, NaN, infinite or too large."""
    if isinstance(v, bool) or not isinstance(v, int | float):
        return False
    try:
        return math.isfinite(v)
    except OverflowError:  # an int beyond the range of a float
        return False


def _one_line(text: str) -> str:
    """``text`` with each unprintable character (line breaks, controls) escaped."""
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode() for c in text)


def plain(d: Any) -> Any:
    """``d`` with plain dicts and lists all the way down (line numbers dropped)."""
    if isinstance(d, dict):
        return {k: plain(v) for k, v in d.items()}
    if isinstance(d, list):
        return [plain(v) for v in d]
    return d


class Section:
    """Typed, path-aware access to one mapping of a parameter file.

    Every read names the key path, and the line when known, in its error.
    Call :meth:`done` after reading to reject unknown keys.

    Parameters
    ----------
    data : dict
        The mapping to read.
    where : str
        The file name (or another origin) used in messages.
    path : str
        The dotted key path of this mapping inside the file.
    """

    def __init__(self, data: Any, where: str, path: str = "") -> None:
        if not isinstance(data, dict):
            raise ParameterError(f"{where}: {path or 'top level'}: expected a mapping")
        self.data = data
        self.where = where
        self.path = path
        self._used: set[str] = set()

    def where_of(self, key: str) -> str:
        """The file ``key`` came from."""
        return getattr(self.data, "origins", {}).get(key, self.where)

    def _loc(self, key: str) -> str:
        line = getattr(self.data, "lines", {}).get(key)
        if line is None:
            line = min(getattr(self.data, "lines", {}).values(), default=None)
        if line is None:
            line = getattr(self.data, "line", None)
        where = self.where_of(key)
        place = f"{where}:{line}" if line is not None else where
        return f"{place}: {self.path + '.' if self.path else ''}{key}"

    def location(self, key: str) -> str:
        """``FILE:LINE: path.key``: where ``key`` is, as an error about it begins."""
        return _one_line(self._loc(key))

    def error(self, key: str, message: str) -> ParameterError:
        """Return a :class:`ParameterError` located at ``key``, on one printable line."""
        return ParameterError(_one_line(f"{self._loc(key)}: {message}"))

    def has(self, key: str) -> bool:
        """Whether ``key`` is present."""
        return key in self.data

    def raw(self, key: str, default: Any = ...) -> Any:
        """The value at ``key``, unchecked; ``default`` if absent (required if not given)."""
        self._used.add(key)
        if key not in self.data:
            if default is ...:
                raise self.error(key, "required key is missing")
            return default
        return self.data[key]

    def number(
        self,
        key: str,
        default: float | None = None,
        *,
        min_value: float | None = None,
        max_value: float | None = None,
        positive: bool = False,
    ) -> float:
        """A finite real number, optionally bounded."""
        value = self.raw(key, ... if default is None else default)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(key, f"expected a number, got {value!r}")
        if not _finite(value):
            raise self.error(key, "must be finite")
        value = float(value)
        if positive and value <= 0.0:
            raise self.error(key, f"must be > 0, got {value:g}")
        if min_value is not None and value < min_value:
            raise self.error(key, f"must be >= {min_value:g}, got {value:g}")
        if max_value is not None and value > max_value:
            raise self.error(key, f"must be <= {max_value:g}, got {value:g}")
        return value

    def integer(
        self,
        key: str,
        default: int | None = None,
        *,
        min_value: int = 0,
        max_value: int | None = None,
    ) -> int:
        """An integer no smaller than ``min_value`` (and no larger than ``max_value``)."""
        value = self.raw(key, ... if default is None else default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"expected an integer, got {value!r}")
        got = str(value) if len(str(value)) <= 30 else f"an integer of {len(str(value))} digits"
        if value < min_value:
            raise self.error(key, f"must be >= {min_value}, got {got}")
        if max_value is not None and value > max_value:
            raise self.error(key, f"must be <= {max_value}, got {got}")
        return value

    def text(self, key: str, default: str | None = None, choices: tuple[str, ...] = ()) -> str:
        """A string, optionally one of ``choices``."""
        value = self.raw(key, ... if default is None else default)
        if not isinstance(value, str):
            raise self.error(key, f"expected a string, got {value!r}")
        if choices and value not in choices:
            raise self.error(key, f"must be one of {', '.join(choices)}; got {value!r}")
        return value

    def flag(self, key: str, default: bool | None = None) -> bool:
        """A boolean."""
        value = self.raw(key, ... if default is None else default)
        if not isinstance(value, bool):
            raise self.error(key, f"expected true or false, got {value!r}")
        return value

    def vector(self, key: str, length: int | None = None, default: Any = ...) -> list[float]:
        """A list of finite numbers, of a given length if asked."""
        value = self.raw(key, default)
        if not isinstance(value, list) or not all(_finite(v) for v in value):
            raise self.error(key, f"expected a list of finite numbers, got {value!r}")
        if length is not None and len(value) != length:
            raise self.error(key, f"expected {length} numbers, got {len(value)}")
        return [float(v) for v in value]

    def section(self, key: str, default: Any = ...) -> Section:
        """The nested mapping at ``key``."""
        value = self.raw(key, default)
        child = f"{self.path}.{key}" if self.path else key
        if not isinstance(value, dict):
            raise self.error(key, "expected a mapping")
        return Section(value, self.where_of(key), child)

    def sections(self, key: str) -> list[Section]:
        """The list of mappings at ``key``."""
        value = self.raw(key)
        if not isinstance(value, list) or not value:
            raise self.error(key, "expected a non-empty list of mappings")
        child = f"{self.path}.{key}" if self.path else key
        out = []
        for i, item in enumerate(value):
            if not isinstance(item, dict):
                raise self.error(key, f"item {i} is not a mapping")
            out.append(Section(item, self.where_of(key), f"{child}[{i}]"))
        return out

    def done(self) -> None:
        """Reject any key that was not read."""
        for key in self.data:
            if key not in self._used:
                raise self.error(str(key), "unknown key")
