"""``hil-bench plc export`` and ``import``: an ST folder to a PLCopen XML file and back."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from plc.param_schema import PARAMS_FILE, SCHEMA

from .errors import StError
from .plcopen_export import export_project, write_project
from .plcopen_import import read_objects
from .source import load_sources


def task_cycle_ms() -> int:
    """The task interval of the export: ``cycle_s`` of ``plc/params.yaml``, in ms."""
    return round(1000.0 * SCHEMA.read(PARAMS_FILE)["cycle_s"])


def export_file(st: str | Path, xml: str | Path, program: str = "DP_MAIN") -> int:
    """Write the ST at ``st`` as the PLCopen XML project ``xml``; returns its POU count.

    Raises
    ------
    StError
        For ST that does not parse, or an ``xml`` that cannot be written.
    """
    root = export_project(load_sources(st), program, task_cycle_ms())
    try:
        Path(xml).write_bytes(write_project(root))
    except OSError as exc:
        raise StError(f"cannot write '{xml}': {exc.strerror}") from None
    return len(root.findall(".//{*}pou"))


@dataclass(frozen=True)
class Imported:
    """What an import wrote, and the ``.st`` files of the folder it did not write."""

    written: list[Path]
    others: list[Path]


def import_file(xml: str | Path, st_dir: str | Path) -> Imported:
    """Write each object of the PLCopen XML file ``xml`` to ``st_dir/<name>.st``.

    Raises
    ------
    StError
        Naming the XML file and line of what cannot be imported, or a folder that cannot
        be written.
    """
    objects = read_objects(xml)
    folder = Path(st_dir)
    names = [o.name.lower() for o in objects]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise StError(f"'{xml}' holds two objects named {twice[0]} (names are case-insensitive)")
    written = []
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for obj in objects:
            path = folder / f"{obj.name}.st"
            path.write_text(obj.text, encoding="utf-8")
            written.append(path)
    except OSError as exc:
        raise StError(f"cannot write into '{folder}': {exc.strerror}") from None
    others = sorted(p for p in folder.glob("*.st") if p not in written)
    return Imported(written, others)
