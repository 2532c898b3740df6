"""hil-bench: run DP test scenarios against a PLC or the soft-PLC, record, grade and report them.

Exit status: 0 the run passed (or failed as its scenario predicts), 1 it failed its
criteria, 2 a usage or configuration error, 3 the run broke or the PLC cannot be reached
(run, suite and probe alike), 130 interrupted.
"""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from dpkit import terminal
from dpkit.options import SPEED_RANGE, WORKERS_RANGE, within
from dpkit.yamlfile import ParameterError
from hil_bench.capability import cli as capability_cli
from hil_bench.grading import PASSING
from hil_bench.junit import INVALID, CaseResult, write_junit
from hil_bench.links import URL_FORMS, scheme_of
from hil_bench.live import LiveView, lag_bound_s
from hil_bench.overrides import option_keys, override
from hil_bench.probe import inspect
from hil_bench.readiness import FRESH_S
from hil_bench.scenario import MAX_DURATION_S, Scenario, load_scenario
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
from hil_bench.targets import BrokenRunError
from hil_bench.views import drift_table, probe_table, suite_table, verdict_table, verdict_text
from plc.softplc import cli as softplc_cli
from plc.tags import TAGS_FILE, load_tags

PASSED, FAILED, BAD_INPUT, BROKEN, INTERRUPTED = 0, 1, 2, 3, 130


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
    how = f"{kind.mode}: {kind.describe(scenario)}{_start(scenario)}"
    return f"vessel {scenario.vessel}, {scenario.duration_s:g} s, {how}"


def _start(scenario: Scenario) -> str:
    """How the run starts: after the wait for a PLC to be ready, and settled or at rest."""
    wait = ""
    if scenario.kind.wall_clock:
        wait = (f"; first waits for the PLC: standby with its references and gyros admitted "
                f"for {FRESH_S:g} s of its time, then auto")  # fmt: skip
    p = scenario.preroll
    return wait + ("" if p is None else f"; starts settled, after a {p.duration_s:g} s pre-roll")


def _run(args: argparse.Namespace, console: Console) -> int:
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


def _suite(args: argparse.Namespace, console: Console) -> int:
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


def _validate(args: argparse.Namespace, console: Console) -> int:
    status = PASSED
    for path in args.scenarios:
        try:
            s = load_scenario(path)
            s.kind.check(s)
        except ParameterError as exc:
            terminal.console(stderr=True).print(
                f"[red]error:[/] {escape(str(exc))}", highlight=False, soft_wrap=True
            )
            status = BAD_INPUT
            continue
        events = f", {len(s.timeline)} events" if s.timeline else ""
        console.print(
            "[green]ok[/] "
            + escape(f"{path}: {s.name}, {s.duration_s:g} s on {s.target}{events}{_start(s)}"),
            highlight=False,
        )
    return status


def _report(args: argparse.Namespace, console: Console) -> int:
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


def _compare(args: argparse.Namespace, console: Console) -> int:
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


def _simulate(args: argparse.Namespace, console: Console) -> int:
    scenario = _overrides(args, load_scenario(args.scenario))
    console.print(f"[bold]{escape(scenario.name)}[/]: {escape(scenario.description)}",
                  highlight=False)  # fmt: skip
    console.print(
        f"vessel {scenario.vessel}, {scenario.duration_s:g} s at dt {scenario.dt_s:g} s,"
        " fast time, thrusters idle (free drift)"
    )
    console.print(drift_table(run_drift(scenario)))
    return PASSED


