"""capability.json and capability.csv.

capability.json (``schema`` "hil-bench-capability/1"):

- ``method``: "quasi-static"; ``level``: "L2"; ``allocation``: "optimal" | "regulator";
- ``vessel``, ``vessel_file``; ``dynamic_allowance``; ``power_reserve`` (fraction);
- ``direction_convention``: how to read ``headings_deg`` (weather FROM, relative to the
  bow, clockwise: 0 head-on, 90 from starboard); ``headings_deg``: list of degrees;
- ``cases``: each case name (``intact``, ``worst``, a redundancy group) maps to
  ``number`` (capability number per heading, 0 when not even step 1 holds),
  ``limiting_level`` (continuous table level per heading), ``limiting_wind_m_s`` (per
  heading), ``utilisation`` (thruster -> list per heading, 0..1 of its range, null when
  the case has lost it) and, for ``worst``, ``group`` (the group that decides per heading);
- ``notation``: ``A``, ``B``, ``C``, ``D`` and ``text``, e.g. "DP Capability-L2(8, 6, 5, 3)";
- ``table``: the environment table used (``name``, ``source``, ``steps``);
- ``provenance``: SHA-256 of the vessel file and the table file; ``runs``: the provenance
  of time-domain trials (empty for quasi-static).

capability.csv: one row per case and heading: case, heading_deg, number,
limiting_level, limiting_wind_m_s, group, then util_<thruster> per thruster.
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

from hil_bench.atomic import write_text_atomic
from hil_bench.capability.study import CaseResult

SCHEMA = "hil-bench-capability/1"


def _num(x: float) -> float | None:
    return None if math.isnan(x) else round(float(x), 4)


def case_dict(r: CaseResult) -> dict:
    """A case as written under ``cases``."""
    out = {
        "number": list(r.number),
        "limiting_level": [round(x, 4) for x in r.level],
        "limiting_wind_m_s": [round(x, 3) for x in r.limiting_wind_m_s],
        "utilisation": {n: [_num(x) for x in v] for n, v in r.utilisation.items()},
    }
    if r.group is not None:
        out["group"] = list(r.group)
    return out


def write_outputs(out_dir: Path, doc: dict, cases: dict[str, CaseResult]) -> tuple[Path, Path]:
    """Write capability.json (``doc`` plus ``cases``) and capability.csv into ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    doc = {"schema": SCHEMA, **doc, "cases": {k: case_dict(v) for k, v in cases.items()}}
    json_path = out_dir / "capability.json"
    write_text_atomic(json_path, json.dumps(doc, indent=1) + "\n")
    names = list(next(iter(cases.values())).utilisation) if cases else []
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["case", "heading_deg", "number", "limiting_level", "limiting_wind_m_s", "group"]
               + [f"util_{n}" for n in names])  # fmt: skip
    for name, r in cases.items():
        for i, h in enumerate(doc["headings_deg"]):
            use = [_num(r.utilisation[n][i]) for n in names]
            w.writerow(
                [name, h, r.number[i], round(r.level[i], 4), round(r.limiting_wind_m_s[i], 3),
                 r.group[i] if r.group else ""] + ["" if u is None else u for u in use]
            )  # fmt: skip
    csv_path = out_dir / "capability.csv"
    write_text_atomic(csv_path, buf.getvalue())
    return json_path, csv_path
