"""The options of ``hil-bench fmu`` (loads nothing of the engine: ``--help`` stays quick)."""

from __future__ import annotations

import argparse
from pathlib import Path

KINDS = {
    "vessel": "the vessel simulator as an FMU (FILE)",
    "plc": "the soft-PLC running the ST as an FMU (FILE)",
    "osp": "both FMUs and the OSP system structure joining them, in a folder (DIR)",
}
"""What ``hil-bench fmu KIND`` builds."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the options of ``hil-bench fmu`` to ``p``."""
    p.add_argument("kind", choices=tuple(KINDS), help="; ".join(f"{k}: {v}"
                   for k, v in KINDS.items()))  # fmt: skip
    p.add_argument("--out", type=Path, required=True, metavar="FILE|DIR",
                   help="the FMU file (vessel, plc) or the folder (osp) to write")  # fmt: skip
    p.add_argument("--scenario", type=Path, help="scenario YAML file whose vessel, tags, "
                   "step, environment, start, task, ST and set-point the FMUs take as their "
                   "defaults (default: the psv, plc/tags.yaml, plc/st, calm, at rest at the "
                   "origin)")  # fmt: skip
    p.add_argument("--st", type=Path, help="plc, osp: the ST folder or file the PLC FMU runs "
                   "(default: the scenario's plc.st, else plc/st)")  # fmt: skip
