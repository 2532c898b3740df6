"""What each ``hil-bench`` command does, once :mod:`hil_bench.cli` has read its options
(imported only then: ``--help`` and a bad option load none of this)."""

from __future__ import annotations

import argparse
from pathlib import Path

from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from dpkit import terminal
from dpkit.yamlfile import ParameterError
from hil_bench.cli import BAD_INPUT, BROKEN, FAILED, INTERRUPTED, PASSED
from hil_bench.grading import PASSING
from hil_bench.junit import INVALID, CaseResult, write_junit
from hil_bench.links import URL_FORMS, scheme_of
from hil_bench.live import LiveView, lag_bound_s
from hil_bench.overrides import option_keys, override
from hil_bench.probe import inspect
from hil_bench.scenario import Scenario, load_scenario
from hil_bench.session import RunInterrupted, RunResult, RunStoppedError, finish, run_scenario
from hil_bench.simulate import run_drift
from hil_bench.suite import (
    SuiteInterrupted,
    case_of,
    iter_cases,
    load_suite,
    run_suite,
    scenario_files,
)
from hil_bench.validation import start
from hil_bench.views import drift_table, probe_table, suite_table, verdict_table, verdict_text
from plc.tags import load_tags


def _overrides(args: argparse.Namespace, scenario: Scenario) -> Scenario:
    """The scenario with ``--target``, ``--duration-s``, ``--speed``, ``--tags`` and
    ``--word-order`` applied."""
    return override(
        scenario,
        target=getattr(args, "target", None),
        duration_s=getattr(args, "duration_s", None),
        speed=_speed(args),
        tags=getattr(args, "tags", None),
        word_order=getattr(args, "word_order", None),
    )


def _speed(args: argparse.Namespace) -> float | None:
    return getattr(args, "speed", None)


def _show(result: RunResult, console: Console) -> None:
    console.print(verdict_table(result.summary))
    console.print(f"verdict: {verdict_text(result.verdict)}")
    if result.summary.get("incomplete"):
        console.print(f"[yellow]incomplete:[/] {escape(result.summary['incomplete'])}",
                      highlight=False, soft_wrap=True)  # fmt: skip
    for warning in result.summary.get("warnings", []):
        console.print(f"[yellow]warning:[/] {escape(warning)}", highlight=False)
    console.print(f"run folder: {escape(str(result.folder))}", highlight=False)
    if result.report_error is not None:
        console.print(f"[yellow]report:[/] {escape(result.report_error)}", highlight=False)
    elif result.report.exists():
        console.print(f"report: {escape(str(result.report))}", highlight=False)


def _describe(scenario: Scenario) -> str:
    kind = scenario.kind
    how = f"{kind.mode}: {kind.describe(scenario)}{start(scenario)}"
    return f"vessel {scenario.vessel}, {scenario.duration_s:g} s, {how}"


def run(args: argparse.Namespace, console: Console) -> int:
    scenario = _overrides(args, load_scenario(args.scenario))
    speed = _speed(args)
    console.print(f"[bold]{escape(scenario.name)}[/]: {escape(scenario.description)}",
                  highlight=False)  # fmt: skip
    console.print(escape(_describe(scenario)), highlight=False)
    try:
        result = run_scenario(
            scenario,
            args.out,
            speed=speed,
            view=lambda bench: LiveView(
                console, scenario.duration_s, bench, lag_max_s=lag_bound_s(scenario, speed)
            ),
        )
    except RunInterrupted as stop:
        _show(stop.result, console)
        terminal.console(stderr=True).print(
            "[yellow]interrupted:[/] run stopped; graded as far as it got"
        )
        return INTERRUPTED
    except RunStoppedError as stop:  # what was recorded is graded; main() says why it stopped
        if stop.result is not None:
            _show(stop.result, console)
        raise
    if args.junit is not None:
        case = case_of(scenario, result.summary, result.summary["wall_s"] or 0.0, result.folder)
        write_junit([case], args.junit)
    _show(result, console)
    return PASSED if result.passed else FAILED


def suite(args: argparse.Namespace, console: Console) -> int:
    # the options once, then every file loads and validates; one that cannot is an INVALID
    # case, the rest run
    option_keys(target=args.target, tags=args.tags, word_order=args.word_order)
    files = scenario_files(args.scenarios)
    scenarios = load_suite(files, lambda f: _overrides(args, load_scenario(f)))
    speed = _speed(args)
    errors = terminal.console(stderr=True)
    out = args.out or Path("runs") / "suite"
    with Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=console,
    ) as progress:
        task = progress.add_task(f"{len(scenarios)} scenarios", total=len(scenarios))

        def done(case: CaseResult) -> None:
            progress.advance(task)
            progress.console.print(f"{escape(case.name)}: {verdict_text(case.verdict)}",
                                   highlight=False)  # fmt: skip
            if case.verdict == INVALID:  # each broken file named, as it is found
                errors.print(f"[red]error:[/] {escape(case.message)}", highlight=False,
                             soft_wrap=True)  # fmt: skip

        try:
            results = run_suite(scenarios, out, speed, args.workers, done, args.scheduler)
        except SuiteInterrupted as stop:
            results = stop.results
    console.print(suite_table(list(iter_cases(results))))
    if args.junit is not None:
        console.print(f"JUnit: {write_junit(results, args.junit)}")
    if len(results) < len(scenarios):  # Ctrl-C: what is done is kept, the rest not run
        errors.print(
            f"[yellow]interrupted:[/] {len(results)} of {len(scenarios)} scenarios done; "
            f"their run folders are in {escape(str(out))}",
            highlight=False,
            soft_wrap=True,
        )
        return INTERRUPTED
    if any(c.verdict == INVALID for c in results):
        return BAD_INPUT
    if any(c.verdict == "BROKEN" for c in results):
        return BROKEN
    return PASSED if all(c.verdict in PASSING for c in results) else FAILED


