"""How each run is drawn: the paper's convention, SIL dotted and HIL solid; in a legend a
run is its number (``run 2``), its full name is in the page's run table."""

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
        Legend text for the run: ``run 1``, ``run 2``, ... in an overlay; empty for a run
        on its own (its page says which run it is).
    color : str
        Matplotlib colour of its lines.
    linestyle : str
        Matplotlib line style: ``":"`` (dotted) or ``"-"`` (solid).
    """

    label: str
    color: str
    linestyle: str

    def text(self, what: str = "") -> str:
        """A legend entry: the run's label then ``what`` (``run 2 set-point``)."""
        return f"{self.label} {what}".strip()


Styled = Sequence[tuple[RunData, Style]]
"""What every figure function draws: runs, each with its style."""


def run_label(run: RunData) -> str:
    """Scenario, mode and folder name, e.g. ``paper_beam_sea SIL-ST (paper_beam_sea-2026…)``:
    the run's full name, for titles and tables."""
    return f"{run.meta.get('scenario', '?')} {run.meta.get('mode', '?')} ({run.name})"


def single_style(run: RunData) -> list[tuple[RunData, Style]]:
    """One run on its own, drawn solid whatever its mode."""
    return [(run, Style("", "C0", "-"))]


def overlay_styles(runs: Sequence[RunData]) -> list[tuple[RunData, Style]]:
    """Several runs on the same axes: a colour each, dotted for SIL and SIL-ST, solid for HIL.

    Colours follow matplotlib's cycle in run order, so a SIL run first and a HIL run second
    come out blue and orange as in the paper. Labels are the run numbers, from 1.
    """
    return [
        (
            run,
            Style(
                f"run {i + 1}",
                f"C{i % 10}",
                ":" if run.meta.get("mode") in DOTTED_MODES else "-",
            ),
        )
        for i, run in enumerate(runs)
    ]
