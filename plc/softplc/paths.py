"""Dotted access paths (``fbA.fbB.x``, ``arr[3]``, ``GVL_IO.rX``) to variables of an instance."""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass
from itertools import product

from . import iectypes as t
from .errors import StNameError
from .symbols import Model, PouInfo, Var, key

_SEGMENT = re.compile(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[([^\]]*)\])?\s*$")


@dataclass(frozen=True)
class Location:
    """How to reach a variable: ``steps`` from the root (``ns`` dict or program object)."""

    path: str
    type: t.IecType
    in_ns: bool
    steps: tuple[tuple[bool, str | int], ...]  # (is attribute, attribute name or list index)


def _split(path: str) -> list[tuple[str, list[int]]]:
    segments = []
    for part in re.split(r"\.(?![^\[]*\])", path):
        m = _SEGMENT.match(part)
        if m is None:
            raise StNameError(f"malformed variable path '{path}'")
        try:
            indices = [int(i) for i in m.group(2).split(",")] if m.group(2) is not None else []
        except ValueError:
            raise StNameError(f"malformed index in variable path '{path}'") from None
        segments.append((m.group(1), indices))
    return segments


def resolve(model: Model, program: PouInfo, path: str) -> Location:
    """The location of ``path`` as seen from ``program``; raises StNameError naming it."""
    (name, indices), *rest = _split(path)
    var = program.vars.get(key(name))
    in_ns = var is None or var.kind == "VAR_TEMP"
    if in_ns:
        gvl = model.gvls.get(key(name))
        if gvl is not None and rest and not indices:
            (name, indices), rest = rest[0], rest[1:]
            var = gvl.vars.get(key(name))
        else:
            var = _unique_global(model, name, path)
    if var is None:
        raise StNameError(f"unknown variable '{path}'")
    steps: list[tuple[bool, str | int]] = [(not in_ns, var.py)]
    typ = _index(model.var_type(var), indices, steps, path)
    for seg_name, seg_indices in rest:
        typ = _index(_member(model, typ, seg_name, steps, path), seg_indices, steps, path)
    return Location(path, typ, in_ns, tuple(steps))


def _unique_global(model: Model, name: str, path: str) -> Var | None:
    candidates = model.globals.get(key(name), [])
    if len(candidates) > 1:
        raise StNameError(f"'{path}' is ambiguous: qualify it with its GVL name")
    return candidates[0] if candidates else None


def _member(model: Model, typ: t.IecType, name: str, steps: list, path: str) -> t.IecType:
    if isinstance(typ, t.StructType) and key(name) in typ.fields:
        steps.append((True, f"v_{key(name)}"))
        return typ.fields[key(name)][1]
    if isinstance(typ, t.PouType) and key(name) in typ.pou.vars:
        var = typ.pou.vars[key(name)]
        if var.kind != "VAR_TEMP":
            steps.append((True, var.py))
            return model.var_type(var)
    raise StNameError(f"unknown variable '{path}'")


def _index(typ: t.IecType, indices: list[int], steps: list, path: str) -> t.IecType:
    if not indices:
        return typ
    if not isinstance(typ, t.ArrayType) or len(indices) != len(typ.dims):
        raise StNameError(f"wrong indexing in variable path '{path}'")
    offset = 0
    for i, (lo, hi) in zip(indices, typ.dims, strict=True):
        if not lo <= i <= hi:
            raise StNameError(f"index {i} of '{path}' outside the bounds {lo}..{hi}")
        offset = offset * (hi - lo + 1) + (i - lo)
    steps.append((False, offset))
    return typ.element


def scalar_paths(model: Model, prefix: str, typ: t.IecType) -> Iterator[tuple[str, t.IecType]]:
    """Every scalar path under a variable of type ``typ`` called ``prefix``."""
    if isinstance(typ, (t.Elementary, t.EnumType)):
        yield prefix, typ
    elif isinstance(typ, t.StructType):
        for name, ftype in typ.fields.values():
            yield from scalar_paths(model, f"{prefix}.{name}", ftype)
    elif isinstance(typ, t.PouType):
        for var in typ.pou.vars.values():
            if var.kind != "VAR_TEMP":
                yield from scalar_paths(model, f"{prefix}.{var.name}", model.var_type(var))
    else:
        for combo in product(*(range(lo, hi + 1) for lo, hi in typ.dims)):
            yield from scalar_paths(model, f"{prefix}[{','.join(map(str, combo))}]", typ.element)
