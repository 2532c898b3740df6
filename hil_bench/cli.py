"""The ``hil-bench`` command line."""

from __future__ import annotations

import argparse
import dataclasses
import math
import signal
import sys
from pathlib import Path

from rich.console import Console
from rich.table import Table

from hil_bench.closed_loop import HEADING_LIMIT_DEG, LoopSummary, run_closed_loop
from hil_bench.links.modbus import ModbusLinkError
from hil_bench.links.opcua import OpcUaLinkError
from hil_bench.probe import probe_modbus, probe_opcua
from hil_bench.scenario import TARGETS, URL_SCHEMES, load_scenario
from hil_bench.simulate import DriftSummary, run_drift
from plc.softplc import cli as softplc_cli
from plc.tags import TAGS_FILE, load_tags
from vessel_model.yamlfile import ParameterError


def _simulate(args: argparse.Namespace, console: Console) -> int:
    scenario = load_scenario(args.scenario)
    if args.duration_s is not None:
        if args.duration_s < scenario.dt_s:
            raise ParameterError(f"--duration-s must be at least one step ({scenario.dt_s:g} s)")
        scenario = dataclasses.replace(scenario, duration_s=args.duration_s)
    console.print(f"[bold]{scenario.name}[/]: {scenario.description}")
    console.print(
        f"vessel {scenario.vessel}, {scenario.duration_s:g} s at dt {scenario.dt_s:g} s, "
        "fast time, thrusters idle (free drift)"
    )
    _print_summary(run_drift(scenario), console)
    return 0


def _run(args: argparse.Namespace, console: Console) -> int:
    scenario = load_scenario(args.scenario)
    if args.target is not None:
        if args.target not in TARGETS and not args.target.startswith(URL_SCHEMES):
            raise ParameterError(
                f"--target: expected sil, softplc or a PLC URL, got {args.target!r}"
            )
        scenario = dataclasses.replace(scenario, target=args.target)
    if args.duration_s is not None:
        if args.duration_s < scenario.dt_s:
            raise ParameterError(f"--duration-s must be at least one step ({scenario.dt_s:g} s)")
        scenario = dataclasses.replace(scenario, duration_s=args.duration_s)
    regulator = {
        "sil": "Python reference regulator (SIL)",
        "softplc": f"ST program on the soft-PLC, {scenario.plc.cycle_ms} ms task (SIL-ST)",
    }.get(scenario.target, f"the PLC at {scenario.target} (HIL, wall clock "
          f"x{scenario.link['speed']:g})")  # fmt: skip
    console.print(f"[bold]{scenario.name}[/]: {scenario.description}")
    console.print(f"vessel {scenario.vessel}, {scenario.duration_s:g} s; {regulator}")
    summary = run_closed_loop(scenario)
    _print_loop(summary, console)
    return 0 if summary.passed else 1


def _probe(args: argparse.Namespace, console: Console) -> int:
    tags = load_tags(args.tags)
    if args.url.startswith("modbus://"):
        values, rtt = probe_modbus(args.url, tags, word_order=args.word_order)
    elif args.url.startswith("opc.tcp://"):
        values, rtt = probe_opcua(args.url, tags)
    else:
        raise ParameterError(f"probe: expected modbus://HOST:PORT or opc.tcp://..., got {args.url}")
    table = Table(title=f"{args.url}: {len(values)} tags read in {rtt * 1e3:.2f} ms")
    for column in ("tag", "type", "dir", "value", "unit"):
        table.add_column(column, justify="right" if column == "value" else "left")
    for t in tags:
        v = values[t.tag]
        shown = f"{v:.4g}" if t.iec_type == "REAL" else f"{int(v)}"
        table.add_row(t.tag, t.iec_type, t.direction, shown, t.unit)
    console.print(table)
    return 0


def _print_loop(s: LoopSummary, console: Console) -> None:
    table = Table(title=f"Station keeping after {s.settle_s:g} s of settling")
    table.add_column("criterion")
    table.add_column("limit", justify="right")
    table.add_column("measured", justify="right")
    table.add_column("verdict")

    def verdict(ok: bool) -> str:
        return "[green]pass[/]" if ok else "[red]FAIL[/]"

    table.add_row("position error, max", f"{s.position_limit_m:.1f} m", f"{s.position_max_m:.2f} m",
                  verdict(s.position_max_m <= s.position_limit_m))  # fmt: skip
    table.add_row("heading error, max", f"{HEADING_LIMIT_DEG:g}°", f"{s.heading_max_deg:.2f}°",
                  verdict(s.heading_max_deg <= HEADING_LIMIT_DEG))  # fmt: skip
    table.add_row("position error, mean / p95", "", f"{s.position_mean_m:.2f} / "
                  f"{s.position_p95_m:.2f} m", "")  # fmt: skip
    shares = ", ".join(f"{c}: {100 * f:.0f} %" for c, f in sorted(s.configs.items()))
    table.add_row("allocation configurations", "", shares, "")
    table.add_row("thrusters saturated", "", f"{100 * s.saturated_fraction:.1f} % of scans", "")
    table.add_row("electrical load, max", "", f"{s.power_max_kw:.0f} kW", "")
    table.add_row("real-time factor", "", f"{s.simulated_s / s.wall_s:.0f}×", "")
    console.print(table)
    console.print("verdict: " + ("[green]PASS[/]" if s.passed else "[red]FAIL[/]"))


