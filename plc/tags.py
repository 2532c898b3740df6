"""The signal interface (``plc/tags.yaml``): loading, validation, and checking against the ST."""

from __future__ import annotations

from dataclasses import dataclass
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

    @property
    def registers(self) -> int:
        """Number of holding registers it occupies."""
        return IEC_TYPES[self.iec_type]


def load_tags(path: str | Path = TAGS_FILE) -> list[Tag]:
    """Read and validate a tag file: names unique, types known, registers not overlapping.

    Raises
    ------
    ParameterError
        Naming the file, line and tag.
    """
    root = Section(load_yaml(path), str(path))
    prefix = root.text("opcua_prefix", "")
    tags: list[Tag] = []
    used: dict[int, str] = {}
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
        )
        s.done()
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
    return tags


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
