"""``hil-bench regress BASE NEW``: two campaigns of the same runs, one per version, and the diff.

Exit status: 0 no regression, 1 a regression, 2 a usage error (one line naming the
argument, or the file and line), 3 a run that broke.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from functools import cache, partial
from pathlib import Path

from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from dpkit.yamlfile import ParameterError
from hil_bench.atomic import write_text_atomic
from hil_bench.cluster import SERIAL
from hil_bench.junit import ERRORS, CaseResult, write_junit
from hil_bench.regress import capability as cap
from hil_bench.regress.behaviour import first_divergence, output_tags
from hil_bench.regress.beside import beside_runs, in_background
from hil_bench.regress.change import change_between
from hil_bench.regress.checks import junit_cases
from hil_bench.regress.outcome import (
    ScenarioOutcome,
    cost_of,
    cost_regression,
    metric_changes,
    verdict_change,
)
from hil_bench.regress.page import write_page
from hil_bench.regress.runs import PlannedRun, execute, plan, seeds_of
from hil_bench.regress.versions import Version, read_version
from hil_bench.suite import scenario_files
from hil_bench.targets import target_of

PASSED, REGRESSED, BAD_INPUT, BROKEN = 0, 1, 2, 3
DEFAULT_SCENARIOS = ("scenarios/dp2", "scenarios/paper_beam_sea.yaml")
SIDES = ("base", "new")


def _check_compiles(version: Version, dialect: str = "codesys") -> None:
    """Refuse a version whose ST does not compile, at its file:line."""
    from plc.softplc import StError, compile_st

    try:
        compile_st(version.st_dir, dialect, "python")
    except StError as exc:
        where = str(exc).replace(str(version.st_dir), version.origin)
        raise ParameterError(f"{version.spec}: {where}") from None


def _files(patterns: list[str]) -> list[Path]:
    files: list[Path] = []
    for pattern in patterns:
        files += [f for f in scenario_files(pattern) if f not in files]
    return files


def _pairs(runs: list[PlannedRun]) -> dict[tuple[Path, object], dict[str, PlannedRun]]:
    """The runs by scenario file and seed, each a BASE and a NEW run by side."""
    out: dict[tuple[Path, object], dict[str, PlannedRun]] = {}
    for r in runs:
        out.setdefault((r.source, r.seed), {})[r.side] = r
    return out


Diverge = Callable[[Path, Path], "dict | None"]
"""The first divergence of the outputs of the runs in two folders (BASE's, NEW's), as a dict."""


def _diverge(versions: dict[str, Version]) -> Diverge:
    """:data:`Diverge` over the output tags of both versions, each pair compared once."""
    tags = list(
        dict.fromkeys(output_tags(versions["base"].tags) + output_tags(versions["new"].tags))
    )

    @cache
    def diverge(base: Path, new: Path) -> dict | None:
        d = first_divergence(base / "log.csv", new / "log.csv", tags)
        return None if d is None else vars(d)

    return diverge


def _outcome(runs: list[PlannedRun], diverge: Diverge) -> ScenarioOutcome:
    """The outcome of one scenario's runs (both sides, every seed)."""
    by_seed = {seed: pair for (_, seed), pair in _pairs(runs).items()}
    summaries = {side: [json.loads(by_seed[s][side].summary_file.read_text()) for s in by_seed]
                 for side in SIDES}  # fmt: skip
    divergences = [diverge(pair["base"].folder, pair["new"].folder) for pair in by_seed.values()]
    costs = {side: cost_of(summaries[side]) for side in SIDES}
    scenario = runs[0].scenario
    costs["cycle_ms"] = scenario.plc.cycle_ms
    costs["regression"] = cost_regression(costs["base"], costs["new"], scenario.plc.cycle_ms)
    verdicts = [(b["verdict"], n["verdict"], verdict_change(b["verdict"], n["verdict"]))
                for b, n in zip(summaries["base"], summaries["new"], strict=True)]  # fmt: skip
    return ScenarioOutcome(
        scenario.name, str(runs[0].source), list(by_seed), verdicts, divergences,
        metric_changes(summaries["base"], summaries["new"]), costs,
        {side: [str(by_seed[s][side].folder) for s in by_seed] for side in SIDES},
    )  # fmt: skip


def _headline(outcomes: list[ScenarioOutcome], broken: int) -> str:
    """The one line: no behavioural change, or how many changed and regressed; first, how
    many scenarios broke and were not compared."""
    lost = f"{broken} scenarios broke and were not compared; " if broken else ""
    same = sum(o.identical for o in outcomes)
    if same == len(outcomes):
        return f"{lost}no behavioural change in {len(outcomes)} scenarios"
    regressed = sum(o.regression for o in outcomes)
    return (f"{lost}behaviour changed in {len(outcomes) - same} of {len(outcomes)} scenarios; "
            f"{regressed} regressed")  # fmt: skip


def _overlays(outcomes: list[ScenarioOutcome]) -> dict[str, str]:
    """Each changed scenario's first seed, BASE and NEW overlaid on the paper's figures."""
    from hil_bench.report.pages import overlay_figures
    from hil_bench.runlog import read_run

    return {
        o.name: overlay_figures([read_run(o.folders["base"][0]), read_run(o.folders["new"][0])])
        for o in outcomes
        if not o.identical
    }


def _progress(console: Console) -> Progress:
    return Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                    TimeElapsedColumn(), console=console)  # fmt: skip