def _print_summary(s: DriftSummary, console: Console) -> None:
    x, y, n = s.mean_loads_n
    table = Table(title="Free drift in the scenario's environment")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    rows = [
        ("mean environment load X / Y", f"{x / 1e3:.1f} kN / {y / 1e3:.1f} kN"),
        ("mean environment load N", f"{n / 1e3:.0f} kN·m"),
        ("sway capacity (tunnels + one azimuth)", f"{s.sway_capacity_n / 1e3:.0f} kN"),
        ("sway load / capacity", f"{100 * abs(y) / s.sway_capacity_n:.0f} %"),
        ("offset after the run", f"{s.offset_m:.1f} m"),
        ("drift speed at the end", f"{s.drift_speed_m_s:.2f} m/s"),
        ("heading change", f"{s.heading_change_deg:.1f}°"),
        (
            "wave motion significant amplitude (2σ) surge / sway / yaw",
            f"{s.wave_motion_sig_amp[0]:.2f} m / {s.wave_motion_sig_amp[1]:.2f} m / "
            f"{math.degrees(s.wave_motion_sig_amp[2]):.2f}°",
        ),
        (
            "wave drift Y mean ± std",
            f"{s.drift_force_y_mean_n / 1e3:.0f} ± {s.drift_force_y_std_n / 1e3:.0f} kN",
        ),
        ("relative wind mean", f"{s.relative_wind_mean_m_s:.1f} m/s"),
        ("electrical load at the end", f"{s.electrical_load_w / 1e3:.0f} kW"),
        ("steps", f"{s.steps}"),
        ("real-time factor", f"{s.rtf:.0f}×"),
    ]
    for row in rows:
        table.add_row(*row)
    console.print(table)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``hil-bench``."""
    parser = argparse.ArgumentParser(prog="hil-bench", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    sim = sub.add_parser("simulate", help="run the vessel alone in a scenario, in fast time")
    sim.add_argument("scenario", help="scenario YAML file")
    sim.add_argument("--duration-s", type=float, help="override the scenario's duration (s)")
    sim.set_defaults(func=_simulate)
    loop = sub.add_parser("run", help="run a scenario in closed loop in fast time (SIL or SIL-ST)")
    loop.add_argument("scenario", help="scenario YAML file")
    loop.add_argument("--target", help="override the scenario's target: sil, softplc, "
                      "modbus://HOST:PORT or opc.tcp://HOST:PORT/PATH")  # fmt: skip
    loop.add_argument("--duration-s", type=float, help="override the scenario's duration (s)")
    loop.set_defaults(func=_run)
    probe = sub.add_parser("probe", help="read every tag of a PLC once (reads only)")
    probe.add_argument("url", help="modbus://HOST:PORT or opc.tcp://HOST:PORT/PATH")
    probe.add_argument("--tags", type=Path, default=TAGS_FILE, help="tag file")
    probe.add_argument("--word-order", choices=("big", "little"), default="big")
    probe.set_defaults(func=_probe)
    plc = sub.add_parser("plc", help="run the soft-PLC: the ST regulator on Modbus TCP and OPC UA")
    softplc_cli.add_arguments(plc)
    plc.set_defaults(func=lambda args, console: softplc_cli.run(args))
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status: 0 pass, 1 criteria failed, 2 bad input."""
    softplc_cli.quiet_protocol_libraries()
    args = build_parser().parse_args(argv)
    console = Console()
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        return args.func(args, console)
    except ParameterError as exc:
        Console(stderr=True).print(f"[red]error:[/] {exc}", highlight=False)
        return 2
    except (ConnectionError, OSError, ModbusLinkError, OpcUaLinkError) as exc:
        # no PLC at the address, or its map disagrees with the tag file
        Console(stderr=True).print(f"[red]error:[/] {exc}", highlight=False)
        return 2
    except KeyboardInterrupt:
        # the links were closed on the way out (run_closed_loop's finally)
        Console(stderr=True).print("[yellow]interrupted:[/] run stopped, links closed")
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)


def _interrupt(signum, frame) -> None:
    """SIGTERM stops a run the way Ctrl-C does."""
    raise KeyboardInterrupt


if __name__ == "__main__":
    sys.exit(main())
