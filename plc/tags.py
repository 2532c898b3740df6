"""The signal interface (``plc/tags.yaml``): loading, validation, and checking against the ST.

A tag may declare its ``role``, so that the bench finds the signals it relies on by what
they are, not by how they are spelled (see :class:`TagRoles`).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from dpkit.yamlfile import ParameterError, Section, load_yaml

TAGS_FILE = Path(__file__).resolve().parent / "tags.yaml"
IEC_TYPES = {"BOOL": 1, "INT": 1, "UINT": 1, "WORD": 1, "DINT": 2, "UDINT": 2, "REAL": 2}
"""Types the interface carries, with their Modbus register counts."""
TO_PLC, FROM_PLC = "to_plc", "from_plc"
MAX_REGISTER = 65535
"""The last Modbus holding register (addresses are 16 bits)."""


@dataclass(frozen=True)
class Tag:
    """One signal between bench and PLC.

    Attributes
    ----------
    tag : str
        ST path (``GVL_IO.rPosRef1North``).
    iec_type, direction, unit : str
    modbus : int
        First holding register.
    opcua : str
        OPC UA node id.
    bench : str or None
        Bench-side signal it connects to.
    tolerance : float or None
        Absolute agreement required between ST and reference (outputs).
    runtime : bool
        A status value of the PLC runtime (scan count, cycle times), not of the program.
    role : str or None
        What the bench uses it for (:data:`ROLE_KINDS`), e.g. ``alarm:posref1``.
    plausible : (float, float) or None
        The tag file's ``range: [lo, hi]``: the values (in ``unit``) the signal can
        plausibly take; ``hil-bench probe`` warns about a value outside it (a wrong
        register or word order reads as an absurd number).
    """

    tag: str
    iec_type: str
    direction: str
    unit: str
    modbus: int
    opcua: str
    bench: str | None
    tolerance: float | None
    runtime: bool = False
    role: str | None = None
    plausible: tuple[float, float] | None = None

    @property
    def registers(self) -> int:
        """Number of holding registers it occupies."""
        return IEC_TYPES[self.iec_type]


def load_tags(path: str | Path = TAGS_FILE) -> list[Tag]:
    """Read and validate a tag file: names unique, types known, registers not overlapping,
    roles well formed, each on one tag and on a tag of the right direction and type.

    Raises
    ------
    ParameterError
        Naming the file, line and tag.
    """
    return _read(path)[0]


def load_roles(path: str | Path = TAGS_FILE) -> TagRoles:
    """The roles of the tag file at ``path`` (loaded and checked as :func:`load_tags` does);
    a missing role's error names the file and the line of its ``tags`` list."""
    tags, where = _read(path)
    return TagRoles.of(tags, where)


def _read(path: str | Path) -> tuple[list[Tag], str]:
    """The tags of ``path``, and ``FILE:LINE: tags`` where their list starts."""
    root = Section(load_yaml(path), str(path))
    prefix = root.text("opcua_prefix", "")
    tags: list[Tag] = []
    used: dict[int, str] = {}
    roles: dict[str, str] = {}
    for s in root.sections("tags"):
        name = s.text("tag")
        s.path = f"{s.path} ({name})"
        iec = s.text("type", choices=tuple(IEC_TYPES))
        t = Tag(
            tag=name,
            iec_type=iec,
            direction=s.text("dir", choices=(TO_PLC, FROM_PLC)),
            unit=s.text("unit", ""),
            modbus=s.integer("modbus", min_value=0, max_value=MAX_REGISTER),
            opcua=s.text("opcua", prefix + name),
            bench=s.text("bench") if s.has("bench") else None,
            tolerance=s.number("tolerance", positive=True) if s.has("tolerance") else None,
            runtime=s.flag("runtime", False),
            role=s.text("role") if s.has("role") else None,
            plausible=_plausible(s) if s.has("range") else None,
        )
        s.done()
        if t.role is not None:
            if (problem := _role_problem(t)) is not None:
                raise s.error("role", f"{name}: {problem}")
            if (other := roles.get(t.role)) is not None:
                raise s.error("role", f"{name}: role {t.role} is already {other}'s")
            roles[t.role] = name
        if any(x.tag.lower() == name.lower() for x in tags):
            raise s.error("tag", f"duplicate tag {name}")
        if t.registers == 2 and t.modbus % 2:
            raise s.error("modbus", f"{name}: a {iec} must start on an even register")
        for r in range(t.modbus, t.modbus + t.registers):
            if r in used:
                raise s.error("modbus", f"{name}: register {r} already holds {used[r]}")
            used[r] = name
        tags.append(t)
    root.done()
    return tags, root.location("tags")


