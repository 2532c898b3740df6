"""``python -m plc.softplc`` (also ``hil-bench plc``): the soft-PLC as a network PLC."""

from __future__ import annotations

import argparse
import asyncio
import dataclasses
import ipaddress
import logging
import sys
from pathlib import Path
from typing import TYPE_CHECKING
from urllib.parse import urlparse

from rich.console import Console
from rich.markup import escape

from dpkit import terminal
from dpkit.certs import config_dir
from dpkit.options import SPEED_RANGE, within
from dpkit.yamlfile import ParameterError, Section, load_yaml
from plc import ST_DIR
from plc.softplc.dialects import BACKENDS, DEFAULT_DIALECT, DIALECTS
from plc.softplc.errors import StError
from plc.tags import TAGS_FILE

if TYPE_CHECKING:  # the engine is imported by the commands that run it, not by --help
    from plc.softplc.process import SoftPlc, SoftPlcConfig

ONE_LINE = {"highlight": False, "soft_wrap": True}
"""An error is one line, however narrow the terminal or file (the bench reads the last)."""

PKI_DIR = config_dir("softplc-pki")
"""The OPC UA server's default PKI folder: ``own/`` (its certificate and key), ``trusted/``
(client certificates it accepts) and ``rejected/`` (those it refused, to move across)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The soft-PLC's options (shared with ``hil-bench plc``)."""
    parser.add_argument("--config", type=Path,
                        help="YAML file with any of these options (default: none)")  # fmt: skip
    parser.add_argument("--st", type=Path, default=ST_DIR, help="ST folder or file")
    parser.add_argument("--tags", type=Path, default=TAGS_FILE, help="tag file")
    parser.add_argument("--program", default="DP_MAIN", help="the PROGRAM the task runs")
    parser.add_argument("--modbus", default="127.0.0.1:5020",
                        help="HOST:PORT for Modbus TCP, or 'off'")  # fmt: skip
    parser.add_argument("--word-order", choices=("big", "little"), default="big",
                        help="REAL word order on Modbus (big: high word first)")  # fmt: skip
    parser.add_argument("--opcua", default="opc.tcp://127.0.0.1:4840/dp",
                        help="OPC UA endpoint URL, or 'off'")  # fmt: skip
    parser.add_argument("--secure", action="store_true",
                        help="OPC UA: offer only encrypted endpoints")  # fmt: skip
    parser.add_argument("--pki", type=Path, default=PKI_DIR,
                        help="OPC UA: PKI folder: own/ holds the server's certificate, "
                             "rejected/ the client certificates it refused")  # fmt: skip
    parser.add_argument("--trust", type=Path,
                        help="OPC UA: folder of trusted client certificates "
                             "(default: PKI/trusted)")  # fmt: skip
    parser.add_argument("--users", type=Path, help="OPC UA: YAML file of user: password "
                        "(default: none, anonymous sessions)")  # fmt: skip
    parser.add_argument("--speed", type=float, default=1.0, action=within(*SPEED_RANGE),
                        help="PLC time runs this much faster than the wall clock")  # fmt: skip
    parser.add_argument("--cycle-ms", type=int, default=None, action=within(1, 60000),
                        help="task interval (ms) (default: the config's, else 50)")  # fmt: skip
    parser.add_argument("--report-s", type=float, default=5.0,
                        action=within(0.0, 3600.0, low_open=True),
                        help="status line interval (s)")  # fmt: skip
    parser.add_argument("--dialect", choices=DIALECTS, default=None,
                        help="how untyped real literals are typed (default: the config's, "
                        f"else {DEFAULT_DIALECT})")  # fmt: skip
    parser.add_argument("--backend", choices=BACKENDS, default=None,
                        help="what runs the scans: compiled (numba) or python, the semantic "
                        "reference (default: the config's, else compiled)")  # fmt: skip
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    check = commands.add_parser(
        "check", help="list the constructs IEC compilers read differently (file:line warnings)"
    )
    check.add_argument("dir", nargs="?", type=Path, default=ST_DIR,
                       help="ST folder, .st file or PLCopen XML file")  # fmt: skip
    check.add_argument("--dialect", choices=DIALECTS, default=argparse.SUPPRESS,
                       help="the compiler to check for: iec also names what a strict IEC "
                       "compiler (MATIEC) refuses and CODESYS accepts (default: plc's "
                       f"--dialect, else {DEFAULT_DIALECT})")  # fmt: skip
    export = commands.add_parser(
        "export", help="write the ST as a PLCopen XML project (Automation Builder, CODESYS)"
    )
    export.add_argument("--plcopen", type=Path, required=True, metavar="FILE.xml",
                        help="the PLCopen XML file to write")  # fmt: skip
    export.add_argument("--st", type=Path, default=ST_DIR, help="ST folder or file")
    imports = commands.add_parser(
        "import", help="write a PLCopen XML project back as ST files, one per POU"
    )
    imports.add_argument("xml", type=Path, metavar="FILE.xml", help="the PLCopen XML file")
    imports.add_argument("--st", type=Path, required=True, metavar="DIR",
                         help="the folder to write the .st files into")  # fmt: skip


