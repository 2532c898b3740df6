"""The timing panel: how late the bench's steps were, how far behind its schedule it fell
over the run, the link's round trip and the PLC's task cycle."""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from hil_bench.report.axes import column, finish_time_axes, new_figure, note, plot_column
from hil_bench.report.cycle import plot_cycle
from hil_bench.report.style import Styled
from hil_bench.runlog import RunData

NO_ROUND_TRIP = "in process: no round trip"


def _has_rtt(run: RunData) -> bool:
    rtt = column(run, "timing.rtt_ms")
    return rtt is not None and bool(np.isfinite(rtt).any())


def rtt_notes(runs: Styled) -> list[str]:
    """A line for each run without a single exchange round trip (its link is in process)."""
    return [f"{style.label}: {NO_ROUND_TRIP}" if style.label else NO_ROUND_TRIP
            for run, style in runs if not _has_rtt(run)]  # fmt: skip


def lag_bound_ms(run: RunData) -> float | None:
    """The ``realtime_held`` bound on the schedule lag of a wall-clock run (ms of wall
    clock), from its ``run.json``; None in fast time or with the criterion off."""
    held = run.meta.get("criteria", {}).get("realtime_held")
    if run.meta.get("mode") != "HIL" or not isinstance(held, dict):
        return None
    return held["lag_max_ms"] / float(run.meta["link_speed"])


def timing_panel(runs: Styled) -> Figure:
    """Step lateness histogram (ms); schedule lag (ms), exchange round trip (ms) and PLC
    cycle (ms) over time."""
    fig = new_figure(4)
    hist_ax, lag_ax, rtt_ax, cycle_ax = fig.subplots(4, 1)
    rtt_ax.sharex(lag_ax)
    cycle_ax.sharex(lag_ax)
    _lateness_histogram(hist_ax, runs)
    for run, style in runs:
        # deadlines are absolute: a step's lateness is how far the bench is behind schedule
        plot_column(lag_ax, run, style, "timing.lateness_ms", "behind schedule")
        bound = lag_bound_ms(run)
        if bound is not None:
            lag_ax.axhline(bound, color=style.color, linestyle=":", linewidth=1.0,
                           label=style.text("realtime_held bound"))  # fmt: skip
        plot_column(rtt_ax, run, style, "timing.rtt_ms", "round trip")
        plot_cycle(cycle_ax, run, style)
    if rtt_notes(runs):
        note(rtt_ax, "\n".join(rtt_notes(runs)))
    if not cycle_ax.lines:
        note(cycle_ax, "no PLC cycle statistics logged")
    if not any(lag_bound_ms(run) is not None for run, _ in runs):
        note(lag_ax, "fast time: no schedule to keep")
    finish_time_axes(
        [lag_ax, rtt_ax, cycle_ax],
        runs,
        ["behind schedule (ms)", "exchange RTT (ms)", "PLC cycle (ms)"],
    )
    return fig


def _lateness_histogram(ax: Axes, runs: Styled) -> None:
    """Histogram of ``timing.lateness_ms`` (ms), every run on the same bins."""
    samples = []
    for run, style in runs:
        lateness = column(run, "timing.lateness_ms")
        if lateness is not None and np.isfinite(lateness).any():
            samples.append((lateness[np.isfinite(lateness)], style))
    if not samples:
        note(ax, "no step lateness logged")
    else:
        edges = np.histogram_bin_edges(np.concatenate([s for s, _ in samples]), bins=60)
        for values, style in samples:
            counts, _ = np.histogram(values, bins=edges)
            ax.plot(
                edges,
                np.append(counts, counts[-1]),
                drawstyle="steps-post",
                color=style.color,
                linestyle=style.linestyle,
                label=style.text(),
            )
        ax.set_yscale("log")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_xlabel("worst step lateness per log interval (ms)")
    ax.set_ylabel("log intervals")
    ax.grid(True, alpha=0.3)
