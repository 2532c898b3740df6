"""The paper's Figs. 3-8 and the power plant, for one run or several overlaid.

Every function takes the runs with their styles (:mod:`hil_bench.report.style`) and
returns a matplotlib figure on the Agg canvas; thruster and bus names come from each
run's ``run.json``. A set-point is dashed and its feedback solid; events are numbered
above each time axis (:func:`hil_bench.report.axes.event_key`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from hil_bench.report.axes import (
    column,
    finish_time_axes,
    new_figure,
    note,
    plot_column,
    thrusters,
    time_axes,
)
from hil_bench.report.style import Styled
from hil_bench.runlog import RunData

_KIND_TITLE = {"azimuth": "azimuth", "tunnel": "bow (tunnel)"}


def plc_thrust_demand(run: RunData, thruster: str) -> str | None:
    """The ``plc.*`` column of the PLC's thrust demand for ``thruster``, by the tag that
    ``run.json`` records with the role ``demand:<thruster>``; None if not logged."""
    tag = run.meta.get("roles", {}).get("demands", {}).get(thruster)
    name = f"plc.{tag}"
    return name if tag is not None and name in run.columns else None


def trajectory(runs: Styled) -> Figure:
    """Fig. 3: the LF position, east on x and north on y (m), with the Lpp/4 circle around
    every set-point the run held."""
    fig = new_figure(1, row_height_in=6.0, width_in=8.0)
    ax = fig.subplots()
    for run, style in runs:
        east, north = column(run, "vessel.east_m"), column(run, "vessel.north_m")
        if east is not None and north is not None:
            (line,) = ax.plot(
                east,
                north,
                color=style.color,
                linestyle=style.linestyle,
                linewidth=1.0,
                label=style.text("LF position"),
            )
            line.set_in_layout(False)
    circles = _setpoint_circles(runs)
    for north, east, radius in circles:
        ax.add_patch(Circle((east, north), radius, fill=False, color="k", linestyle=":"))
        ax.plot([east], [north], "k+", markersize=10)
    if circles:
        ax.plot([], [], "k:", label=f"Lpp/4 = {circles[0][2]:.4g} m")
    if not ax.lines:
        note(ax, "no position logged")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


def _setpoint_circles(runs: Styled) -> list[tuple[float, float, float]]:
    """(north (m), east (m), Lpp/4 (m)) for every distinct set-point of every run."""
    circles: dict[tuple[float, float, float], None] = {}
    for run, _ in runs:
        lpp = run.meta.get("vessel", {}).get("lpp_m")
        north, east = column(run, "sp.north_m"), column(run, "sp.east_m")
        if lpp is None or north is None or east is None:
            continue
        points = np.column_stack([north, east])
        points = points[np.isfinite(points).all(axis=1)]
        for n, e in np.unique(points, axis=0):
            circles[(float(n), float(e), lpp / 4.0)] = None
    return list(circles)


def errors(runs: Styled) -> Figure:
    """Fig. 4: position error (m) and heading error (deg) with the criteria's limits, the
    settling time (not graded) shaded."""
    fig = new_figure(2)
    pos_ax, hdg_ax = time_axes(fig, 2)
    for run, style in runs:
        plot_column(pos_ax, run, style, "error.position_m", "position error")
        plot_column(hdg_ax, run, style, "error.heading_deg", "heading error")
    criteria = [run.meta.get("criteria", {}) for run, _ in runs]
    for limit in sorted({c["position_max_m"] for c in criteria if "position_max_m" in c}):
        pos_ax.axhline(limit, color="green", linestyle=":", label=f"limit {limit:.4g} m")
    for limit in sorted({c["heading_max_deg"] for c in criteria if "heading_max_deg" in c}):
        hdg_ax.axhline(limit, color="green", linestyle=":", label=f"limit ±{limit:.4g}°")
        hdg_ax.axhline(-limit, color="green", linestyle=":")
    for settle_s in sorted({c["settle_s"] for c in criteria if c.get("settle_s")}):
        for ax in (pos_ax, hdg_ax):
            ax.axvspan(0.0, settle_s, color="0.9", zorder=0)
    finish_time_axes([pos_ax, hdg_ax], runs, ["position error (m)", "heading error (deg)"])
    return fig


Series = list[tuple[str, str, bool]]
"""Columns drawn on one axis for one run: (column, legend text, a set-point: drawn dashed)."""


def setpoint_feedback(runs: Styled, kind: str) -> Figure:
    """Fig. 5 (azimuths: RPM) or Fig. 6 (tunnels: pitch, %): set-point and feedback of each
    thruster of ``kind``."""
    sp, fb, what = (
        ("rpm_sp", "rpm", "RPM")
        if kind == "azimuth"
        else ("pitch_sp_pct", "pitch_pct", "pitch (%)")
    )

    def series(run: RunData, name: str) -> Series:
        return [(f"cmd.{name}_{sp}", "set-point", True), (f"thr.{name}.{fb}", "feedback", False)]

    names = [thr["name"] for thr in thrusters(runs, kind)]
    return _stacked(runs, names, series, f"{{}} {what}", f"no {_KIND_TITLE[kind]} thrusters")


def thrust(runs: Styled, kind: str) -> Figure:
    """Fig. 7 (azimuths) or Fig. 8 (tunnels): each thruster's thrust (kN), the PLC's demand
    when logged, and the rated thrust."""

    def series(run: RunData, name: str) -> Series:
        demand = plc_thrust_demand(run, name)
        drawn = [(f"thr.{name}.thrust_kn", "thrust", False)]
        return drawn if demand is None else [(demand, "PLC demand", True), *drawn]

    units = thrusters(runs, kind)
    fig = _stacked(
        runs,
        [thr["name"] for thr in units],
        series,
        "{} thrust (kN)",
        f"no {_KIND_TITLE[kind]} thrusters",
    )
    for ax, thr in zip(fig.axes, units, strict=False):
        rated = thr.get("max_thrust_kn")
        if rated is not None:
            for y in (rated, -rated) if kind == "tunnel" else (rated,):
                ax.axhline(y, color="0.3", linestyle="-.", linewidth=0.8)
    return fig


def power(runs: Styled) -> Figure:
    """Load and available power of each bus section (kW)."""

    def series(run: RunData, bus: str) -> Series:
        return [
            (f"power.bus_{bus}_available_kw", "available", True),
            (f"power.bus_{bus}_load_kw", "load", False),
        ]

    buses = [bus for run, _ in runs for bus in run.meta.get("vessel", {}).get("buses", [])]
    return _stacked(runs, list(dict.fromkeys(buses)), series, "bus {} (kW)", "no bus sections")


def _stacked(
    runs: Styled,
    rows: list[str],
    series: Callable[[RunData, str], Series],
    ylabel: str,
    empty: str,
) -> Figure:
    """One time axis per name in ``rows`` (a thruster, a bus), each run's ``series`` on it.

    ``ylabel`` is a format string for the row's name; ``empty`` is written when ``rows`` is.
    """
    fig = new_figure(max(len(rows), 1))
    axes = time_axes(fig, max(len(rows), 1))
    for ax, row in zip(axes, rows, strict=False):
        for run, style in runs:
            for name, what, setpoint in series(run, row):
                plot_column(ax, run, style, name, what, setpoint=setpoint)
        if not ax.lines:
            note(ax, f"{row}: not logged")
    if not rows:
        note(axes[0], f"{empty} in this vessel")
    finish_time_axes(axes, runs, [ylabel.format(row) for row in rows] or [""])
    return fig
