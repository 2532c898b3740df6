"""``hil-bench fmu``: build the FMUs, or both and the OSP system structure."""

from __future__ import annotations

import argparse

from rich.console import Console
from rich.markup import escape

from hil_bench.fmu.build import Sources, build_plc, build_vessel
from hil_bench.fmu.osp import build_system


def run(args: argparse.Namespace, console: Console) -> int:
    """Build what ``args.kind`` names; 0 when written.

    Raises
    ------
    ParameterError
        A bad scenario, tag, vessel or ST file, named with its line.
    """
    src = Sources.of_scenario(args.scenario, args.st) if args.scenario else Sources()
    if args.st is not None and args.scenario is None:
        src = Sources(st=args.st)
    if args.kind == "vessel":
        written = {"vessel": build_vessel(args.out, src)}
    elif args.kind == "plc":
        written = {"plc": build_plc(args.out, src)}
    else:
        written = build_system(args.out, src)
    for what, path in written.items():
        console.print(f"{what}: {escape(str(path))}", highlight=False)
    return 0