def _host_port(text: str) -> tuple[str, int]:
    host, sep, port = text.rpartition(":")
    if not sep or not port.isdigit() or not host:
        raise ParameterError(f"--modbus: expected HOST:PORT, got {text!r}")
    return host, int(port)


def _is_loopback(host: str) -> bool:
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return host == "localhost"


def config_from_args(args: argparse.Namespace, console: Console) -> SoftPlcConfig:
    """Command line (and ``--config`` file) into a :class:`SoftPlcConfig`."""
    from plc.softplc.process import SoftPlcConfig
    from plc.softplc.task import TaskConfig, read_task_config

    task_config = TaskConfig()
    if args.config is not None:
        root = Section(load_yaml(args.config), str(args.config))
        task_config = read_task_config(root)
        for key in ("modbus", "opcua", "word_order"):
            if root.has(key):
                setattr(args, key, root.raw(key))
        if root.has("speed"):  # the bound of --speed holds in the file too
            args.speed = root.number("speed", min_value=SPEED_RANGE[0], max_value=SPEED_RANGE[1])
        root.done()
    if args.cycle_ms is not None:
        try:
            task_config = dataclasses.replace(task_config, cycle_ms=args.cycle_ms)
        except ValueError as exc:
            raise ParameterError(f"--cycle-ms: {exc}") from None
    if args.dialect is not None:
        task_config = dataclasses.replace(task_config, dialect=args.dialect)
    if args.backend is not None:
        task_config = dataclasses.replace(task_config, backend=args.backend)
    modbus = None if str(args.modbus).lower() == "off" else _host_port(str(args.modbus))
    if modbus is not None and not _is_loopback(modbus[0]):
        console.print(f"[yellow]warning:[/] Modbus TCP on {modbus[0]} has no authentication; "
                      "anyone on that network can write the PLC's inputs")  # fmt: skip
    opcua = None if str(args.opcua).lower() == "off" else str(args.opcua)
    if opcua is not None and urlparse(opcua).scheme != "opc.tcp":
        raise ParameterError(f"--opcua: expected opc.tcp://HOST:PORT/PATH, got {opcua!r}")
    options: dict = {"secure": args.secure, "pki_dir": args.pki}
    if args.trust is not None:
        options["trust_dir"] = args.trust
    if args.users is not None:
        users = load_yaml(args.users)
        if not isinstance(users, dict) or not all(isinstance(v, str) for v in users.values()):
            raise ParameterError(f"{args.users}: expected a mapping of user: password")
        options["users"] = dict(users)
    return SoftPlcConfig(
        st_path=args.st, tags_path=args.tags, program=args.program, task=task_config,
        speed=float(args.speed), modbus=modbus, word_order=args.word_order, opcua=opcua,
        opcua_options=options, report_s=args.report_s,
    )  # fmt: skip


def report(plc: SoftPlc, console: Console) -> None:
    """One status line: scans, cycle times, overruns, watchdog; and a line for each server
    that failed requests inside itself."""
    st = plc.task.stats
    state = "[red]STOPPED (E2)[/]" if st.stopped else "[green]running[/]"
    console.print(
        f"{state} scans {st.scans}  exec min/avg/max "
        f"{(st.exec_min_ms if st.scans else 0):.3f}/{st.exec_avg_ms:.3f}/{st.exec_max_ms:.3f} ms"
        f"  overruns {st.overruns}"
    )
    if st.fault:
        console.print(f"[red]{escape(st.fault)}[/]")
    for server in plc.servers:
        if getattr(server, "failures", 0):
            console.print(
                f"[red]{type(server).__name__}: {server.failures} requests failed inside the "
                f"server, the latest: {escape(server.last_failure)}[/]"
            )


