"""The two pages: ``report.html`` for one run and ``compare.html`` with runs overlaid.

Both draw the same figures with the same functions; only the styles differ (one run
solid, an overlay dotted for SIL and solid for HIL, a set-point dashed under its
feedback). A legend names a run by its number; the run table gives its full name, the
description table its ``run.json`` key by key. Events are numbered on the figures and in
the events table.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from html import escape
from pathlib import Path

from matplotlib.figure import Figure

from hil_bench.atomic import write_text_atomic
from hil_bench.provenance import input_differences
from hil_bench.report import figures, wave_filter
from hil_bench.report.axes import event_key, events
from hil_bench.report.cycle import cycle_notes
from hil_bench.report.description import description_table
from hil_bench.report.html import Num, figure_section, page, skipped_section, table
from hil_bench.report.metrics import metric_differences
from hil_bench.report.style import Styled, overlay_styles, run_label, single_style
from hil_bench.report.timing import rtt_notes, timing_panel
from hil_bench.report.verdict import banners, simulated_s, verdict_table, verdict_word
from hil_bench.runlog import RunData


@dataclass(frozen=True)
class FigureSpec:
    """One figure of a page: its anchor, its caption, the function that draws it, the
    one that writes notes under it, whether it has time axes (with events on them), and
    the one that says why it is not drawn for these runs (None: it is)."""

    anchor: str
    caption: str
    draw: Callable[[Styled], Figure]
    notes: Callable[[Styled], list[str]] = lambda runs: []
    time_axes: bool = True
    skip: Callable[[Styled], str | None] = lambda runs: None


FIGURES: tuple[FigureSpec, ...] = (
    FigureSpec(
        "fig3-trajectory",
        "Fig. 3 (paper): trajectory, east against north, with the Lpp/4 circle around the "
        "set-point.",
        figures.trajectory,
        time_axes=False,
    ),
    FigureSpec(
        "fig4-errors",
        "Fig. 4 (paper): position and heading errors, with their limits (green dotted); "
        "the shaded start is the settling time, not graded.",
        figures.errors,
    ),
    FigureSpec(
        "fig5-azimuth-rpm",
        "Fig. 5 (paper): azimuth RPM, set-point (dashed) and feedback (solid).",
        partial(figures.setpoint_feedback, kind="azimuth"),
    ),
    FigureSpec(
        "fig6-bow-pitch",
        "Fig. 6 (paper): bow thruster pitch, set-point (dashed) and feedback (solid).",
        partial(figures.setpoint_feedback, kind="tunnel"),
    ),
    FigureSpec(
        "fig7-azimuth-thrust",
        "Fig. 7 (paper): azimuth thrust, the PLC's demand (dashed) and the thruster's "
        "thrust (solid), with the rated thrust (dash-dot).",
        partial(figures.thrust, kind="azimuth"),
    ),
    FigureSpec(
        "fig8-bow-thrust",
        "Fig. 8 (paper): bow thruster thrust, the PLC's demand (dashed) and the "
        "thruster's thrust (solid), with the rated thrust (dash-dot).",
        partial(figures.thrust, kind="tunnel"),
    ),
    FigureSpec(
        "power",
        "Power per bus section: load (solid), and available (dashed).",
        figures.power,
    ),
    FigureSpec(
        "wave-filtering",
        "Wave filtering: measured (light) and estimated position and heading, the bias "
        "estimate as the environmental feed-forward (body frame: the observer's −Rᵀb̂ or "
        "the moving average), and the spectrum of each thrust demand after settling, the "
        "sea's peak 1/Tp marked (green dotted).",
        wave_filter.wave_filtering,
        wave_filter.notes,
        skip=wave_filter.skip_reason,
    ),
    FigureSpec(
        "timing",
        "Timing: step lateness histogram, how far behind schedule the bench was (with the "
        "realtime_held bound), exchange round trip, PLC scan time (the mean of each log "
        "interval, and the PLC's running maximum dashed).",
        timing_panel,
        lambda runs: rtt_notes(runs) + cycle_notes(runs),
    ),
)


def write_report(run: RunData, path: str | Path) -> Path:
    """Write ``report.html`` for ``run``: verdict, run details, events and every figure.

    Parameters
    ----------
    run : RunData
        The run, from :func:`hil_bench.runlog.read_run`.
    path : str or Path
        The file to write, or a folder to write ``report.html`` into.

    Returns
    -------
    Path
        The file written.
    """
    body = (
        banners(run)
        + _nav()
        + "<h2>Verdict</h2>"
        + verdict_table(run)
        + "<h2>Run</h2>"
        + _run_table([run])
        + _events_table(single_style(run))
        + _figures(single_style(run))
    )
    return _write(path, "report.html", page(f"DP-HIL bench: {run_label(run)}", body))


def write_comparison(runs: Sequence[RunData], path: str | Path) -> Path:
    """Write ``compare.html``: every run overlaid on each figure, and the metric differences.

    Runs in SIL or SIL-ST mode are drawn dotted, HIL runs solid, as in the paper.

    Parameters
    ----------
    runs : sequence of RunData
        The runs; differences are taken against the first.
    path : str or Path
        The file to write, or a folder to write ``compare.html`` into.

    Returns
    -------
    Path
        The file written.
    """
    if not runs:
        raise ValueError("write_comparison needs at least one run")
    rows = metric_differences(runs)
    header = ["metric"] + [f"run {i + 1}" for i in range(len(runs))]
    header += [f"run {i + 1} − run 1" for i in range(1, len(runs))]
    metrics = table(header, ([r.name, *map(Num, list(r)[1:])] for r in rows))
    body = (
        _differences_banner(runs)
        + _nav()
        + "<h2>Runs</h2>"
        + _run_table(runs)
        + "<h2>Metrics against run 1</h2>"
        + metrics
        + overlay_figures(runs)
    )
    return _write(path, "compare.html", page("DP-HIL bench: comparison", body))


def overlay_figures(runs: Sequence[RunData]) -> str:
    """The events table and every figure of ``compare.html``, ``runs`` overlaid (also for
    the pages of other commands: ``hil-bench regress``)."""
    styled = overlay_styles(runs)
    return _events_table(styled) + _figures(styled)


def _differences_banner(runs: Sequence[RunData]) -> str:
    """A warning naming the inputs and versions the runs differ in; nothing if none."""
    differ = input_differences([run.meta for run in runs])
    if not differ:
        return ""
    return (f'<div class="banner warn">These runs differ in {escape(", ".join(differ))}: '
            "they are not the same unit under test (run.json, inputs).</div>")  # fmt: skip


def _write(path: str | Path, default_name: str, text: str) -> Path:
    path = Path(path)
    if path.is_dir():
        path = path / default_name
    write_text_atomic(path, text)
    return path


def _nav() -> str:
    links = "".join(
        f'<a href="#{spec.anchor}">{spec.caption.split(":")[0]}</a>' for spec in FIGURES
    )
    return f"<nav>{links}</nav>"


def _figures(runs: Styled) -> str:
    key = event_key(runs)
    sections = []
    for spec in FIGURES:
        reason = spec.skip(runs)
        if reason is not None:
            sections.append(skipped_section(spec.anchor, spec.caption, reason))
            continue
        notes = spec.notes(runs) + ([key] if spec.time_axes and key else [])
        sections.append(figure_section(spec.anchor, spec.caption, spec.draw(runs), notes))
    return "<h2>Figures</h2>" + "".join(sections)


def _run_table(runs: Sequence[RunData]) -> str:
    rows = []
    for i, run in enumerate(runs, start=1):
        meta = run.meta
        rows.append(
            (
                f"run {i}",
                run.name,
                meta.get("scenario"),
                meta.get("mode"),
                meta.get("target"),
                meta.get("started_utc"),
                simulated_s(run),
                verdict_word(run) + ("" if run.complete else ", incomplete"),
            )
        )
    header = [
        "run",
        "folder",
        "scenario",
        "mode",
        "target",
        "started (UTC)",
        "simulated",
        "verdict",
    ]
    return table(header, rows) + "<h3>Description (run.json)</h3>" + description_table(runs)


def _events_table(runs: Styled) -> str:
    """Every event, numbered as on the figures, with the runs it happened in (in an
    overlay) and its detail."""
    numbers = {mark: n for n, mark in enumerate(events(runs), start=1)}
    rows = [
        (numbers[t_s, kind], t_s, kind, style.label, detail)
        for run, style in runs
        for t_s, kind, detail in run.events
    ]
    rows.sort(key=lambda row: row[:2])
    overlay = any(style.label for _, style in runs)
    header = ["#", "t (s)", "event", *(["run"] if overlay else []), "detail"]
    shown = (row if overlay else row[:3] + row[4:] for row in rows)
    return f"<h2>Events ({len(rows)})</h2>" + table(header, shown)
