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
from collections.abc import Iterator
from pathlib import Path

from rich.console import Console

from dpkit.yamlfile import ParameterError
from hil_bench.atomic import write_text_atomic
from hil_bench.capability.capacity import capacity
from hil_bench.capability.regulator import make_regulator_allocator, vessel_slots
from hil_bench.capability.study import CaseResult, QuasiStatic, headings, notation, worst_of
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


def quasi_static(
    versions: dict[str, Version], vessel_name: str, headings_step: float, out: Path
) -> Iterator[tuple[str, dict]]:  # fmt: skip
    """The quasi-static study of each of ``versions``, as (key, study) when each is made: per
    case (intact, each redundancy group, worst) the capability number and limiting wind per
    heading, and the notation. The versions share one study, so the vessel's mean loads at
    each step and heading are computed once for all; only the allocation is each version's.

    Raises
    ------
    ParameterError
        If a version's ST has no FB_FAL the probe can call, or its parameters are refused.
    """
    from plc.reference.params import load_parameters

    if not versions:
        return
    vessel = load_vessel(resolve_vessel_path(vessel_name))
    kinds: dict[str, list[str]] = {}
    for t in vessel.params.thrusters:
        kinds.setdefault(t.kind, []).append(t.name)
    heading_list = headings(headings_step)
    names = [t.name for t in vessel.params.thrusters]
    groups = {g.name: g for g in vessel.params.redundancy_groups}
    cases = {case: capacity(vessel.params, group, POWER_RESERVE)
             for case, group in (("intact", None), *groups.items())}  # fmt: skip
    shared: QuasiStatic | None = None
    for key, version in versions.items():
        params = load_parameters(version.params)
        folder = study_folder(out, version, "quasi-static", headings_step)
        try:
            slots = vessel_slots(kinds)
            new_fal = st_allocation_factory(version.st_dir, folder / "probe",
                                            round(1000.0 * params.cycle_s))  # fmt: skip
        except (ValueError, StError) as exc:
            raise ParameterError(f"{version.spec}: capability: {exc}") from None
        allocate = make_regulator_allocator(params, slots, new_fal)
        if shared is None:
            shared = QuasiStatic(vessel, read_table(DEFAULT_TABLE), allocate, DYNAMIC_ALLOWANCE)
        shared.allocate = allocate  # the mean loads it keeps are the vessel's, not the version's
        results = {case: shared.case(cap, heading_list, names) for case, cap in cases.items()}
        results["worst"] = (worst_of({g: results[g] for g in groups}) if groups
                            else results["intact"])  # fmt: skip
        yield key, _quasi_static_doc(results, heading_list)


def _quasi_static_doc(results: dict[str, CaseResult], heading_list: list[float]) -> dict:
    """``capability.json`` of a quasi-static study's ``results`` by case."""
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


def studies(
    versions: dict[str, Version], method: str, vessel: str, headings_step: float, out: Path,
    engine: dict, console: Console,
) -> dict[str, dict]:  # fmt: skip
    """The ``method`` study of each of ``versions`` (by side), each read back from ``out``
    when it is there, and each version's made once however many sides name it."""
    unique = {v.digest: v for v in versions.values()}
    docs, todo = {}, {}
    for digest, version in unique.items():
        path = study_folder(out, version, method, headings_step) / "capability.json"
        if path.is_file():
            docs[digest] = json.loads(path.read_text())
        else:
            todo[digest] = version
    if method == "quasi-static":
        for digest, doc in quasi_static(todo, vessel, headings_step, out):
            path = study_folder(out, todo[digest], method, headings_step) / "capability.json"
            write_text_atomic(path, json.dumps(doc, indent=1) + "\n")
            docs[digest] = doc
    else:
        for digest, version in todo.items():
            folder = study_folder(out, version, method, headings_step)
            folder.mkdir(parents=True, exist_ok=True)
            docs[digest] = time_domain(version, vessel, headings_step, folder, engine, console)
    return {side: docs[v.digest] for side, v in versions.items()}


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
