"""The PLC's task cycle in a report: its statistics over the run, and the mean scan time of
each log interval drawn against time (:mod:`hil_bench.plc_cycle`)."""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes

from hil_bench.plc_cycle import RunCycle, interval_mean_ms, status_columns, status_tags
from hil_bench.report.axes import column, plot_column, plot_series
from hil_bench.report.style import Style, Styled
from hil_bench.runlog import RunData


def _columns(run: RunData) -> dict[str, str]:
    """Status name to the log column of ``run`` that holds it, by its recorded roles."""
    return status_columns(status_tags(run.meta), run.columns)


def run_cycle(run: RunData) -> dict[str, float | int | None]:
    """The PLC's scans, overruns and cycle times over ``run`` (as
    :meth:`hil_bench.plc_cycle.RunCycle.result`), from its logged status columns."""
    logged = _columns(run)
    names = list(logged.values())
    stats = RunCycle({name: k for k, name in enumerate(names)}, status_tags(run.meta))
    if names:
        stats.feed(np.column_stack([run.columns[name] for name in names]))
    return stats.result()


def cycle_notes(runs: Styled) -> list[str]:
    """A line for each run whose log has the PLC's status: its task over the run."""
    notes = []
    for run, style in runs:
        c = run_cycle(run)
        if c["plc_scans"] is None:
            continue
        parts = [f"{c['plc_scans']} scans"]
        if c["plc_cycle_mean_ms"] is not None:
            parts.append(f"scan time mean {c['plc_cycle_mean_ms']:.3f} ms")
        extremes = [f"{what} {c[key]:.3f} ms" for what, key in
                    (("min", "plc_cycle_min_ms"), ("max", "plc_cycle_max_ms"))
                    if c[key] is not None]  # fmt: skip
        if extremes:
            parts.append(f"{', '.join(extremes)} (the PLC's running extremes, read in the run)")
        if c["plc_overruns"] is not None:
            parts.append(f"{c['plc_overruns']} overrun{'' if c['plc_overruns'] == 1 else 's'}")
        who = f"{style.label}: " if style.label else ""
        notes.append(f"{who}PLC task over the run: {'; '.join(parts)}.")
    return notes


def plot_cycle(ax: Axes, run: RunData, style: Style) -> None:
    """The mean scan time of each log interval (ms, from the scan counter and the PLC's mean
    since it started), and the PLC's running maximum (dashed)."""
    logged, t = _columns(run), column(run, "t_s")
    if t is not None and "scans" in logged and "cycle_mean_ms" in logged:
        mean = interval_mean_ms(run.columns[logged["scans"]], run.columns[logged["cycle_mean_ms"]])
        plot_series(ax, t, mean, style, "scan time, interval mean")
    if "cycle_max_ms" in logged:
        plot_column(ax, run, style, logged["cycle_max_ms"], "running max", setpoint=True)
