"""Building the FMUs: what a scenario gives them, their resources, and pythonfmu's build.

Each FMU carries its files in its resources (the tag file, the vessel file and its
hydrodynamic tables, or the ST) and :data:`~hil_bench.fmu.slave.SETTINGS`: those files'
places and the parameters' values from the scenario. The code is the installed project's:
the FMU's script only imports its class (docs/fmu.md: known limits).
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dpkit.yamlfile import ParameterError, load_yaml
from hil_bench.bench_io import BenchIO
from hil_bench.fmu.slave import SETTINGS
from plc import ST_DIR
from plc.softplc.task import TaskConfig
from plc.tags import TAGS_FILE, load_tags
from vessel_model import Environment, load_vessel
from vessel_model.environment import Current, Waves, Wind
from vessel_model.params import resolve_vessel_path
from vessel_model.vessel import DEFAULT_DT_S

PROGRAM = "DP_MAIN"
"""The PROGRAM the PLC FMU's task runs, as SIL-ST's."""
VESSEL_FMU, PLC_FMU = "dp_vessel.fmu", "dp_regulator.fmu"
"""The FMUs' file names in a system structure's folder."""
DEFAULT_DURATION_S = 1200.0
"""The default experiment's stop time without a scenario (s): the paper's case."""
Parameters = dict[str, tuple[str, Any, str]]
"""Parameter name to (FMI type, value, description)."""


@dataclass(frozen=True)
class Sources:
    """What an FMU is built from: a scenario's, or the bench's defaults.

    Attributes
    ----------
    vessel : str
        Bundled vessel name or vessel file.
    tags : Path
        The tag file.
    dt_s, duration_s : float
        The vessel's step and the default experiment's stop time (s).
    environment : Environment
    initial : dict
        ``north_m``, ``east_m``, ``heading_deg`` as the scenario's ``initial`` gives them.
    setpoint : (float, float, float)
        The operator's north (m), east (m) and heading (deg).
    plc : TaskConfig
    st : Path
        The ST folder or file.
    estimator : str
        ``lowpass``, ``observer``, or empty for the program's own.
    """

    vessel: str = "psv"
    tags: Path = TAGS_FILE
    dt_s: float = DEFAULT_DT_S
    duration_s: float = DEFAULT_DURATION_S
    environment: Environment = field(default_factory=Environment)
    initial: tuple[tuple[str, float], ...] = (("north_m", 0.0), ("east_m", 0.0),
                                              ("heading_deg", 0.0))  # fmt: skip
    setpoint: tuple[float, float, float] = (0.0, 0.0, 0.0)
    plc: TaskConfig = field(default_factory=TaskConfig)
    st: Path = ST_DIR
    estimator: str = ""

    @classmethod
    def of_scenario(cls, path: str | Path, st: Path | None = None) -> Sources:
        """The sources of the scenario file at ``path``; ``st`` instead of its ``plc.st``.

        Raises
        ------
        ParameterError
            Naming the scenario file, line and key.
        """
        from hil_bench.scenario import load_scenario

        s = load_scenario(path)
        raw = s.data.get("initial") or {}
        initial = tuple((key, float(raw.get(key, 0.0))) for key, _ in cls.initial)
        return cls(vessel=s.vessel, tags=Path(s.link.get("tags", TAGS_FILE)), dt_s=s.dt_s,
                   duration_s=s.duration_s, environment=s.environment, initial=initial,
                   setpoint=s.setpoint, plc=s.plc, st=st or Path(s.st_path),
                   estimator=s.estimator or "")  # fmt: skip


def _fmi_type(value: Any) -> str:
    if isinstance(value, bool):
        return "Boolean"
    if isinstance(value, int):
        return "Integer"
    return "String" if isinstance(value, str) else "Real"


def vessel_parameters(src: Sources) -> Parameters:
    """The vessel FMU's parameters: the environment by the scenario's keys (an absent part
    as calm: zero speed or Hs), the start position and the step."""
    env = src.environment
    out: Parameters = {"environment.seed": ("Integer", env.seed, "seed of the waves, gusts, "
                                            "current and sensor noise")}  # fmt: skip
    parts = {"wind": env.wind or Wind(0.0, 0.0), "current": env.current or Current(0.0, 0.0),
             "waves": env.waves or Waves(0.0, 10.0, 0.0)}  # fmt: skip
    for part, value in parts.items():
        for key, v in dataclasses.asdict(value).items():
            note = "; 0: DNV's rule" if key == "gamma" else ""
            v = 0.0 if v is None else v
            name = f"environment.{part}.{key}"
            out[name] = (_fmi_type(v), v, f"the scenario's {name}{note}")
    for key, v in src.initial:
        out[f"initial.{key}"] = ("Real", v, f"the scenario's initial.{key}")
    out["dt_s"] = ("Real", src.dt_s, "the vessel's step (s); a communication step is a whole "
                   "number of it")  # fmt: skip
    return out


def plc_parameters(src: Sources) -> Parameters:
    """The PLC FMU's parameters: the scenario's ``plc`` task keys (``watchdog_ms`` 0 for the
    cycle time) and its estimator."""
    out: Parameters = {}
    for key, v in dataclasses.asdict(src.plc).items():
        note = "; 0: the cycle time" if key == "watchdog_ms" else ""
        v = 0.0 if v is None else v
        out[f"plc.{key}"] = (_fmi_type(v), v, f"the scenario's plc.{key}{note}")
    out["plc.estimator"] = ("String", src.estimator, "lowpass, observer, or empty: the "
                            "program's own GVL_PAR")  # fmt: skip
    return out


def _vessel_files(vessel: str) -> dict[str, Path]:
    """The vessel file and its hydrodynamic tables, by their place in the resources."""
    path = resolve_vessel_path(vessel)
    tables = load_yaml(path).get("hydro_tables")
    rel = Path(str(tables))
    if rel.is_absolute() or ".." in rel.parts:
        raise ParameterError(f"{path}: hydro_tables: the vessel FMU takes tables beside the "
                             f"vessel file or below it, not {tables}")  # fmt: skip
    return {f"vessel/{path.name}": path, f"vessel/{rel.as_posix()}": path.parent / rel}


def _st_files(st: Path) -> dict[str, Path]:
    files = [st] if st.is_file() else sorted(st.glob("*.st"))
    return {f"st/{f.name}": f for f in files}


def build_vessel(out: Path, src: Sources) -> Path:
    """Build the vessel FMU at ``out``.

    Raises
    ------
    ParameterError
        A tag naming no signal of the vessel, a bad vessel file (its file, line and key).
    """
    from hil_bench.fmu.vessel_slave import DpVessel

    tags = load_tags(src.tags)
    BenchIO(tags, load_vessel(src.vessel))  # refuses a tag the vessel has no signal for
    files = {"tags.yaml": src.tags, **_vessel_files(src.vessel)}
    settings = {"vessel": next(k for k in files if k.startswith("vessel/")), "tags": "tags.yaml",
                "duration_s": src.duration_s, "parameters": vessel_parameters(src)}  # fmt: skip
    return _build(DpVessel, "dp_vessel", out, settings, files)


def build_plc(out: Path, src: Sources) -> Path:
    """Build the PLC FMU at ``out``; the ST is compiled once on the Python backend first,
    and the tags checked against it.

    Raises
    ------
    ParameterError
        An ST error (its file:line:column), a tag the program lacks, a cycle the program
        does not integrate over.
    """
    from hil_bench.fmu.plc_slave import DpRegulator
    from hil_bench.links.softplc import SoftPlcLink
    from plc.softplc import StError

    tags = load_tags(src.tags)
    try:
        SoftPlcLink(tags, dataclasses.replace(src.plc, backend="python"), src.st, PROGRAM)
    except StError as exc:
        raise ParameterError(str(exc)) from None
    files = {"tags.yaml": src.tags, **_st_files(src.st)}
    settings = {"tags": "tags.yaml", "program": PROGRAM, "duration_s": src.duration_s,
                "dt_s": src.dt_s, "parameters": plc_parameters(src)}  # fmt: skip
    return _build(DpRegulator, "dp_regulator", out, settings, files)


def _build(slave: type, stem: str, out: Path, settings: dict, files: dict[str, Path]) -> Path:
    """pythonfmu's build of ``slave`` with ``files`` and ``settings`` in its resources, its
    model description completed (:func:`_declare_unknowns`), written to ``out``."""
    from pythonfmu import FmuBuilder

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="dp_fmu_") as tmp:
        stage = Path(tmp)
        script = stage / f"{stem}.py"
        script.write_text(_script(slave), encoding="utf-8")
        res = stage / "resources"
        res.mkdir()
        (res / SETTINGS).write_text(json.dumps(settings, indent=1), encoding="utf-8")
        for place, source in files.items():
            (res / place).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(source, res / place)
        try:
            built = FmuBuilder.build_FMU(script, dest=stage / "built.fmu",
                                         project_files=sorted(res.iterdir()))  # fmt: skip
        finally:  # the builder leaves its script importable; the FMU's own copy is the one
            sys.modules.pop(stem, None)
            while str(stage) in sys.path:
                sys.path.remove(str(stage))
        partial = out.with_name(out.name + ".partial")
        _declare_unknowns(Path(built), partial)
        partial.replace(out)
    return out


def _script(slave: type) -> str:
    """The FMU's script: it imports ``slave`` from the installed project.

    pythonfmu 0.7 releases, each time it instantiates the FMU, a reference to this module's
    globals that it only borrowed, and runs the file again in them; each run adds one, so
    that a second instance in the same process (fmpy, then libcosim) finds them intact.
    """
    return (f'"""{slave.__name__}: its code is the installed dp-hil-bench\'s."""\n\n'
            f"from {slave.__module__} import {slave.__name__}\n\n"
            "# pythonfmu drops a reference to these globals per instance: keep one per run\n"
            'globals().setdefault("_kept", []).append(globals())\n\n'
            f'__all__ = ["{slave.__name__}"]\n')  # fmt: skip


def _declare_unknowns(src: Path, dest: Path) -> None:
    """Copy the FMU ``src`` to ``dest`` with its outputs declared in ModelStructure as FMI
    2.0 asks: each output among the InitialUnknowns (pythonfmu leaves them out), and as
    depending on no input at the same instant (no direct feedthrough: an output changes
    only in a step)."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = _completed(data)
            zout.writestr(item, data)


def _completed(description: bytes) -> bytes:
    root = ET.fromstring(description)
    structure = root.find("ModelStructure")
    outputs = structure.find("Outputs") if structure is not None else None
    if outputs is None:
        return description
    for unknown in outputs:
        unknown.set("dependencies", "")
    initial = ET.Element("InitialUnknowns")
    for unknown in outputs:
        ET.SubElement(initial, "Unknown", index=unknown.get("index", ""))
    structure.insert(list(structure).index(outputs) + 1, initial)
    ET.indent(root, space="\t")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)
