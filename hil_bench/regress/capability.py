"""Each version's station-keeping capability, and what changed in it.

``quasi-static`` is ``hil-bench capability``'s study with ``--allocation regulator`` (its
table, dynamic allowance 1.25 and 10 % power reserve), the allocation being the version's
own ``FB_FAL`` on the soft-PLC engine (:mod:`hil_bench.regress.st_allocation`) with the
version's parameters. ``time-domain`` is ``hil-bench capability --method time-domain``
with the version's ST in every trial (intact and worst, the campaign's defaults). Each
study is kept as ``OUT/capability/<version>-<method>/capability.json`` and read back when
it is there, so a BASE already studied costs nothing.

A heading where NEW's capability number is lower than BASE's, in any case, has dropped a
Beaufort step: a regression.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from rich.console import Console

from dpkit.yamlfile import ParameterError
from hil_bench.atomic import write_text_atomic
from hil_bench.capability.capacity import capacity
from hil_bench.capability.regulator import make_regulator_allocator, vessel_slots
from hil_bench.capability.study import QuasiStatic, headings, notation, worst_of
from hil_bench.capability.table import DEFAULT_TABLE, read_table
from hil_bench.regress.st_allocation import st_allocation_factory
from hil_bench.regress.versions import DIGEST_HEX, Version
from plc.softplc import StError
from vessel_model.params import resolve_vessel_path
from vessel_model.vessel import load_vessel

METHODS = ("quasi-static", "time-domain", "none")
DYNAMIC_ALLOWANCE = 1.25
POWER_RESERVE = 0.10


def study_folder(out: Path, version: Version, method: str, headings_step: float) -> Path:
    return Path(out) / "capability" / f"{version.digest[:DIGEST_HEX]}-{method}-{headings_step:g}"


def quasi_static(version: Version, vessel_name: str, headings_step: float, folder: Path) -> dict:
    """The quasi-static study of ``version``: per case (intact, each redundancy group,
    worst) the capability number and limiting wind per heading, and the notation.

    Raises
    ------
    ParameterError
        If the version's ST has no FB_FAL the probe can call, or its parameters are refused.
    """
    from plc.reference.params import load_parameters

    vessel_path = resolve_vessel_path(vessel_name)
    vessel = load_vessel(vessel_path)
    params = load_parameters(version.params)
    kinds: dict[str, list[str]] = {}
    for t in vessel.params.thrusters:
        kinds.setdefault(t.kind, []).append(t.name)
    try:
        slots = vessel_slots(kinds)
        new_fal = st_allocation_factory(version.st_dir, folder / "probe",
                                        round(1000.0 * params.cycle_s))  # fmt: skip
    except (ValueError, StError) as exc:
        raise ParameterError(f"{version.spec}: capability: {exc}") from None
    allocate = make_regulator_allocator(params, slots, new_fal)
    study = QuasiStatic(vessel, read_table(DEFAULT_TABLE), allocate, DYNAMIC_ALLOWANCE)
    heading_list = headings(headings_step)
    names = [t.name for t in vessel.params.thrusters]
    groups = {g.name: g for g in vessel.params.redundancy_groups}
    results = {
        case: study.case(capacity(vessel.params, group, POWER_RESERVE), heading_list, names)
        for case, group in (("intact", None), *groups.items())
    }
    results["worst"] = worst_of({g: results[g] for g in groups}) if groups else results["intact"]
    marks = notation(results["intact"], results["worst"], heading_list)
    return {
        "method": "quasi-static",
        "allocation": "regulator (the version's FB_FAL on the soft-PLC engine)",
        "headings_deg": heading_list,
        "cases": {
            c: {
                "number": r.number,
                "limiting_wind_m_s": r.limiting_wind_m_s,
                **({"group": r.group} if r.group else {}),
            }
            for c, r in results.items()
        },
        "notation": {**marks, "text": "DP Capability-L2({A}, {B}, {C}, {D})".format(**marks)},
    }


def time_domain(
    version: Version, vessel_name: str, headings_step: float, folder: Path, engine: dict,
    console: Console,
) -> dict:  # fmt: skip
    """The time-domain campaign of ``version`` into ``folder`` (intact and worst, one seed,
    the campaign's defaults); ``engine`` gives ``scheduler`` and ``workers``."""
    from hil_bench.capability.td_run import run_time_domain

    vessel_path = resolve_vessel_path(vessel_name)
    vessel = load_vessel(vessel_path)
    args = argparse.Namespace(
        seeds=1, duration_s=1200.0, preroll_s=None, criteria="paper", table=DEFAULT_TABLE,
        out=folder, overlay=[], **engine,
    )  # fmt: skip
    status = run_time_domain(args, console, vessel_path, vessel, read_table(DEFAULT_TABLE),
                             headings(headings_step), ["intact", "worst"],
                             program={"st": str(version.st_dir.resolve())})  # fmt: skip
    if status != 0:
        raise KeyboardInterrupt
    return json.loads((folder / "capability.json").read_text())


def study(
    version: Version, method: str, vessel: str, headings_step: float, out: Path,
    engine: dict, console: Console,
) -> dict:  # fmt: skip
    """The ``method`` study of ``version``, read back from ``out`` when it is there."""
    folder = study_folder(out, version, method, headings_step)
    path = folder / "capability.json"
    if path.is_file():
        return json.loads(path.read_text())
    folder.mkdir(parents=True, exist_ok=True)
    if method == "quasi-static":
        doc = quasi_static(version, vessel, headings_step, folder)
        write_text_atomic(path, json.dumps(doc, indent=1) + "\n")
        return doc
    return time_domain(version, vessel, headings_step, folder, engine, console)


def capability_changes(base: dict, new: dict) -> list[dict]:
    """Per case and heading where the number or limiting wind differs: both values, and
    ``regression`` when NEW's number is lower (a Beaufort step dropped)."""
    out = []
    for case, b in base["cases"].items():
        n = new["cases"].get(case)
        if n is None:
            continue
        for i, h in enumerate(base["headings_deg"]):
            bn, nn = b["number"][i], n["number"][i]
            bw, nw = b["limiting_wind_m_s"][i], n["limiting_wind_m_s"][i]
            if bn != nn or bw != nw:
                out.append({"case": case, "heading_deg": h, "base_number": bn,
                            "new_number": nn, "base_wind_m_s": bw, "new_wind_m_s": nw,
                            "regression": nn < bn})  # fmt: skip
    return out
