"""Each run's graded metrics against the first run's, for ``hil-bench compare``."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

from hil_bench.runlog import RunData


@dataclass(frozen=True)
class MetricRow:
    """One metric across runs.

    Attributes
    ----------
    name : str
        The criterion's name (``position_max_m``), or ``timing.<key>`` for the summary's
        timing figures.
    values : list of float or None
        Its value in each run, in run order; None where a run has no such number.
    differences : list of float or None
        ``values[i] - values[0]``, in the metric's unit; None where either is missing.

    Iterating gives the row as printed: the name, each value, and each difference to
    the first run from the second run on, as text.
    """

    name: str
    values: list[float | None]
    differences: list[float | None]

    def __iter__(self) -> Iterator[str]:
        yield self.name
        yield from ("—" if v is None else f"{v:.4g}" for v in self.values)
        yield from ("—" if d is None else f"{d:+.4g}" for d in self.differences[1:])


def metric_differences(runs: Sequence[RunData]) -> list[MetricRow]:
    """Every criterion value and timing figure of the runs' summaries, against the first run.

    Metrics are listed in the order they first appear, criteria before timing; a run
    without ``summary.json`` has None everywhere.
    """
    tables = [_metrics(run) for run in runs]
    names = list(dict.fromkeys(name for metrics in tables for name in metrics))
    names.sort(key=lambda name: name.startswith("timing."))
    rows = []
    for name in names:
        values = [metrics.get(name) for metrics in tables]
        first = values[0]
        differences = [
            None if first is None or value is None else value - first for value in values
        ]
        rows.append(MetricRow(name, values, differences))
    return rows


def _metrics(run: RunData) -> dict[str, float | None]:
    """The numbers of ``run``'s summary by metric name."""
    if run.summary is None:
        return {}
    metrics = {c["name"]: _number(c.get("value")) for c in run.summary.get("criteria", [])}
    for key, value in run.summary.get("timing", {}).items():
        metrics[f"timing.{key}"] = _number(value)
    return metrics


def _number(value: object) -> float | None:
    """``value`` as a float; None if it is not a number (booleans count as 0 and 1)."""
    return float(value) if isinstance(value, int | float) else None
