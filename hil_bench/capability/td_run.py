"""``hil-bench capability --method time-domain``: the campaign, its progress and outputs."""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from dpkit.yamlfile import ParameterError
from hil_bench.atomic import write_text_atomic
from hil_bench.capability.engines import DaskEngine, SerialEngine
from hil_bench.capability.output import SCHEMA
from hil_bench.capability.study import BOW_SECTOR_DEG, DIRECTION_CONVENTION
from hil_bench.capability.table import EnvironmentTable
from hil_bench.capability.time_domain import (
    CRITERIA,
    campaign,
    criteria_limits,
    expected_trials,
    trial_scenario,
)
from hil_bench.cluster import SERIAL
from hil_bench.provenance import sha256_file
from vessel_model.vessel import Vessel

ROOT_SEED = 2026
"""Root of the trials' seeds: ``SeedSequence(ROOT_SEED).spawn(n)``."""


def trial_seeds(n: int) -> list[int]:
    """``n`` independent seeds (32-bit), the same for every campaign of ``n`` seeds."""
    return [int(s.generate_state(1)[0]) for s in np.random.SeedSequence(ROOT_SEED).spawn(n)]


def run_time_domain(
    args: argparse.Namespace,
    console: Console,
    vessel_path: Path,
    vessel: Vessel,
    table: EnvironmentTable,
    heading_list: list[float],
    wanted: list[str],
    program: dict | None = None,
) -> int:
    """Run (or resume) the campaign into ``args.out`` and write its outputs; ``program`` is
    the trials' ``plc`` section (None: ``plc/st``)."""
    if args.seeds < 1:
        raise ParameterError(f"--seeds {args.seeds}: must be at least 1")
    if not args.duration_s > 0:
        raise ParameterError(f"--duration-s {args.duration_s}: must be positive")
    params = vessel.params
    groups = {g.name: g for g in params.redundancy_groups}
    cases = [c for c in wanted if c != "worst"]
    if "worst" in wanted:
        cases += [g for g in groups if g not in cases]
    limits = criteria_limits(args.criteria, params)
    seeds = trial_seeds(args.seeds)

    def make(case: str, heading: float, step: int, seed: int) -> dict:
        return trial_scenario(
            str(Path(vessel_path).resolve()), params, table, step, heading,
            groups.get(case), seed, args.duration_s, limits, args.preroll_s, program,
        )  # fmt: skip

    pairs = [(c, h) for c in cases for h in heading_list]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.scheduler == SERIAL:
        engine = SerialEngine(out)
    else:
        engine = DaskEngine(out, args.scheduler, args.workers)
    total = expected_trials(len(pairs), len(table.steps), len(seeds))
    failed = [0]
    columns = (
        TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
        TextColumn("failed {task.fields[failed]}"), TimeElapsedColumn(), TimeRemainingColumn(),
    )  # fmt: skip
    try:
        with Progress(*columns, console=console, transient=False) as bar:
            task = bar.add_task("trials", total=total, failed=0)

            def tick(summary: dict) -> None:
                failed[0] += 0 if summary["passed"] else 1
                bar.update(task, advance=1, failed=failed[0])

            state, trials = campaign(pairs, len(table.steps), seeds, make, engine, tick)
            bar.update(task, total=len(trials), completed=len(trials))
    except KeyboardInterrupt:
        engine.close()
        console.print(f"stopped: the trials done are kept in {out / 'trials'}; run the same "
                      "command again to resume")  # fmt: skip
        return 130
    engine.close()
    numbers = {c: [state[(c, h)].lo for h in heading_list] for c in cases}
    if "worst" in wanted:
        numbers["worst"] = [min(numbers[g][i] for g in groups) for i in range(len(heading_list))]
        worst_group = [
            min(groups, key=lambda g, i=i: numbers[g][i]) for i in range(len(heading_list))
        ]
    doc = _document(args, vessel_path, vessel, table, heading_list, wanted, numbers, trials)
    if "worst" in wanted:
        doc["cases"]["worst"]["group"] = worst_group
    write_text_atomic(out / "capability.json", json.dumps(doc, indent=1) + "\n")
    _csv(out, doc)
    drawn = draw_limiting_reports(out, doc, 1 if args.scheduler == SERIAL else args.workers)
    from hil_bench.capability.cli import write_study_page

    write_study_page(out, args.overlay)
    text = doc["notation"]["text"] if doc["notation"] else "no notation (needs intact and worst)"
    console.print(f"{text}  (time-domain, {len(trials)} trials, criteria {args.criteria})")
    console.print(DIRECTION_CONVENTION)
    console.print(f"wrote {out / 'capability.json'}, capability.csv and capability.html; "
                  f"the reports of the {drawn} limiting trials (any other: hil-bench report "
                  "TRIAL/run)")  # fmt: skip
    return 0