def _plausible(s: Section) -> tuple[float, float]:
    """A tag's ``range: [lo, hi]``, lo below hi."""
    lo, hi = s.vector("range", length=2)
    if not lo < hi:
        raise s.error("range", f"expected [lo, hi] with lo < hi, got [{lo:g}, {hi:g}]")
    return lo, hi


PLC_HEARTBEAT, BENCH_HEARTBEAT = "plc_heartbeat", "bench_heartbeat"
ROLE_KINDS = {
    PLC_HEARTBEAT: (FROM_PLC, ("UDINT", "DINT", "UINT", "INT", "WORD")),
    BENCH_HEARTBEAT: (TO_PLC, ("UDINT", "DINT")),  # the bench counts modulo 2**32
    "alarm": (FROM_PLC, ("BOOL",)),
    "demand": (FROM_PLC, ("REAL",)),
    "status": (FROM_PLC, tuple(IEC_TYPES)),
    "estimate": (FROM_PLC, ("REAL",)),
}
"""Each role, with the direction and the IEC types its tag must have. ``alarm``, ``demand``,
``status`` and ``estimate`` take a name after a colon: ``alarm:posref1`` (the criterion's
alarm name), ``demand:az_ps`` (the thruster whose thrust demand it is),
``status:cycle_max_ms``, ``estimate:north_m`` (a value of the regulator's estimator:
:data:`ESTIMATES`)."""
ESTIMATES = ("north_m", "east_m", "heading_deg", "bias_x_kn", "bias_y_kn", "bias_n_knm")
"""The ``estimate:`` names the report draws: the position and heading the controller acts
on, and the bias estimate as the environmental feed-forward it gives (body frame)."""
_ROLE_NAME = re.compile(r"[a-z][a-z0-9_]*")


def _role_problem(t: Tag) -> str | None:
    """Why ``t.role`` is not a role ``t`` can have, or None."""
    kind, sep, name = (t.role or "").partition(":")
    named = kind not in (PLC_HEARTBEAT, BENCH_HEARTBEAT)
    if kind not in ROLE_KINDS or named != bool(sep):
        forms = ", ".join(k if k in (PLC_HEARTBEAT, BENCH_HEARTBEAT) else f"{k}:NAME"
                          for k in ROLE_KINDS)  # fmt: skip
        return f"role must be one of {forms}; got {t.role!r}"
    if named and not _ROLE_NAME.fullmatch(name):
        return f"role {t.role!r}: the name must be lower case letters, digits and _"
    if kind == "estimate" and name not in ESTIMATES:
        return f"role {t.role!r}: an estimate is one of {', '.join(ESTIMATES)}"
    direction, types = ROLE_KINDS[kind]
    if t.direction != direction:
        return f"a {kind} tag must be {direction}"
    if t.iec_type not in types:
        return f"a {kind} tag must be {' or '.join(types)}, not {t.iec_type}"
    return None


class RoleError(ParameterError):
    """A role the bench needs is declared by no tag of the tag file."""


