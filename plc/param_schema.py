"""The schema of the regulator's parameters (``plc/params_schema.yaml``), and reading
``plc/params.yaml`` by it.

One entry per parameter says where it is in the parameter file, its field in the Python
reference, its GVL_PAR variable, IEC type, unit, shape and bounds. The reference's
dataclass is made from it, and :mod:`plc.gvl_par` writes GVL_PAR.st from it.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dpkit.yamlfile import ParameterError, Section, load_yaml

SCHEMA_FILE = Path(__file__).resolve().parent / "params_schema.yaml"
PARAMS_FILE = Path(__file__).resolve().parent / "params.yaml"
"""The regulator's parameters for the case-study PSV."""
IEC = {"REAL": float, "INT": int}
ESTIMATORS = ("lowpass", "observer")
"""What ``estimator`` names, in the order of its GVL_PAR index (``iEstimator``)."""


@dataclass(frozen=True)
class Fits:
    """The value, in units of the parameter ``per``, must round to at most ``at_most``:
    the entries of an array in the POU ``pou``."""

    per: str
    at_most: int
    pou: str


@dataclass(frozen=True)
class Param:
    """One parameter of the regulator.

    Attributes
    ----------
    key : str
        ``section.name`` in the parameter file (or ``name`` at its top level).
    field : str
        Attribute of :class:`~plc.reference.RegulatorParameters`.
    gvl : tuple of (str, str)
        GVL_PAR variables and their comments: one, or one per column of ``columns``.
    iec_type : str
        ``REAL`` or ``INT``.
    unit : str
    length : int or None
        Numbers in a list (rows, with ``columns``); None for a scalar or a table.
    columns : bool
        Rows of ``[x, y, ...]``, one GVL array per column.
    table : str or None
        Name of the lookup table it is a column of.
    min_value, max_value : float or None
    positive, increasing : bool
    fits : Fits or None
    choices : tuple of str
        An INT given by name in the parameter file: its value is the name's index.
    vessel : str or None
        Not in the parameter file: taken from the vessel file it names (``vessel:`` at
        its top level) by :data:`plc.vessel_lf.QUANTITIES` (``lf_mass``, ``lf_damping``).
    """

    key: str
    field: str
    gvl: tuple[tuple[str, str], ...]
    iec_type: str
    unit: str
    length: int | None = None
    columns: bool = False
    table: str | None = None
    min_value: float | None = None
    max_value: float | None = None
    positive: bool = False
    increasing: bool = False
    fits: Fits | None = None
    choices: tuple[str, ...] = ()
    vessel: str | None = None

    @property
    def section(self) -> str:
        """The section of the parameter file it is in ("" for the top level)."""
        return self.key.rpartition(".")[0]

    @property
    def name(self) -> str:
        """Its key in that section."""
        return self.key.rpartition(".")[2]

    @property
    def python_type(self) -> Any:
        """The type of its field: a number, a tuple of numbers or a tuple of rows."""
        number = IEC[self.iec_type]
        if self.columns:
            return tuple[tuple[float, ...], ...]
        if self.length is not None or self.table is not None:
            return tuple[number, ...]
        return number


@dataclass(frozen=True)
class Schema:
    """Every parameter, in file order, and the length of the GVL's lookup tables."""

    params: tuple[Param, ...]
    table_len: int

    def dataclass(self, name: str, module: str, doc: str) -> type:
        """A frozen dataclass ``module.name`` with one field per parameter, typed and
        documented."""
        lines = [f"{p.field} : {p.unit}" for p in self.params]
        cls = dataclasses.make_dataclass(
            name, [(p.field, p.python_type) for p in self.params], frozen=True
        )
        cls.__module__ = module
        cls.__doc__ = f"{doc}\n\nAttributes (units)\n------------------\n" + "\n".join(lines)
        return cls

    def read(self, path: str | Path) -> dict[str, Any]:
        """The values of the parameter file at ``path``, by field, validated.

        Raises
        ------
        ParameterError
            Naming the file, line and key of the first bad value.
        """
        root = Section(load_yaml(path), str(path))
        sections: dict[str, Section] = {"": root}
        values: dict[str, Any] = {}
        lengths: dict[str, tuple[int, str]] = {}
        for p in self.params:
            if p.vessel is not None:
                values[p.field] = _from_vessel(root, p)
                continue
            if p.section not in sections:
                sections[p.section] = root.section(p.section)
            s = sections[p.section]
            values[p.field] = _value(s, p, self.table_len, lengths)
        by_key = {p.key: p for p in self.params}
        for p in self.params:
            if p.fits is not None:
                s = sections[p.section]
                n = round(values[p.field] / values[by_key[p.fits.per].field])
                if n > p.fits.at_most:
                    raise s.error(
                        p.name,
                        f"{values[p.field]:g} {p.unit} is {n} times {p.fits.per}; "
                        f"{p.fits.pou} holds at most {p.fits.at_most}",
                    )
        for s in sections.values():
            s.done()
        return values


