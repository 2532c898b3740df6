"""What every figure shares: a figure on the Agg canvas, columns looked up safely, run
lines (a set-point dashed, its feedback solid), numbered event marks on each time axis."""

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
"""``gid`` of the vertical line that marks an event on a time axis, and of its number."""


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


SETPOINT_LINESTYLE = "--"
"""A set-point (or a demand, an available power: what the solid line should follow) is
dashed, in a lighter shade of its run's colour; its feedback is drawn in the run's style
(solid, or dotted for a SIL run in an overlay)."""


def plot_series(
    ax: Axes, t: np.ndarray, y: np.ndarray, style: Style, what: str, *, setpoint: bool = False
) -> None:
    """Draw ``y`` against ``t`` (s) in ``style``, if any of it is finite.

    ``what`` ends the legend entry (``run 2 set-point``); ``setpoint`` draws it dashed and
    lighter, under its feedback.
    """
    if not np.isfinite(y).any():
        return
    (line,) = ax.plot(
        t,
        y,
        color=lighter(style.color) if setpoint else style.color,
        linestyle=SETPOINT_LINESTYLE if setpoint else style.linestyle,
        linewidth=1.1 if setpoint else 1.3,
        label=style.text(what),
    )
    line.set_in_layout(False)  # inside the axes anyway; spares the layout a pass over the data


def plot_column(
    ax: Axes, run: RunData, style: Style, name: str, what: str, *, setpoint: bool = False
) -> None:
    """Draw column ``name`` of ``run`` against time with :func:`plot_series`, if logged."""
    t, y = column(run, "t_s"), column(run, name)
    if t is not None and y is not None:
        plot_series(ax, t, y, style, what, setpoint=setpoint)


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
    """Every run's events as (time (s), kind), once each, in time order; an event's number
    on the figures is its place in this list, from 1."""
    return sorted({(t_s, kind) for run, _ in runs for t_s, kind, _ in run.events})


def event_key(runs: Styled) -> str:
    """The key to the event numbers of the figures: ``events: 1 run_start at 0 s, ...``;
    empty when no run has an event."""
    marks = events(runs)
    listed = (f"{n} {kind} at {t_s:g} s" for n, (t_s, kind) in enumerate(marks, start=1))
    return f"Events: {', '.join(listed)}." if marks else ""


EVENT_LANE_GAP = 0.025
"""Event numbers closer than this (a fraction of the axis width) go on separate lanes."""
EVENT_LANE_PT = 10.0
"""Height of a lane of event numbers above the axes (points)."""


def _lanes(times_s: Sequence[float], xlim: tuple[float, float]) -> list[int]:
    """A lane (0 lowest) for each of ``times_s`` (in order), so that numbers on one lane are
    at least :data:`EVENT_LANE_GAP` of the axis apart."""
    width = (xlim[1] - xlim[0]) or 1.0
    last_on_lane: list[float] = []
    lanes = []
    for t_s in times_s:
        x = (t_s - xlim[0]) / width
        lane = next((k for k, end in enumerate(last_on_lane) if x - end >= EVENT_LANE_GAP),
                    len(last_on_lane))  # fmt: skip
        if lane == len(last_on_lane):
            last_on_lane.append(x)
        last_on_lane[lane] = x
        lanes.append(lane)
    return lanes


def mark_events(ax: Axes, marks: Sequence[tuple[float, str]]) -> None:
    """A dashed vertical line at each event and its number in a band above the axes, clear
    of the curves; numbers too close to read apart are stacked."""
    for t_s, _ in marks:
        ax.axvline(t_s, color="0.45", linestyle="--", linewidth=0.8, gid=EVENT_GID)
    lanes = _lanes([t_s for t_s, _ in marks], ax.get_xlim())
    for n, ((t_s, _), lane) in enumerate(zip(marks, lanes, strict=True), start=1):
        ax.annotate(
            str(n),
            xy=(t_s, 1.0),
            xycoords=ax.get_xaxis_transform(),
            xytext=(0.0, 1.0 + EVENT_LANE_PT * lane),
            textcoords="offset points",
            ha="center",
            va="bottom",
            fontsize=8,
            color="0.25",
            gid=EVENT_GID,
            annotation_clip=False,
        )


def finish_time_axes(axes: Sequence[Axes], runs: Styled, ylabels: Sequence[str]) -> None:
    """Label, grid and mark every event (numbered, :func:`event_key`) on each time axis;
    legend each axis that has lines."""
    marks = events(runs)
    for ax, ylabel in zip(axes, ylabels, strict=True):
        mark_events(ax, marks)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[-1].set_xlabel("t (s)")
