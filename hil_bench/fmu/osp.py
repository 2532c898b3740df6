"""An Open Simulation Platform system structure (``OspSystemStructure.xml``) joining the
vessel FMU and the PLC FMU on the tag file's connections, stepped in the bench's order.

Both FMUs step at the vessel's ``dt_s`` (the bench exchanges with the PLC every step). The
initial values restate the scenario: its environment and start position on the vessel, its
task and the operator's panel (auto-position at its set-point) on the PLC, so that an OSP
user changes the weather or the set-point here, without building the FMUs again.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

from hil_bench.fmu.build import (
    PLC_FMU,
    VESSEL_FMU,
    Parameters,
    Sources,
    build_plc,
    build_vessel,
    plc_parameters,
    vessel_parameters,
)
from hil_bench.fmu.names import FMI_TYPES, OPERATOR, PLC, VESSEL, connections, variable_name
from plc.tags import TO_PLC, Tag, load_tags

OSP_FILE = "OspSystemStructure.xml"
OSP_NAMESPACE = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"


def _text(fmi_type: str, value: Any) -> str:
    if fmi_type == "Boolean":
        return "true" if value else "false"
    return repr(float(value)) if fmi_type == "Real" else str(value)


def _initial_values(parent: ET.Element, values: Parameters) -> None:
    node = ET.SubElement(parent, "InitialValues")
    for name, (fmi_type, value, _) in values.items():
        item = ET.SubElement(node, "InitialValue", variable=name)
        ET.SubElement(item, fmi_type, value=_text(fmi_type, value))


def operator_values(tags: list[Tag], setpoint: tuple[float, float, float]) -> Parameters:
    """The PLC inputs of the operator's panel: auto-position (mode 1) at ``setpoint``, as a
    run's operator selects it at the start."""
    panel = {"mode": 1, "north_m": setpoint[0], "east_m": setpoint[1], "heading_deg": setpoint[2]}
    out: Parameters = {}
    for t in tags:
        if t.direction == TO_PLC and t.bench and t.bench.startswith(OPERATOR):
            out[variable_name(t)] = (FMI_TYPES[t.iec_type], panel[t.bench[len(OPERATOR) :]], "")
    return out


def write_structure(folder: Path, src: Sources) -> Path:
    """Write ``OspSystemStructure.xml`` into ``folder`` for the FMUs :data:`VESSEL_FMU` and
    :data:`PLC_FMU` beside it."""
    tags = load_tags(src.tags)
    root = ET.Element("OspSystemStructure", xmlns=OSP_NAMESPACE, version="0.1")
    ET.SubElement(root, "StartTime").text = "0.0"
    ET.SubElement(root, "BaseStepSize").text = repr(src.dt_s)
    ET.SubElement(root, "Algorithm").text = "fixedStep"
    simulators = ET.SubElement(root, "Simulators")
    step = repr(src.dt_s)
    vessel = ET.SubElement(simulators, "Simulator", name=VESSEL, source=VESSEL_FMU, stepSize=step)
    _initial_values(vessel, vessel_parameters(src))
    plc = ET.SubElement(simulators, "Simulator", name=PLC, source=PLC_FMU, stepSize=step)
    _initial_values(plc, {**plc_parameters(src), **operator_values(tags, src.setpoint)})
    joins = ET.SubElement(root, "Connections")
    for c in connections(tags):
        join = ET.SubElement(joins, "VariableConnection")
        ET.SubElement(join, "Variable", simulator=c.source, name=c.name)
        ET.SubElement(join, "Variable", simulator=c.target, name=c.name)
    ET.indent(root, space="  ")
    path = Path(folder) / OSP_FILE
    path.write_bytes(ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n")
    return path


def build_system(folder: Path, src: Sources) -> dict[str, Path]:
    """Both FMUs and the system structure in ``folder`` (made if missing)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    return {
        "vessel": build_vessel(folder / VESSEL_FMU, src),
        "plc": build_plc(folder / PLC_FMU, src),
        "structure": write_structure(folder, src),
    }
