"""How each run is drawn: the paper's convention, SIL dotted and HIL solid."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from hil_bench.runlog import RunData

DOTTED_MODES = frozenset({"SIL", "SIL-ST"})
"""Modes drawn dotted in an overlay; every other mode (HIL) is drawn solid."""


@dataclass(frozen=True)
class Style:
    """The look of one run's lines.

    Attributes
    ----------
    label : str
        Legend text for the run.
    color : str
        Matplotlib colour of its lines.
    linestyle : str
        Matplotlib line style: ``":"`` (dotted) or ``"-"`` (solid).
    """

    label: str
    color: str
    linestyle: str


Styled = Sequence[tuple[RunData, Style]]
"""What every figure function draws: runs, each with its style."""


def run_label(run: RunData) -> str:
    """Scenario, mode and folder name, e.g. ``paper_beam_sea SIL-ST (paper_beam_sea-2026…)``."""
    return f"{run.meta.get('scenario', '?')} {run.meta.get('mode', '?')} ({run.name})"


def single_style(run: RunData) -> list[tuple[RunData, Style]]:
    """One run on its own, drawn solid whatever its mode."""
    return [(run, Style(run_label(run), "C0", "-"))]


def overlay_styles(runs: Sequence[RunData]) -> list[tuple[RunData, Style]]:
    """Several runs on the same axes: a colour each, dotted for SIL and SIL-ST, solid for HIL.

    Colours follow matplotlib's cycle in run order, so a SIL run first and a HIL run second
    come out blue and orange as in the paper.
    """
    return [
        (
            run,
            Style(
                run_label(run),
                f"C{i % 10}",
                ":" if run.meta.get("mode") in DOTTED_MODES else "-",
            ),
        )
        for i, run in enumerate(runs)
    ]
