"""FMU variable names and types, from the tag file: one vocabulary through the tag file, the
log and the FMUs.

A signal with a tag is named by its ``bench`` name, or by its tag where it has none
(``GVL_IO.udiBenchHeartbeat``, ``GVL_IO.rTauX``); its FMI type follows its IEC type. The
vessel's true state and power are named by their ``log.csv`` columns
(:mod:`hil_bench.fmu.state`).
"""

from __future__ import annotations

from dataclasses import dataclass

from plc.softplc.task import STATUS_TAGS
from plc.tags import BENCH_HEARTBEAT, FROM_PLC, TO_PLC, Tag

FMI_TYPES = {"BOOL": "Boolean", "INT": "Integer", "UINT": "Integer", "WORD": "Integer",
             "DINT": "Integer", "UDINT": "Integer", "REAL": "Real"}  # fmt: skip
"""FMI 2.0 type of each IEC type the tag file carries (FMI 2.0 has no unsigned integer: a
UDINT past 2**31 - 1 reads as a negative Integer)."""
OPERATOR = "operator."
"""Prefix of the ``bench`` names the operator's panel gives (no FMU drives them)."""


def variable_name(tag: Tag) -> str:
    """The FMU variable of ``tag``: its ``bench`` name, else the tag."""
    return tag.bench or tag.tag


def describe(tag: Tag) -> str:
    """The variable's description: the tag, its IEC type and unit."""
    unit = f", {tag.unit}" if tag.unit else ""
    return f"{tag.tag} ({tag.iec_type}{unit})"


def vessel_gives(tag: Tag) -> bool:
    """Whether the vessel FMU drives the PLC input ``tag`` (a sensor signal or the bench
    heartbeat; the operator's set-points come from the master)."""
    if tag.direction != TO_PLC:
        return False
    if tag.role == BENCH_HEARTBEAT:
        return True
    return tag.bench is not None and not tag.bench.startswith(OPERATOR)


def vessel_takes(tag: Tag) -> bool:
    """Whether the vessel FMU takes the PLC output ``tag`` (a thruster command)."""
    return tag.direction == FROM_PLC and tag.bench is not None


def plc_publishes(tag: Tag) -> bool:
    """Whether the PLC FMU has ``tag`` as an output: every program output, and the runtime
    status the soft-PLC's task publishes (no protocol server's counters: it has none)."""
    return tag.direction == FROM_PLC and (not tag.runtime or tag.tag in STATUS_TAGS)


@dataclass(frozen=True)
class Connection:
    """One variable connection of the system structure: ``source``'s output ``name`` drives
    ``target``'s input of the same name, of FMI type ``fmi_type``."""

    source: str
    target: str
    name: str
    fmi_type: str


VESSEL, PLC = "vessel", "plc"
"""The simulator names in the system structure."""


def connections(tags: list[Tag]) -> list[Connection]:
    """The connections between the vessel FMU and the PLC FMU, in tag-file order."""
    out = []
    for t in tags:
        kind = FMI_TYPES[t.iec_type]
        if vessel_gives(t):
            out.append(Connection(VESSEL, PLC, variable_name(t), kind))
        elif vessel_takes(t):
            out.append(Connection(PLC, VESSEL, variable_name(t), kind))
    return out
