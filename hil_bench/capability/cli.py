"""``hil-bench capability``: DP station-keeping capability plots, DNV-ST-0111 style."""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from rich.console import Console

from dpkit.yamlfile import ParameterError, load_yaml
from hil_bench.capability.capacity import capacity
from hil_bench.capability.optimal import allocate_optimal
from hil_bench.capability.output import write_outputs
from hil_bench.capability.page import write_page
from hil_bench.capability.regulator import make_regulator_allocator, vessel_slots
from hil_bench.capability.study import (
    DIRECTION_CONVENTION,
    QuasiStatic,
    headings,
    notation,
    worst_of,
)
from hil_bench.capability.table import read_table
from hil_bench.provenance import sha256_file
from plc.reference.params import load_parameters
from vessel_model.params import resolve_vessel_path
from vessel_model.vessel import Vessel, load_vessel


def _vessel_of(arg: str) -> Path:
    """The vessel file named by a vessel name or file, or by a scenario's ``vessel``."""
    path = resolve_vessel_path(arg)
    data = load_yaml(path)
    if isinstance(data, dict) and "thrusters" in data:
        return path
    from hil_bench.scenario import load_scenario

    return resolve_vessel_path(load_scenario(path).vessel)


def run(args: argparse.Namespace, console: Console) -> int:
    """Run the study and write its outputs; 0 on success."""
    try:
        heading_list = headings(args.headings_step)
    except ValueError as exc:
        raise ParameterError(str(exc)) from None
    vessel_path = _vessel_of(args.vessel)
    vessel = load_vessel(vessel_path)
    table = read_table(args.table)
    groups = {g.name: g for g in vessel.params.redundancy_groups}
    wanted = [c.strip() for c in args.cases.split(",") if c.strip()]
    for c in wanted:
        if c not in ("intact", "worst", *groups):
            known = ", ".join(("intact", "worst", *groups))
            raise ParameterError(f"--cases: unknown case {c!r}; known: {known}")
    if not groups and "worst" in wanted:
        raise ParameterError(f"{vessel_path}: redundancy_groups: none declared, no worst case")
    if args.method == "time-domain":
        from hil_bench.capability.td_run import run_time_domain

        return run_time_domain(args, console, vessel_path, vessel, table, heading_list, wanted)
    allocate = _allocator(args.allocation, vessel)
    study = QuasiStatic(vessel, table, allocate, args.dynamic_allowance)
    names = [t.name for t in vessel.params.thrusters]
    results = {}
    with console.status("quasi-static capability ...") as status:
        for case, group in (("intact", None), *groups.items()):
            status.update(f"quasi-static capability: {case}")
            cap = capacity(vessel.params, group, args.power_reserve)
            results[case] = study.case(cap, heading_list, names)
    worst = worst_of({g: results[g] for g in groups}) if groups else results["intact"]
    results["worst"] = worst
    marks = notation(results["intact"], worst, heading_list)
    text = "DP Capability-L2({A}, {B}, {C}, {D})".format(**marks)
    doc = {
        "method": "quasi-static",
        "level": "L2",
        "allocation": args.allocation,
        "vessel": vessel.params.name,
        "vessel_file": str(vessel_path),
        "dynamic_allowance": args.dynamic_allowance,
        "power_reserve": args.power_reserve,
        "direction_convention": DIRECTION_CONVENTION,
        "headings_deg": heading_list,
        "notation": {**marks, "text": text},
        "table": table.to_dict(),
        "provenance": {
            "vessel_sha256": sha256_file(vessel_path),
            "table_sha256": sha256_file(Path(args.table)),
        },
        "runs": [],
    }
    json_path, csv_path = write_outputs(args.out, doc, {c: results[c] for c in wanted})
    write_study_page(args.out, args.overlay)
    console.print(f"{text}  ({args.allocation} allocation, x{args.dynamic_allowance} loads)")
    console.print(f"{DIRECTION_CONVENTION}")
    console.print(f"wrote {json_path}, {csv_path.name} and capability.html")
    return 0


def write_study_page(out: Path, overlays: list[Path]) -> Path:
    """capability.html in ``out`` for its capability.json and the ``overlays``."""
    studies = []
    for path in [out / "capability.json", *overlays]:
        try:
            doc = json.loads(Path(path).read_text())
        except (OSError, ValueError) as exc:
            raise ParameterError(f"--overlay {path}: not a capability.json ({exc})") from None
        studies.append((doc, Path(os.path.relpath(Path(path).parent, out))))
    return write_page(out, studies)


def _allocator(name: str, vessel: Vessel):
    if name == "optimal":
        return allocate_optimal
    kinds: dict[str, list[str]] = {}
    for t in vessel.params.thrusters:
        kinds.setdefault(t.kind, []).append(t.name)
    try:
        slots = vessel_slots(kinds)
    except ValueError as exc:
        raise ParameterError(str(exc)) from None
    return make_regulator_allocator(load_parameters(), slots)