def draw_limiting_reports(out: Path, doc: dict, processes: int | None) -> int:
    """Draw the report of each trial the page links (the one at each heading's limit, per
    case) where it is not drawn yet, on ``processes`` local processes (None: one per core;
    1: in this one); the number of such trials."""
    from hil_bench.capability.page import limiting_runs

    folders = {t["folder"] for case in doc["cases"] for t in limiting_runs(doc, case) if t}
    undrawn = [out / f for f in sorted(folders) if not (out / f / "report.html").exists()]
    processes = min(processes or os.cpu_count() or 1, len(undrawn))
    if processes <= 1:
        for folder in undrawn:
            _draw(folder)
    else:  # spawned: the campaign's cluster may have left threads behind in this process
        spawn = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(processes, mp_context=spawn) as pool:
            list(pool.map(_draw, undrawn))
    return len(folders)


def _draw(folder: Path) -> None:
    """Grade the trial in ``folder`` from its log again and draw its report."""
    from hil_bench.session import finish

    finish(folder)


def _document(args, vessel_path, vessel, table, heading_list, wanted, numbers, trials) -> dict:
    def wind(n: int) -> float:
        return table.steps[n - 1].wind_m_s if n > 0 else 0.0

    cases = {
        c: {
            "number": numbers[c],
            "limiting_level": [float(n) for n in numbers[c]],
            "limiting_wind_m_s": [wind(n) for n in numbers[c]],
            "utilisation": {},
        }
        for c in wanted
    }
    notation = None
    if "intact" in numbers and "worst" in numbers:
        bow = [i for i, h in enumerate(heading_list) if min(h, 360 - h) <= BOW_SECTOR_DEG]
        a, b = min(numbers["intact"][i] for i in bow), min(numbers["intact"])
        c, d = min(numbers["worst"][i] for i in bow), min(numbers["worst"])
        notation = {"A": a, "B": b, "C": c, "D": d, "text": f"DP Capability-L3({a}, {b}, {c}, {d})"}
    return {
        "schema": SCHEMA,
        "method": "time-domain",
        "level": "L3",
        "allocation": "regulator (the ST program, SIL-ST)",
        "vessel": vessel.params.name,
        "vessel_file": str(vessel_path),
        "criteria": {"name": args.criteria, "meaning": CRITERIA[args.criteria]},
        "duration_s": args.duration_s,
        "preroll_s": args.preroll_s,
        "seeds": trial_seeds(args.seeds),
        "direction_convention": DIRECTION_CONVENTION,
        "headings_deg": heading_list,
        "cases": cases,
        "notation": notation,
        "table": table.to_dict(),
        "provenance": {
            "vessel_sha256": sha256_file(Path(vessel_path)),
            "table_sha256": sha256_file(Path(args.table)),
        },
        "runs": sorted(
            ({**t, "folder": f"trials/{t['id']}/run"} for t in trials),
            key=lambda t: (t["case"], t["heading_deg"], t["step"], t["seed"]),
        ),
    }


def _csv(out: Path, doc: dict) -> None:
    lines = ["case,heading_deg,number,limiting_level,limiting_wind_m_s,group"]
    for name, r in doc["cases"].items():
        for i, h in enumerate(doc["headings_deg"]):
            group = r.get("group", [""] * len(doc["headings_deg"]))[i]
            lines.append(
                f"{name},{h},{r['number'][i]},{r['limiting_level'][i]},"
                f"{r['limiting_wind_m_s'][i]},{group}"
            )
    write_text_atomic(out / "capability.csv", "\n".join(lines) + "\n")
