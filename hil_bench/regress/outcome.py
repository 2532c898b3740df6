"""What a change did to one scenario: its verdicts, its metrics and the PLC's cost.

- **Verdict.** Per seed, BASE's verdict against NEW's. From passing (PASS, XFAIL) to not
  passing (FAIL, XPASS, INCOMPLETE) is a regression, the other way an improvement.
- **Metrics.** Every criterion's measured value. With fewer than :data:`SPREAD_SEEDS`
  seeds any difference is reported as one; with more, a metric differs only when the
  ranges of its values over the seeds do not overlap (NEW's lowest above BASE's highest,
  or NEW's highest below BASE's lowest): the spread the seeds show is what chance alone
  gives. The difference shown is that of the means over the seeds.
- **Cost.** The PLC's scan time as its timing model gives it (the summary's
  ``plc_cycle_mean_ms`` and ``plc_cycle_max_ms``: the operations the scans executed
  times the PM59x instruction times, with ``plc.execution: modelled``) and its
  overruns. A NEW whose scans overrun the task cycle where BASE's did not, or overrun
  more often, is a regression.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from hil_bench.grading import PASSING

SPREAD_SEEDS = 3
"""From this many seeds on, a metric differs only outside the seeds' spread."""
COST_KEYS = ("plc_cycle_mean_ms", "plc_cycle_max_ms", "plc_overruns")


def verdict_change(base: str, new: str) -> str:
    """``same``, ``regression``, ``improvement`` or ``changed`` (both failing, differently)."""
    if base == new:
        return "same"
    if base in PASSING and new not in PASSING:
        return "regression"
    if base not in PASSING and new in PASSING:
        return "improvement"
    return "changed"


def criterion_values(summary: dict) -> dict[str, float]:
    """Each criterion's measured number (booleans as 0 and 1), by name."""
    out = {}
    for c in summary.get("criteria", []):
        v = c.get("value")
        if isinstance(v, int | float) and not (isinstance(v, float) and math.isnan(v)):
            out[c["name"]] = float(v)
    return out


@dataclass(frozen=True)
class MetricChange:
    """One metric over the seeds: BASE's and NEW's values, the difference of their means,
    and whether it counts as a difference (see the module's description)."""

    name: str
    base: list[float]
    new: list[float]
    difference: float
    differs: bool


def metric_change(name: str, base: list[float], new: list[float]) -> MetricChange:
    diff = sum(new) / len(new) - sum(base) / len(base)
    if len(base) >= SPREAD_SEEDS and len(new) >= SPREAD_SEEDS:
        differs = min(new) > max(base) or max(new) < min(base)
    else:
        differs = base != new
    return MetricChange(name, base, new, diff, differs)


def metric_changes(base: list[dict], new: list[dict]) -> list[MetricChange]:
    """Every criterion that both versions measured in every seed, in the order graded."""
    vb = [criterion_values(s) for s in base]
    vn = [criterion_values(s) for s in new]
    names = [n for n in vb[0] if all(n in v for v in (*vb, *vn))] if vb else []
    return [metric_change(n, [v[n] for v in vb], [v[n] for v in vn]) for n in names]


def cost_of(summaries: list[dict]) -> dict[str, float | None]:
    """The PLC's cost over the seeds: the highest of each of :data:`COST_KEYS`."""
    out: dict[str, float | None] = {}
    for key in COST_KEYS:
        values = [s.get("timing", {}).get(key) for s in summaries]
        numbers = [float(v) for v in values if isinstance(v, int | float)]
        out[key] = max(numbers) if numbers else None
    return out


def cost_regression(base: dict, new: dict, cycle_ms: float) -> bool:
    """NEW's scans overrun the ``cycle_ms`` task where BASE's did not, or more often."""

    def over(c: dict) -> bool:
        return c["plc_cycle_max_ms"] is not None and c["plc_cycle_max_ms"] > cycle_ms

    more = (new["plc_overruns"] or 0) > (base["plc_overruns"] or 0)
    return more or (over(new) and not over(base))


@dataclass
class ScenarioOutcome:
    """One scenario over its seeds (lists in seed order)."""

    name: str
    source: str
    seeds: list[int | None]
    verdicts: list[tuple[str, str, str]]
    """(BASE's, NEW's, :func:`verdict_change`) per seed."""
    divergences: list[dict | None]
    """Per seed, the first divergence of the outputs (None: bit for bit the same)."""
    metrics: list[MetricChange]
    cost: dict
    folders: dict[str, list[str]] = field(default_factory=dict)

    @property
    def identical(self) -> bool:
        return all(d is None for d in self.divergences)

    @property
    def regression(self) -> bool:
        return self.cost["regression"] or any(v[2] == "regression" for v in self.verdicts)

    @property
    def improvement(self) -> bool:
        return any(v[2] == "improvement" for v in self.verdicts) and not self.regression

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "source": self.source,
            "seeds": self.seeds,
            "identical": self.identical,
            "regression": self.regression,
            "improvement": self.improvement,
            "verdicts": [{"base": b, "new": n, "change": c} for b, n, c in self.verdicts],
            "divergences": self.divergences,
            "metrics": [vars(m) for m in self.metrics],
            "metrics_test": (
                "non-overlapping ranges over the seeds"
                if len(self.seeds) >= SPREAD_SEEDS
                else "any difference (fewer than 3 seeds)"
            ),
            "cost": self.cost,
            "folders": self.folders,
        }
