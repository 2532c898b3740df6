"""Each run's graded metrics against the first run's, for ``hil-bench compare``; each metric
printed with one precision, from its unit."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

from hil_bench.runlog import RunData

DECIMALS_BY_UNIT = (
    ("_ms", 3),
    ("_s", 3),
    ("_m", 2),
    ("_deg", 2),
    ("_kn", 1),
    ("_kw", 1),
    ("_pct", 1),
    ("_fraction", 4),
)
"""Decimals of a metric by the unit its name ends with: mm, hundredths of a degree, ..."""
DECIMALS_BY_NAME = {"realtime_held": 3, "timing.speed": 1}
"""Decimals of metrics whose name carries no unit: ``realtime_held`` is a lag in s,
``timing.speed`` a wall-clock factor."""


def decimals(name: str, values: Sequence[float | None]) -> int | None:
    """How many decimals every value and difference of metric ``name`` is printed with: by
    its unit (:data:`DECIMALS_BY_UNIT`), by its name, 0 for a count (every value whole);
    None (four significant digits) for a metric of no known unit that is not a count."""
    if name in DECIMALS_BY_NAME:
        return DECIMALS_BY_NAME[name]
    found = next((d for unit, d in DECIMALS_BY_UNIT if name.endswith(unit)), None)
    if found is not None:
        return found
    return 0 if all(v is None or float(v).is_integer() for v in values) else None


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
    decimals : int or None
        Decimals of every number of the row (:func:`decimals`); None: four significant
        digits.

    Iterating gives the row as printed: the name, each value, and each difference to
    the first run from the second run on, as text, all to the row's one precision.
    """

    name: str
    values: list[float | None]
    differences: list[float | None]
    decimals: int | None = None

    def text(self, x: float | None, sign: bool = False) -> str:
        """``x`` to the row's precision (``+`` before a positive difference); ``—`` if None."""
        if x is None:
            return "—"
        plus = "+" if sign else ""
        if self.decimals is None:
            return f"{x:{plus}.4g}"
        shown = round(x, self.decimals) + 0.0  # a difference that rounds to 0 is +0, not -0
        return f"{shown:{plus}.{self.decimals}f}"

    def __iter__(self) -> Iterator[str]:
        yield self.name
        yield from (self.text(v) for v in self.values)
        yield from (self.text(d, sign=True) for d in self.differences[1:])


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
        rows.append(MetricRow(name, values, differences, decimals(name, values)))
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
