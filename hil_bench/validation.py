"""``hil-bench validate``: scenario files read and checked as a run would, without running
them (imported by :mod:`hil_bench.cli` only then). It loads neither the simulator's kernels
nor the soft-PLC's compiled backend: a check answers in a fraction of a second."""

from __future__ import annotations

import argparse

from rich.console import Console
from rich.markup import escape

from dpkit import terminal
from dpkit.yamlfile import ParameterError
from hil_bench.cli import BAD_INPUT, PASSED
from hil_bench.readiness import FRESH_S
from hil_bench.scenario import Scenario, load_scenario


def validate(args: argparse.Namespace, console: Console) -> int:
    """Load and check each of ``args.scenarios``; every error is printed with its file and
    line, and the status is :data:`~hil_bench.cli.BAD_INPUT` if there was one."""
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
            + escape(f"{path}: {s.name}, {s.duration_s:g} s on {s.target}{events}{start(s)}"),
            highlight=False,
        )
    return status


def start(scenario: Scenario) -> str:
    """How the run starts: after the wait for a PLC to be ready, and settled or at rest."""
    wait = ""
    if scenario.kind.wall_clock:
        wait = (f"; first waits for the PLC: standby with its references and gyros admitted "
                f"for {FRESH_S:g} s of its time, then auto")  # fmt: skip
    p = scenario.preroll
    return wait + ("" if p is None else f"; starts settled, after a {p.duration_s:g} s pre-roll")
