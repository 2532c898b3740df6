"""hil-bench: run DP test scenarios against a PLC or the soft-PLC, record, grade and report them.

Exit status: 0 the run passed (or failed as its scenario predicts), 1 it failed its
criteria, 2 a usage or configuration error, 3 the run broke or the PLC cannot be reached
(run, suite and probe alike), 130 interrupted.
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
from pathlib import Path

from rich.markup import escape

from dpkit import terminal
from dpkit.options import SPEED_RANGE, WORKERS_RANGE, within
from dpkit.yamlfile import ParameterError
from hil_bench.capability import options as capability_options
from hil_bench.fmu import options as fmu_options
from hil_bench.limits import MAX_DURATION_S
from plc.tags import TAGS_FILE

PASSED, FAILED, BAD_INPUT, BROKEN, INTERRUPTED = 0, 1, 2, 3, 130
COMMAND_MODULES = {"validate": "hil_bench.validation"}
"""The module of a command that is not in :mod:`hil_bench.commands` (which loads the runner
and the simulator)."""


def build_parser(plc_options: bool = True) -> argparse.ArgumentParser:
    """The argument parser of ``hil-bench``; without ``plc_options``, ``hil-bench plc``
    takes none of its options (they load the soft-PLC's command line, its certificates and
    asyncio: only ``plc`` needs them)."""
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
    run.set_defaults(func="run")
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
    suite.set_defaults(func="suite")

    validate = command("validate", "check scenario files without running them")
    validate.add_argument("scenarios", nargs="+", help="scenario YAML files")
    validate.set_defaults(func="validate")

    report = command("report", "grade a run folder again and draw its report")
    report.add_argument("run_dir", type=Path, help="a run folder (also of a killed run)")
    report.set_defaults(func="report")

    compare = command("compare", "overlay runs on the paper's figures")
    compare.add_argument("runs", nargs="+", type=Path, help="run folders; the first is the base")
    compare.add_argument("--out", type=Path, help="HTML file (default: RUN_A/compare.html)")
    compare.set_defaults(func="compare")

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
    probe.set_defaults(func="probe")

    sim = command("simulate", "run the vessel alone in a scenario, in fast time")
    sim.add_argument("scenario", help="scenario YAML file")
    sim.add_argument("--duration-s", type=float, action=duration, help=duration_help)
    sim.set_defaults(func="simulate")

    capability = command(
        "capability",
        "DP capability plots, DNV-ST-0111 style: the highest weather held from every "
        "direction, intact and after the worst failure",
    )
    capability_options.add_arguments(capability)
    capability.set_defaults(func="capability")

    regress = command("regress", "HIL regression of a software change: every scenario and the "
                      "capability with BASE and with NEW, and what changed")  # fmt: skip
    _regress_arguments(regress)
    regress.set_defaults(func="regress")

    fmu = command("fmu", "build FMI 2.0 co-simulation FMUs of the vessel and of the soft-PLC "
                  "running the ST, and an OSP system structure joining them")  # fmt: skip
    fmu_options.add_arguments(fmu)
    fmu.set_defaults(func="fmu")

    plc = command("plc", "run the soft-PLC: the ST regulator on Modbus TCP and OPC UA")
    if plc_options:
        from plc.softplc import cli as softplc_cli

        softplc_cli.add_arguments(plc)
    plc.set_defaults(func=_softplc)
    return terminal.show_defaults(parser)


def _softplc(args: argparse.Namespace, console: object) -> int:
    """``hil-bench plc``: the soft-PLC's own command line."""
    from plc.softplc import cli as softplc_cli

    softplc_cli.quiet_protocol_libraries()
    return softplc_cli.run(args)


def _regress_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``hil-bench regress`` (docs/regress.md)."""
    version = "git:REV of this repository, a checkout (.), an ST folder or a PLCopen .xml file"
    p.add_argument("base", metavar="BASE", help=f"the version before the change: {version}")
    p.add_argument("new", metavar="NEW", help=f"the version after it: {version}")
    p.add_argument("--scenarios", nargs="+", metavar="DIR", help="scenario folders, files or "
                   "globs (default: scenarios/dp2 and scenarios/paper_beam_sea.yaml)")  # fmt: skip
    p.add_argument("--capability", choices=("quasi-static", "time-domain", "none"),
                   default="quasi-static", help="the capability study of each version")  # fmt: skip
    p.add_argument("--headings-step", type=float, default=10.0,
                   action=within(0.0, 180.0, low_open=True),
                   help="capability: degrees between headings")  # fmt: skip
    p.add_argument("--seeds", type=int, default=1, action=within(1, 100),
                   help="seeds per scenario: its own, then more from SeedSequence(2026); "
                   "from 3 on, a metric differs only outside the seeds' ranges")  # fmt: skip
    p.add_argument("--target", default="softplc", help="softplc, embedded, modbus://HOST:PORT "
                   "or opc.tcp://HOST:PORT/PATH")  # fmt: skip
    p.add_argument("--out", type=Path, default=Path("runs/regress"),
                   help="folder of the versions, runs, capability studies and "
                   "pages")  # fmt: skip
    p.add_argument("--junit", type=Path, help="write one test case per scenario and check as "
                   "JUnit XML (default: not written)")  # fmt: skip
    p.add_argument("--workers", type=int, action=within(*WORKERS_RANGE),
                   help="worker processes of the embedded dask LocalCluster (default: one per "
                   "core)")  # fmt: skip
    p.add_argument("--scheduler", help="tcp://HOST:PORT of a running dask scheduler, or 'serial' "
                   "(default: an embedded LocalCluster)")  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status (see the module's description)."""
    argv = sys.argv[1:] if argv is None else argv
    args = build_parser(plc_options=argv[:1] == ["plc"]).parse_args(argv)
    from hil_bench.targets import BrokenRunError

    func = args.func
    if isinstance(func, str):  # a command's function, its module imported only now
        module = COMMAND_MODULES.get(func, "hil_bench.commands")
        func = getattr(importlib.import_module(module), func)
    console = terminal.console()
    errors = terminal.console(stderr=True)
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        return func(args, console)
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