@dataclass(frozen=True)
class TagRoles:
    """The tags of a tag file by their declared ``role``.

    Attributes
    ----------
    plc_heartbeat, bench_heartbeat : str or None
        Tag of the PLC's heartbeat output and of the bench's heartbeat input.
    alarms : dict
        Alarm name (``posref1``) to its tag.
    demands : dict
        Thruster name (``az_ps``) to the tag of its thrust demand (kN).
    status : dict
        Runtime status name (``cycle_max_ms``) to its tag.
    estimates : dict
        Estimate name (:data:`ESTIMATES`, ``north_m``) to its tag.
    source : str
        The tag file, for messages.
    """

    plc_heartbeat: str | None
    bench_heartbeat: str | None
    alarms: dict[str, str] = field(default_factory=dict)
    demands: dict[str, str] = field(default_factory=dict)
    status: dict[str, str] = field(default_factory=dict)
    estimates: dict[str, str] = field(default_factory=dict)
    source: str = "the tag file"

    @classmethod
    def of(cls, tags: Iterable[Tag], source: str | Path = "the tag file") -> TagRoles:
        """The roles declared by ``tags`` (loaded, so already checked)."""
        found: dict[str, str] = {t.role: t.tag for t in tags if t.role is not None}
        named: dict[str, dict[str, str]] = {"alarm": {}, "demand": {}, "status": {},
                                            "estimate": {}}  # fmt: skip
        for role, tag in found.items():
            kind, _, name = role.partition(":")
            if kind in named:
                named[kind][name] = tag
        return cls(
            plc_heartbeat=found.get(PLC_HEARTBEAT),
            bench_heartbeat=found.get(BENCH_HEARTBEAT),
            alarms=named["alarm"],
            demands=named["demand"],
            status=named["status"],
            estimates=named["estimate"],
            source=str(source),
        )

    def get(self, role: str) -> str | None:
        """The tag with ``role`` (``plc_heartbeat``, ``alarm:watchdog``, ...), or None."""
        kind, _, name = role.partition(":")
        if role == PLC_HEARTBEAT:
            return self.plc_heartbeat
        if role == BENCH_HEARTBEAT:
            return self.bench_heartbeat
        table = {"alarm": self.alarms, "demand": self.demands, "status": self.status,
                 "estimate": self.estimates}.get(kind)  # fmt: skip
        return None if table is None else table.get(name)

    def require_all(self, roles: Iterable[str]) -> None:
        """:meth:`require` each of ``roles``."""
        for role in roles:
            self.require(role)

    def require(self, role: str) -> str:
        """The tag with ``role``.

        Raises
        ------
        RoleError
            Naming the role and the tag file, if no tag declares it.
        """
        tag = self.get(role)
        if tag is None:
            raise RoleError(
                f"{self.source}: no tag has role {role}; "
                f"declare it with `role: {role}` on the tag that carries it"
            )
        return tag

    def to_dict(self) -> dict:
        """As plain data, for ``run.json``."""
        return {
            PLC_HEARTBEAT: self.plc_heartbeat,
            BENCH_HEARTBEAT: self.bench_heartbeat,
            "alarms": dict(self.alarms),
            "demands": dict(self.demands),
            "status": dict(self.status),
            "estimates": dict(self.estimates),
        }


def check_against_program(tags: list[Tag], variables: dict[str, str], where: str = "tags") -> None:
    """Each tag must name a variable of the ST program, with the same IEC type.

    Parameters
    ----------
    variables : dict
        ST path (any case) to IEC type name, as the soft-PLC compiler lists them.

    Raises
    ------
    ParameterError
        Naming the tag.
    """
    by_lower = {k.lower(): v for k, v in variables.items()}
    for t in tags:
        if t.runtime:
            continue
        st_type = by_lower.get(t.tag.lower())
        if st_type is None:
            raise ParameterError(f"{where}: tag {t.tag}: no such variable in the ST program")
        if st_type.upper() != t.iec_type:
            raise ParameterError(
                f"{where}: tag {t.tag}: declared {t.iec_type} here but {st_type} in the ST program"
            )