def _probe(args: argparse.Namespace, console: Console) -> int:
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


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``hil-bench``."""
    parser = argparse.ArgumentParser(prog="hil-bench", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    target_help = (
        "run against this instead of the scenario's target: embedded, sil, softplc, "
        "modbus://HOST:PORT or opc.tcp://HOST:PORT/PATH (default: the scenario's target)"
    )
    speed_help = (
        "real-time factor: of the wall clock for a PLC (a soft-PLC must be started "
        "with the same --speed), or a pace for in-process targets (default: the "
        "scenario's link.speed for a PLC; in process, as fast as it can)"
    )
    duration_help = "override the duration (s) (default: the scenario's duration_s)"
    duration = within(0.0, MAX_DURATION_S, low_open=True)
    speed = within(*SPEED_RANGE)

    def command(name: str, what: str) -> argparse.ArgumentParser:
        return sub.add_parser(name, help=what, description=what)

    def runs(name: str, what: str, out: str) -> argparse.ArgumentParser:
        """A command that runs scenarios: the options ``run`` and ``suite`` share."""
        p = command(name, what)
        p.add_argument("--target", help=target_help)
        p.add_argument("--out", type=Path, help=out)
        p.add_argument("--speed", type=float, action=speed, help=speed_help)
        p.add_argument("--duration-s", type=float, action=duration, help=duration_help)
        p.add_argument("--tags", type=Path, help="the PLC's tag file, as link.tags (default: "
                       "the scenario's link.tags, else plc/tags.yaml)")  # fmt: skip
        p.add_argument("--word-order", choices=("big", "little"), help="Modbus: the order of "
                       "a REAL's two registers, as link.word_order (default: the scenario's, "
                       "else big)")  # fmt: skip
        p.add_argument("--junit", type=Path, help="write the verdicts as JUnit XML for CI "
                       "(default: not written)")  # fmt: skip
        return p

    run = runs("run", "run one scenario, record, grade and report it",
               "run folder (default: runs/<scenario>-<UTC time>)")  # fmt: skip
    run.add_argument("scenario", help="scenario YAML file")
    run.set_defaults(func=_run)
    suite = runs("suite", "run many scenarios, in parallel on dask (one at a time per network PLC)",
                 "folder of the run folders (default: runs/suite)")  # fmt: skip
    suite.add_argument("--workers", type=int, action=within(*WORKERS_RANGE),
                       help="worker processes of the embedded dask LocalCluster (default: "
                       "one per core)")  # fmt: skip
    suite.add_argument("--scheduler", help="tcp://HOST:PORT of a running dask scheduler, or "
                       "'serial' to run in this process, one at a time (default: an embedded "
                       "LocalCluster); a network PLC is held by one run at a time")  # fmt: skip
    suite.add_argument(
        "scenarios", help="folder of scenario files (subfolders too), or a glob ('dp2/*.yaml')"
    )
    suite.set_defaults(func=_suite)

    validate = command("validate", "check scenario files without running them")
    validate.add_argument("scenarios", nargs="+", help="scenario YAML files")
    validate.set_defaults(func=_validate)

    report = command("report", "grade a run folder again and draw its report")
    report.add_argument("run_dir", type=Path, help="a run folder (also of a killed run)")
    report.set_defaults(func=_report)

    compare = command("compare", "overlay runs on the paper's figures")
    compare.add_argument("runs", nargs="+", type=Path, help="run folders; the first is the base")
    compare.add_argument("--out", type=Path, help="HTML file (default: RUN_A/compare.html)")
    compare.set_defaults(func=_compare)

    probe = command("probe", "read every tag of a PLC twice, 1 s apart, and warn about what "
                    "looks wrong: heartbeat count, REALs, ranges (reads only)")  # fmt: skip
    probe.add_argument("url", help="modbus://HOST:PORT or opc.tcp://HOST:PORT/PATH")
    probe.add_argument("--tags", type=Path, default=TAGS_FILE, help="tag file")
    probe.add_argument("--word-order", choices=("big", "little"), default="big",
                       help="Modbus: the order of a REAL's two registers (big: high word "
                            "first), as the PLC was configured")  # fmt: skip
    probe.add_argument("--cycle-ms", type=float, default=50.0,
                       action=within(0.0, 60000.0, low_open=True),
                       help="the PLC's task cycle (ms), which predicts its heartbeat's "
                            "count")  # fmt: skip
    probe.add_argument("--speed", type=float, default=1.0, action=speed,
                       help="the PLC's wall-clock factor (a soft-PLC's --speed; 1 for a "
                            "real PLC), which predicts its heartbeat's count")  # fmt: skip
    probe.set_defaults(func=_probe)

    sim = command("simulate", "run the vessel alone in a scenario, in fast time")
    sim.add_argument("scenario", help="scenario YAML file")
    sim.add_argument("--duration-s", type=float, action=duration, help=duration_help)
    sim.set_defaults(func=_simulate)

    capability = command(
        "capability",
        "DP capability plots, DNV-ST-0111 style: the highest weather held from every "
        "direction, intact and after the worst failure",
    )
    capability_cli.add_arguments(capability)
    capability.set_defaults(func=capability_cli.run)

    plc = command("plc", "run the soft-PLC: the ST regulator on Modbus TCP and OPC UA")
    softplc_cli.add_arguments(plc)
    plc.set_defaults(func=lambda args, console: softplc_cli.run(args))
    return terminal.show_defaults(parser)


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status (see the module's description)."""
    softplc_cli.quiet_protocol_libraries()
    args = build_parser().parse_args(argv)
    console = terminal.console()
    errors = terminal.console(stderr=True)
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        return args.func(args, console)
    except ParameterError as exc:
        errors.print(f"[red]error:[/] {escape(str(exc))}", highlight=False, soft_wrap=True)
        return BAD_INPUT
    except BrokenRunError as exc:
        errors.print(f"[red]run broken:[/] {escape(str(exc))}", highlight=False, soft_wrap=True)
        return BROKEN
    except ConnectionError as exc:  # probe: no PLC there, or one that refuses the tag file
        errors.print(f"[red]broken:[/] {escape(str(exc))}", highlight=False, soft_wrap=True)
        return BROKEN
    except OSError as exc:  # a file the command could not read or write
        errors.print(f"[red]error:[/] {escape(str(exc))}", highlight=False, soft_wrap=True)
        return BAD_INPUT
    except KeyboardInterrupt:
        errors.print("[yellow]interrupted[/]")
        return INTERRUPTED
    finally:
        signal.signal(signal.SIGTERM, previous)


def _interrupt(signum, frame) -> None:
    """SIGTERM stops a run the way Ctrl-C does."""
    raise KeyboardInterrupt


if __name__ == "__main__":
    sys.exit(main())