def report(args: argparse.Namespace, console: Console) -> int:
    result = finish(args.run_dir)
    warn = terminal.console(stderr=True)
    for damage in result.summary["damaged_rows"]:
        warn.print(f"[yellow]warning:[/] {escape(damage)}; row passed over", highlight=False,
                   soft_wrap=True)  # fmt: skip
    _show(result, console)
    if result.passed:
        return PASSED
    return FAILED if result.summary["complete"] else BROKEN


def _stale(folder: Path, summary: dict, last_t_s: float | None) -> str | None:
    """Why the ``summary`` of the run in ``folder`` does not describe its ``log.csv``,
    whose last row is at ``last_t_s`` (s; None without rows), or None if it does."""
    said = summary.get("simulated_s")
    if last_t_s is None:
        ends = "has no rows"
    elif not isinstance(said, int | float) or abs(last_t_s - said) > 1e-6 * max(1.0, said):
        ends = f"ends at t = {last_t_s:g} s"
    else:
        return None
    return (f"{folder / 'summary.json'} is stale: {folder / 'log.csv'} {ends}, but the "
            f"summary says {said} s were simulated; `hil-bench report {folder}` grades it "
            "again")  # fmt: skip


def compare(args: argparse.Namespace, console: Console) -> int:
    from rich.table import Table

    from hil_bench.provenance import input_differences
    from hil_bench.report import metric_differences, write_comparison
    from hil_bench.report.verdict import last_time_s
    from hil_bench.runlog import read_run

    runs = [read_run(d) for d in args.runs]
    warn = terminal.console(stderr=True)
    for d, run in zip(args.runs, runs, strict=True):
        if run.summary is None:
            run.summary = finish(d, report=False).summary
        elif (stale := _stale(d, run.summary, last_time_s(run))) is not None:
            warn.print(f"[yellow]warning:[/] {escape(stale)}", highlight=False, soft_wrap=True)
    differ = input_differences([run.meta for run in runs])
    if differ:
        terminal.console(stderr=True).print(
            f"[yellow]warning:[/] the runs differ in {escape(', '.join(differ))}: not the same "
            "unit under test",
            highlight=False,
            soft_wrap=True,
        )
    path = write_comparison(runs, args.out or Path(args.runs[0]) / "compare.html")
    rows = metric_differences(runs)
    for k, (d, run) in enumerate(zip(args.runs, runs, strict=True), start=1):
        console.print(escape(f"run {k}: {run.meta['scenario']} {run.meta['mode']} ({d})"),
                      highlight=False)  # fmt: skip
    table = Table(title="Metrics against run 1")
    table.add_column("criterion")
    for k in range(1, len(runs) + 1):
        table.add_column(f"run {k}", justify="right")
    for k in range(2, len(runs) + 1):
        table.add_column(f"Δ run {k}", justify="right")
    for row in rows:
        table.add_row(*row)
    console.print(table)
    console.print(f"comparison: {path}")
    return PASSED


def simulate(args: argparse.Namespace, console: Console) -> int:
    scenario = _overrides(args, load_scenario(args.scenario))
    console.print(f"[bold]{escape(scenario.name)}[/]: {escape(scenario.description)}",
                  highlight=False)  # fmt: skip
    console.print(
        f"vessel {scenario.vessel}, {scenario.duration_s:g} s at dt {scenario.dt_s:g} s,"
        " fast time, thrusters idle (free drift)"
    )
    console.print(drift_table(run_drift(scenario)))
    return PASSED


def probe(args: argparse.Namespace, console: Console) -> int:
    tags = load_tags(args.tags)
    if scheme_of(args.url) is None:
        raise ParameterError(f"probe: expected {URL_FORMS}, got {args.url}")
    found = inspect(args.url, tags, cycle_ms=args.cycle_ms, speed=args.speed,
                    word_order=args.word_order)  # fmt: skip
    console.print(probe_table(args.url, tags, found.values, found.rtt_s, found.where,
                              found.word_order))  # fmt: skip
    for warning in found.warnings:
        console.print(f"[yellow]warning:[/] {escape(warning)}", highlight=False, soft_wrap=True)
    return PASSED


def capability(args: argparse.Namespace, console: Console) -> int:
    """``hil-bench capability``."""
    from hil_bench.capability import cli as capability_cli

    return capability_cli.run(args, console)


def regress(args: argparse.Namespace, console: Console) -> int:
    """``hil-bench regress BASE NEW``."""
    from hil_bench.regress import command as regress_command

    return regress_command.run(args, console)


def fmu(args: argparse.Namespace, console: Console) -> int:
    """``hil-bench fmu vessel|plc|osp``."""
    from hil_bench.fmu import cli as fmu_cli

    return fmu_cli.run(args, console)