def banner(config: SoftPlcConfig, backend: str, engine: str) -> str:
    """What the soft-PLC serves, in one line: program, task, the ST backend running it
    (and in what: ``C`` or ``numba`` for the compiled one),
    speed, tag file, ports with the Modbus word order, and the OPC UA PKI folder (what a
    bench must agree with)."""
    served = []
    if config.modbus is not None:
        host, port = config.modbus
        served.append(f"Modbus TCP {host}:{port} (word order {config.word_order})")
    if config.opcua is not None:
        options = config.opcua_options
        security = "SignAndEncrypt only" if options.get("secure") else "security None or signed"
        served.append(f"OPC UA {config.opcua} ({security}; PKI {options.get('pki_dir', PKI_DIR)})")
    return (
        f"soft-PLC: {config.program} every {config.task.cycle_ms} ms ({backend} ST backend"
        f"{'' if engine == backend else f' in {engine}'}) "
        f"at speed {config.speed:g}x, "
        f"tags {config.tags_path}; serving {', '.join(served) or 'nothing'}"
    )


class _WarningLines(logging.Handler):
    """The soft-PLC's warnings (a refused OPC UA session or certificate), one line each."""

    def __init__(self, console: Console) -> None:
        super().__init__(logging.WARNING)
        self.console = console

    def emit(self, record: logging.LogRecord) -> None:
        self.console.print(f"[yellow]warning:[/] {escape(record.getMessage())}", **ONE_LINE)


def _log_warnings(err: Console) -> None:
    """Show the soft-PLC's logged warnings on ``err`` (once per process)."""
    logger = logging.getLogger("plc.softplc")
    if not any(isinstance(h, _WarningLines) for h in logger.handlers):
        logger.addHandler(_WarningLines(err))


def run_check(args: argparse.Namespace) -> int:
    """``check [--dialect D] [DIR]``: print each warning; 0 if there is none, 1 if there are,
    2 on bad input."""
    try:
        from plc.softplc.dialect_check import check_project

        found = check_project(args.dir, args.dialect or DEFAULT_DIALECT)
    except StError as exc:
        Console(stderr=True).print(f"[red]error:[/] {escape(str(exc))}", **ONE_LINE)
        return 2
    for finding in found:
        print(finding)
    print(f"{args.dir}: {len(found)} warning(s)")
    return 1 if found else 0


def run_export(args: argparse.Namespace) -> int:
    """``export --plcopen FILE.xml [--st DIR]``: 0 when written, 2 on bad input."""
    try:
        from plc.softplc.plcopen_files import export_file

        count = export_file(args.st, args.plcopen, args.program)
    except StError as exc:
        Console(stderr=True).print(f"[red]error:[/] {escape(str(exc))}", **ONE_LINE)
        return 2
    print(f"wrote {args.plcopen}: {count} POUs of {args.st}, task {args.program}")
    return 0


def run_import(args: argparse.Namespace) -> int:
    """``import FILE.xml --st DIR``: 0 when written, 2 on bad input."""
    try:
        from plc.softplc.plcopen_files import import_file

        done = import_file(args.xml, args.st)
    except StError as exc:
        Console(stderr=True).print(f"[red]error:[/] {escape(str(exc))}", **ONE_LINE)
        return 2
    print(f"wrote {len(done.written)} ST files from {args.xml} into {args.st}")
    for path in done.others:
        print(f"warning: {path} is not in {args.xml}: left as it was (delete it if it is gone)")
    return 0


def run(args: argparse.Namespace) -> int:
    """Start and serve (or run the COMMAND given); 0 on a clean stop, 2 on bad input."""
    command = getattr(args, "command", None)
    if command is not None:
        return {"check": run_check, "export": run_export, "import": run_import}[command](args)
    from plc.softplc.process import SoftPlc

    console = terminal.console()
    err = terminal.console(stderr=True)
    _log_warnings(err)
    try:
        config = config_from_args(args, console)
        plc = SoftPlc(config)
    except (ParameterError, StError) as exc:
        err.print(f"[red]error:[/] {escape(str(exc))}", **ONE_LINE)
        return 2
    console.print(escape(banner(config, plc.backend, plc.engine)), **ONE_LINE)
    try:
        asyncio.run(plc.run(report=lambda p: report(p, console)))
    except OSError as exc:
        err.print(f"[red]error:[/] cannot serve: {escape(str(exc))}", **ONE_LINE)
        return 2
    report(plc, console)
    return 0


def quiet_protocol_libraries() -> None:
    """pymodbus and asyncua log every timeout and dump raw frames; the links and servers
    already count and report those, so only the libraries' critical messages are shown."""
    logging.getLogger("pymodbus").setLevel(logging.CRITICAL)
    logging.getLogger("asyncua").setLevel(logging.CRITICAL)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``python -m plc.softplc``."""
    quiet_protocol_libraries()
    parser = argparse.ArgumentParser(prog="python -m plc.softplc", description=__doc__)
    add_arguments(parser)
    return run(terminal.show_defaults(parser).parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