def run(args: argparse.Namespace, console: Console) -> int:
    """Run the regression of ``args.new`` against ``args.base``; the exit status."""
    out = Path(args.out)
    if args.capability not in cap.METHODS:
        raise ParameterError(f"--capability {args.capability}: one of {', '.join(cap.METHODS)}")
    target = target_of(args.target)
    if target is None:
        from hil_bench.targets import check_target

        raise ParameterError(f"--target: {check_target(args.target)}")
    versions = {"base": read_version(args.base, out), "new": read_version(args.new, out)}
    if target.runs_st:
        for v in versions.values():
            _check_compiles(v)
    files = _files(args.scenarios or list(DEFAULT_SCENARIOS))
    runs = plan(files, versions, args.target, seeds_of(args.seeds), out)
    for side in SIDES:
        v = versions[side]
        console.print(escape(f"{side.upper()} {v.spec}: version {v.folder.name}"), highlight=False)
    unique = list({r.folder: r for r in runs}.values())
    todo = [r for r in unique if r.done() is None]
    engine = {"scheduler": args.scheduler, "workers": args.workers}
    study = partial(cap.studies, versions, args.capability, runs[0].scenario.vessel,
                    args.headings_step, out, engine, console)  # fmt: skip
    early = study if args.capability == "quasi-static" else None
    beside = None if args.scheduler == SERIAL else in_background(partial(beside_runs, todo, early))
    broken: dict[str, str] = {}
    diverge = _diverge(versions)
    partners: dict[Path, list[dict[str, PlannedRun]]] = {}
    for pair in _pairs(runs).values():
        for r in pair.values():
            partners.setdefault(r.folder, []).append(pair)
    with _progress(console) as bar:
        task = bar.add_task(f"{len(unique)} runs, {len(unique) - len(todo)} on disk",
                            total=len(todo))  # fmt: skip

        def done(case: CaseResult) -> None:  # compares a pair at once, while others run
            bar.advance(task)
            if case.verdict in ERRORS:
                broken[case.name] = case.message
                return
            for pair in partners.get(Path(case.folder), ()):
                if all(r.done() is not None for r in pair.values()):
                    diverge(pair["base"].folder, pair["new"].folder)

        execute(runs, args.scheduler, args.workers, done)
    made = None if beside is None else beside()
    change = change_between(versions["base"], versions["new"])
    doc: dict = {
        "base": {"spec": versions["base"].spec, "digest": versions["base"].digest,
                 "notes": versions["base"].notes},
        "new": {"spec": versions["new"].spec, "digest": versions["new"].digest,
                "notes": versions["new"].notes},
        "target": args.target,
        "seeds": seeds_of(args.seeds),
        "change": change.to_dict(),
    }  # fmt: skip
    outcomes = []
    for source in files:
        mine = [r for r in runs if r.source == source]
        if mine[0].scenario.name in broken or not all(r.summary_file.is_file() for r in mine):
            broken.setdefault(mine[0].scenario.name, "a run left no summary.json")
            continue
        outcomes.append(_outcome(mine, diverge))
    doc["scenarios"] = [o.to_dict() for o in outcomes]
    doc["headline"] = _headline(outcomes, len(broken))
    doc["capability"] = None
    if args.capability != "none":
        studies = made if made is not None else study()
        changes = cap.capability_changes(studies["base"], studies["new"])
        doc["capability"] = {"method": args.capability, **studies, "changes": changes}
    regressions = [o.name for o in outcomes if o.regression]
    if doc["capability"] and any(c["regression"] for c in doc["capability"]["changes"]):
        regressions.append("capability")
    doc["regressions"] = regressions
    doc["broken"] = broken
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out / "regress.json", json.dumps(doc, indent=1) + "\n")
    page = write_page(out / "regress.html", doc, _overlays(outcomes))
    if args.junit is not None:
        write_junit(junit_cases(doc, args.target, broken), args.junit, suite="hil-bench regress")
    _say(console, doc, outcomes, page)
    if broken:
        return BROKEN
    return REGRESSED if regressions else PASSED


def _say(console: Console, doc: dict, outcomes: list[ScenarioOutcome], page: Path) -> None:
    console.print(escape(doc["headline"]), highlight=False)
    for o in outcomes:
        if o.identical and not o.regression:
            continue
        first = next(d for d in o.divergences if d is not None) if not o.identical else None
        where = "" if first is None else f"; diverges at t = {first['t_s']:g} s in {first['tag']}"
        verdicts = ", ".join(f"{b} -> {n}" for b, n, _ in o.verdicts)
        flag = "REGRESSION" if o.regression else "improvement" if o.improvement else "changed"
        console.print(escape(f"{o.name}: {flag}: {verdicts}{where}"), highlight=False)
    capability = doc["capability"]
    if capability:
        drops = [c for c in capability["changes"] if c["regression"]]
        console.print(escape(f"capability ({capability['method']}): "
                             f"{capability['base']['notation']['text']} -> "
                             f"{capability['new']['notation']['text']}, {len(drops)} headings "
                             "dropped a step"), highlight=False)  # fmt: skip
    for side in SIDES:
        for note in doc[side]["notes"]:
            console.print(escape(f"{side.upper()}: {note}"), highlight=False)
    for name, why in doc["broken"].items():
        console.print(f"[red]broken:[/] {escape(name)}: {escape(why)}", highlight=False)
    console.print(escape(f"wrote {page}, regress.json"), highlight=False)