def _value(s: Section, p: Param, table_len: int, lengths: dict[str, tuple[int, str]]) -> Any:
    """Parameter ``p`` from section ``s``, checked against its shape and bounds."""
    bounds = {"min_value": p.min_value, "max_value": p.max_value}
    if p.choices:
        return p.choices.index(s.text(p.name, choices=p.choices))
    if p.iec_type == "INT":
        low = int(p.min_value) if p.min_value is not None else 0
        high = int(p.max_value) if p.max_value is not None else None
        return s.integer(p.name, min_value=low, max_value=high)
    if p.length is None and p.table is None:
        return s.number(p.name, positive=p.positive, **bounds)
    if p.columns:
        return _rows(s, p)
    values = s.vector(p.name, p.length)
    if p.table is not None:
        if not 2 <= len(values) <= table_len:
            raise s.error(p.name, f"a table takes 2 to {table_len} points, got {len(values)}")
        n, first = lengths.setdefault(p.table, (len(values), p.key))
        if len(values) != n:
            raise s.error(p.name, f"expected {n} points, as {first} has, got {len(values)}")
    _check_numbers(s, p, values)
    return tuple(values)


def _from_vessel(root: Section, p: Param) -> tuple[float, ...]:
    """Parameter ``p`` computed from the vessel file the parameter file names."""
    from plc.vessel_lf import QUANTITIES, vessel_diagonal

    if p.vessel not in QUANTITIES:
        raise ParameterError(f"{SCHEMA_FILE}: {p.key}: vessel: one of {', '.join(QUANTITIES)}")
    try:
        return vessel_diagonal(root.text("vessel"), p.vessel)
    except ParameterError as exc:
        raise root.error("vessel", str(exc)) from None


def _rows(s: Section, p: Param) -> tuple[tuple[float, ...], ...]:
    width = len(p.gvl)
    value = s.raw(p.name)
    if not (
        isinstance(value, list)
        and len(value) == p.length
        and all(isinstance(v, list) and len(v) == width for v in value)
    ):
        raise s.error(p.name, f"expected {p.length} rows of {width} numbers")
    if not all(_number(x) for row in value for x in row):
        raise s.error(p.name, f"expected finite numbers, got {value!r}")
    rows = tuple(tuple(float(x) for x in row) for row in value)
    _check_numbers(s, p, [x for row in rows for x in row])
    return rows


def _number(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


def _check_numbers(s: Section, p: Param, values: list[float]) -> None:
    for x in values:
        if p.positive and x <= 0.0:
            raise s.error(p.name, f"every value must be > 0, got {x:g}")
        if p.min_value is not None and x < p.min_value:
            raise s.error(p.name, f"every value must be >= {p.min_value:g}, got {x:g}")
        if p.max_value is not None and x > p.max_value:
            raise s.error(p.name, f"every value must be <= {p.max_value:g}, got {x:g}")
    if p.increasing and any(b <= a for a, b in itertools.pairwise(values)):
        raise s.error(p.name, "the points must increase strictly")


def load_schema(path: str | Path = SCHEMA_FILE) -> Schema:
    """Read and check the schema file.

    Raises
    ------
    ParameterError
        Naming the schema file, line and key.
    """
    root = Section(load_yaml(path), str(path))
    table_len = root.integer("table_len", min_value=2)
    params: list[Param] = []
    for s in root.sections("parameters"):
        key = s.text("key")
        s.path = f"{s.path} ({key})"
        length = s.integer("length", min_value=1) if s.has("length") else None
        if s.has("columns"):
            cols = s.section("columns")
            gvl = tuple((str(name), cols.text(str(name))) for name in cols.data)
            cols.done()
            if length is None or len(gvl) < 2:
                raise s.error("columns", "give two or more columns, and the rows' length")
        else:
            gvl = ((s.text("gvl"), s.text("doc")),)
        fits = None
        if s.has("fits"):
            f = s.section("fits")
            fits = Fits(f.text("per"), f.integer("at_most", min_value=1), f.text("in"))
            f.done()
        p = Param(
            key=key,
            field=s.text("field"),
            gvl=gvl,
            iec_type=s.text("type", "REAL", choices=tuple(IEC)),
            unit=s.text("unit"),
            length=length,
            columns=s.has("columns"),
            table=s.text("table") if s.has("table") else None,
            min_value=s.number("min") if s.has("min") else None,
            max_value=s.number("max") if s.has("max") else None,
            positive=s.flag("positive", False),
            increasing=s.flag("increasing", False),
            fits=fits,
            choices=tuple(str(c) for c in s.raw("choices", ())),
            vessel=s.text("vessel") if s.has("vessel") else None,
        )
        s.done()
        if p.table is not None and p.length is not None:
            raise s.error("table", "a table has no fixed length")
        if any(q.key == key or q.field == p.field for q in params):
            raise s.error("key", f"{key} or its field {p.field} comes twice")
        params.append(p)
    keys = {p.key for p in params}
    for p in params:
        if p.fits is not None and p.fits.per not in keys:
            raise ParameterError(f"{path}: {p.key}: fits.per names no parameter {p.fits.per}")
    root.done()
    return Schema(tuple(params), table_len)


SCHEMA = load_schema()
"""The regulator's parameter schema."""
