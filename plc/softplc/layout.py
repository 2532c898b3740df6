"""Where every variable of a project lives in the flat state of the compiled backend.

The state is three arrays of one length, indexed by the same slot numbers: ``F``
(float64: REAL, LREAL), ``K`` (int64: integers, TIME, enumerations, STRING as the rank of
its value among the project's strings) and ``B`` (bool). A scalar takes one slot, a
STRUCT or FB instance its members' slots in declaration order, an array its elements'
one after the other; a VAR_IN_OUT of an array or STRUCT holds the slot number it is bound
to. Slots below :data:`RESERVED` hold the scan's registers.
"""

from __future__ import annotations

from . import iectypes as t
from .paths import Location
from .symbols import Model, PouInfo, Var

# K registers
NOW, OPS_BIN, OPS_WORD, OPS_FLOAT, TICK, WORK, SITE, INDEX = 0, 1, 2, 3, 4, 5, 6, 7
MAX_DIMS = 4  # the indices of a failed access kept in K[INDEX:INDEX + MAX_DIMS]
# F registers
LIMIT_MS, COST_BIN, COST_WORD, COST_FLOAT, WALL, START_S = 0, 1, 2, 3, 4, 5
RESERVED = 16


def is_scalar(typ: t.IecType) -> bool:
    return isinstance(t.base_of(typ), t.Elementary)


def buffer(typ: t.IecType) -> str:
    """The array a scalar of ``typ`` is stored in: ``F``, ``K`` or ``B``."""
    base = t.base_of(typ)
    if base.kind == "real":
        return "F"
    return "B" if base.kind == "bool" else "K"


def by_reference(var: Var, model: Model) -> bool:
    """A VAR_IN_OUT of an array or STRUCT: its slot holds the slot it is bound to."""
    return var.kind == "VAR_IN_OUT" and not is_scalar(model.var_type(var))


class Layout:
    """Slot sizes and offsets of a project's types, and the slots of its globals,
    PROGRAM instances and the frames of FUNCTION and VAR_TEMP arrays and STRUCTs."""

    def __init__(self, model: Model) -> None:
        self.model = model
        self.top = RESERVED
        self.globals: dict[Var, int] = {}
        self.programs: dict[PouInfo, int] = {}
        self.frames: dict[Var, tuple[int, int]] = {}  # var -> (frame, its initial copy)
        self._sizes: dict[int, int] = {}
        self._members: dict[int, dict[str, tuple[int, t.IecType, Var | None]]] = {}
        for gvl in model.gvls.values():
            for var in gvl.vars.values():
                self.globals[var] = self.allocate(self.size(model.var_type(var)))
        for pou in model.pous.values():
            if pou.kind == "PROGRAM":
                self.programs[pou] = self.allocate(self.size(pou.type))

    def allocate(self, slots: int) -> int:
        """The first of ``slots`` new slots."""
        first, self.top = self.top, self.top + slots
        return first

    def frame(self, var: Var) -> tuple[int, int]:
        """The slots of a FUNCTION's or VAR_TEMP array or STRUCT, and of its initial value."""
        if var not in self.frames:
            size = self.size(self.model.var_type(var))
            self.frames[var] = (self.allocate(size), self.allocate(size))
        return self.frames[var]

    def size(self, typ: t.IecType) -> int:
        """Slots of a value of ``typ``."""
        typ = t.base_of(typ)
        if isinstance(typ, t.Elementary):
            return 1
        if isinstance(typ, t.ArrayType):
            return typ.size * self.size(typ.element)
        if id(typ) not in self._sizes:
            self._sizes[id(typ)] = sum(1 if v is not None and by_reference(v, self.model)
                                       else self.size(ft)
                                       for _, ft, v in self.members(typ).values())  # fmt: skip
        return self._sizes[id(typ)]

    def members(
        self, typ: t.StructType | t.PouType
    ) -> dict[str, tuple[int, t.IecType, Var | None]]:
        """Python attribute name (``v_x``) → (offset, type, the FB variable or None)."""
        table = self._members.get(id(typ))
        if table is None:
            table, offset = {}, 0
            if isinstance(typ, t.StructType):
                entries = [(f"v_{k}", ft, None) for k, (_, ft) in typ.fields.items()]
            else:
                pou = typ.pou
                entries = [(v.py, self.model.var_type(v), v) for v in pou.vars.values()
                           if v.kind != "VAR_TEMP"]  # fmt: skip
            for name, ftype, var in entries:
                table[name] = (offset, ftype, var)
                by_ref = var is not None and by_reference(var, self.model)
                offset += 1 if by_ref else self.size(ftype)
            self._members[id(typ)] = table
        return table

    def slot_of(self, program: PouInfo, loc: Location) -> int:
        """The slot of the scalar at ``loc`` (resolved from ``program``)."""
        (_, root), *rest = loc.steps
        if loc.in_ns:
            var = next(v for v in self.globals if v.py == root)
            offset, typ = self.globals[var], self.model.var_type(var)
        else:
            offset, typ, _ = self.members(program.type)[root]
            offset += self.programs[program]
        for is_attr, item in rest:
            typ = t.base_of(typ)
            if is_attr:
                member, typ, _ = self.members(typ)[item]
                offset += member
            else:
                offset += item * self.size(typ.element)
                typ = typ.element
        return offset
