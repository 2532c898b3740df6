"""Write ``plc/st/GVL_PAR.st``, the regulator's parameter list, from ``plc/params.yaml``.

Run ``python -m plc.gvl_par`` after changing the parameters; a test checks the ST
file is current, so the ST and the Python reference always share their numbers.
Each declaration comes from one entry of the schema (:mod:`plc.param_schema`); tables
are padded to its ``table_len`` so that one interpolation function serves all.
"""

from __future__ import annotations

import sys
from pathlib import Path

from plc.param_schema import SCHEMA, Param
from plc.reference.params import PARAMS_FILE, RegulatorParameters, load_parameters

GVL_FILE = Path(__file__).resolve().parent / "st" / "GVL_PAR.st"


def _real(x: float) -> str:
    text = repr(float(x))
    return text if ("." in text or "e" in text) else text + ".0"


def _comment(doc: str, unit: str) -> str:
    return f"(* {doc} ({unit}) *)" if unit not in ("", "-") else f"(* {doc} *)"


def _array(name: str, values: tuple[float, ...], length: int, comment: str) -> str:
    padded = list(values) + [0.0] * (length - len(values))
    body = ", ".join(_real(v) for v in padded)
    return f"    {name} : ARRAY[1..{length}] OF REAL := [{body}]; {comment}"


def _declare(p: Param, value, tables: set[str]) -> list[str]:
    """The GVL_PAR declarations of parameter ``p`` with ``value``."""
    if p.columns:
        return [
            _array(name, tuple(row[k] for row in value), len(value), _comment(doc, p.unit))
            for k, (name, doc) in enumerate(p.gvl)
        ]
    ((name, doc),) = p.gvl
    if p.table is not None:
        lines = []
        if p.table not in tables:  # the table's point count comes before its first column
            tables.add(p.table)
            lines.append(f"    i{p.table}N : INT := {len(value)}; "
                         f"(* points used in the {p.table} tables *)")  # fmt: skip
        return [*lines, _array(name, value, SCHEMA.table_len, _comment(doc, p.unit))]
    if p.length is not None:
        return [_array(name, value, p.length, _comment(doc, p.unit))]
    literal = str(value) if p.iec_type == "INT" else _real(value)
    return [f"    {name} : {p.iec_type} := {literal}; {_comment(doc, p.unit)}"]


def render(p: RegulatorParameters) -> str:
    """The ST text of GVL_PAR for parameters ``p``, one declaration per schema entry."""
    lines = [
        "(* Parameters of the DP regulator. GENERATED from plc/params.yaml by",
        "   `python -m plc.gvl_par` (see plc/params_schema.yaml): edit the YAML, not",
        "   this file. *)",
        "VAR_GLOBAL",
    ]
    tables: set[str] = set()
    for param in SCHEMA.params:
        lines += _declare(param, getattr(p, param.field), tables)
    lines.append("END_VAR")
    return "\n".join(lines) + "\n"


def main() -> int:
    """Write GVL_PAR.st; with ``--check``, exit 1 if it is out of date."""
    text = render(load_parameters(PARAMS_FILE))
    if "--check" in sys.argv[1:]:
        current = GVL_FILE.read_text(encoding="utf-8") if GVL_FILE.exists() else ""
        if current != text:
            print(f"{GVL_FILE.name} is out of date: run python -m plc.gvl_par", file=sys.stderr)
            return 1
        return 0
    GVL_FILE.write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
