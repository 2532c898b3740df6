"""What every figure shares: a figure on the Agg canvas, columns looked up safely, run
lines, event marks on each time axis."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure

from hil_bench.report.style import Style, Styled
from hil_bench.runlog import RunData

EVENT_GID = "event"
"""``gid`` of the vertical line that marks an event on a time axis."""


def new_figure(rows: int, *, row_height_in: float = 2.3, width_in: float = 10.0) -> Figure:
    """An empty figure drawn by the Agg backend (no pyplot, no window), ``rows`` tall."""
    fig = Figure(figsize=(width_in, 0.5 + row_height_in * rows), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def time_axes(fig: Figure, rows: int) -> list[Axes]:
    """``rows`` axes stacked on one shared time axis."""
    return list(fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0])


def column(run: RunData, name: str) -> np.ndarray | None:
    """The column ``name`` of ``run``'s log, or None if it was not logged."""
    return run.columns.get(name)


def lighter(color: str) -> tuple[float, ...]:
    """``color`` as RGB, half way to white."""
    return tuple(c + (1.0 - c) * 0.5 for c in to_rgb(color))


def plot_column(
    ax: Axes, run: RunData, style: Style, name: str, what: str, *, light: bool = False
) -> None:
    """Draw column ``name`` of ``run`` against time, if it was logged and is not all empty.

    ``what`` ends the legend label (e.g. ``"set-point"``); ``light`` draws the line in a
    lighter shade of the run's colour, for a set-point under its feedback.
    """
    t, y = column(run, "t_s"), column(run, name)
    if t is None or y is None or not np.isfinite(y).any():
        return
    (line,) = ax.plot(
        t,
        y,
        color=lighter(style.color) if light else style.color,
        linestyle=style.linestyle,
        linewidth=1.0 if light else 1.3,
        label=f"{style.label} {what}",
    )
    line.set_in_layout(False)  # inside the axes anyway; spares the layout a pass over the data


def thrusters(runs: Styled, kind: str) -> list[dict[str, Any]]:
    """The thrusters of ``kind`` (``"azimuth"`` or ``"tunnel"``) in any run's vessel, once each."""
    seen: dict[str, dict[str, Any]] = {}
    for run, _ in runs:
        for thr in run.meta.get("vessel", {}).get("thrusters", []):
            if thr.get("kind") == kind:
                seen.setdefault(thr["name"], thr)
    return list(seen.values())


def note(ax: Axes, text: str) -> None:
    """Write ``text`` in the middle of ``ax`` (no data, or why not)."""
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", color="0.3")


def events(runs: Styled) -> list[tuple[float, str]]:
    """Every run's events as (time (s), kind), once each, in time order."""
    return sorted({(t_s, kind) for run, _ in runs for t_s, kind, _ in run.events})


def finish_time_axes(axes: Sequence[Axes], runs: Styled, ylabels: Sequence[str]) -> None:
    """Label, grid and mark every event on each time axis; legend each axis that has lines."""
    marks = events(runs)
    for ax, ylabel in zip(axes, ylabels, strict=True):
        for t_s, kind in marks:
            ax.axvline(t_s, color="0.45", linestyle="--", linewidth=0.8, gid=EVENT_GID)
            ax.text(
                t_s,
                0.98,
                f" {kind}",
                transform=ax.get_xaxis_transform(),
                rotation=90,
                ha="right",
                va="top",
                fontsize=7,
                color="0.3",
            )
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[-1].set_xlabel("t (s)")
