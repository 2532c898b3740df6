"""What identifies the unit under test: a sha256 of every input file of a run.

A run's ``run.json`` records, under ``inputs``, one entry per file, by a label that is
the same for every run that has such a file:

- ``scenario``: its file and the files it extends, hashed together;
- ``params``, ``tags``: the regulator's parameters and the tag file;
- ``vessel``, ``hydro``: the vessel file and its hydrodynamic tables;
- the program: ``st/<file>`` for each ST file the soft-PLC compiles (the scenario's
  ``plc.st``, by default ``plc/st``) and ``engine`` (the soft-PLC's own sources, hashed
  together) in SIL-ST and on the embedded soft-PLC; ``reference/<file>`` for each module
  of the Python reference regulator in SIL.

A PLC on the network runs a program the bench cannot read: its run records the bench's
own copy of the ST under ``st/`` and says so in ``program``.

:func:`input_differences` names the labels on which runs differ, for ``compare``.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from pathlib import Path

import yaml

from hil_bench.scenario import Scenario
from plc.reference.params import PARAMS_FILE
from plc.tags import TAGS_FILE
from vessel_model.params import resolve_vessel_path

ENGINE_DIR = Path(__file__).resolve().parents[1] / "plc" / "softplc"
"""The soft-PLC engine (compiler, runtime, servers): hashed as one input, ``engine``."""


def sha256_file(path: Path) -> str:
    """The sha256 of a file's bytes (hex)."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _entry(path: Path) -> dict[str, str]:
    return {"path": str(path), "sha256": sha256_file(path)}


def _engine() -> dict[str, str]:
    """The soft-PLC engine's sources (``*.py``, ``*.lark``, ``*.st``): names and bytes, hashed
    together."""
    digest = hashlib.sha256()
    for p in sorted(ENGINE_DIR.rglob("*")):
        if p.suffix in (".py", ".lark", ".st") and "__pycache__" not in p.parts:
            digest.update(p.relative_to(ENGINE_DIR).as_posix().encode() + b"\0" + p.read_bytes())
    return {"path": str(ENGINE_DIR), "sha256": digest.hexdigest()}


def _program(scenario: Scenario) -> tuple[dict, dict[str, dict[str, str]]]:
    """Where the program comes from, as its target says, and its files by label."""
    kind = scenario.kind
    folder, pattern, runs = kind.program(scenario)
    files = {f"{kind.program_label}/{p.name}": _entry(p) for p in sorted(folder.glob(pattern))}
    if kind.hashes_engine:
        files["engine"] = _engine()
    return {"folder": str(folder), "runs": runs}, files


def run_inputs(scenario: Scenario) -> tuple[dict, dict[str, dict[str, str]]]:
    """The program's description and every input file of ``scenario`` on its target.

    Returns
    -------
    program : dict
        ``folder`` and ``runs`` (what runs it, and whether the hashes are of what it runs).
    inputs : dict
        Label to ``{"path", "sha256"}``.
    """
    vessel = resolve_vessel_path(scenario.vessel)
    hydro = vessel.parent / yaml.safe_load(vessel.read_text(encoding="utf-8"))["hydro_tables"]
    inputs = {
        "scenario": {"path": ", ".join(scenario.sources), "sha256": scenario.sha256},
        "params": _entry(PARAMS_FILE),
        "tags": _entry(Path(scenario.link.get("tags", TAGS_FILE))),
        "vessel": _entry(vessel),
        "hydro": _entry(hydro),
    }
    program, files = _program(scenario)
    return program, {**inputs, **files}


def input_differences(metas: Sequence[dict]) -> list[str]:
    """The labels of inputs and versions on which the runs of ``metas`` differ.

    An input some runs do not have (an ST file of a SIL-ST run against the reference of a
    SIL run: that difference is the comparison) is not one; a run recorded before inputs
    were hashed is named as ``inputs (not recorded in run K)``.
    """
    out: list[str] = []
    missing = [k for k, m in enumerate(metas, start=1) if "inputs" not in m]
    if missing:
        out.append(f"inputs (not recorded in run {', '.join(map(str, missing))})")
    for field in ("inputs", "versions"):
        tables = [m[field] for m in metas if field in m]
        labels = sorted({label for t in tables for label in t})
        for label in labels:
            values = {_value(t[label]) for t in tables if label in t}
            if len(values) > 1:
                out.append(label if field == "inputs" else f"version of {label}")
    return out


def _value(entry: dict | str) -> str:
    return entry["sha256"] if isinstance(entry, dict) else str(entry)
