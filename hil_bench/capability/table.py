"""The environment table of a capability study: steps of collinear wind, waves and current."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from dpkit.yamlfile import ParameterError, Section, load_yaml

DEFAULT_TABLE = Path(__file__).parent / "dnv_st_0111_table_2_1.yaml"


@dataclass(frozen=True)
class Step:
    """One row: the capability number and its weather (m/s, m, s, m/s)."""

    number: int
    wind_m_s: float
    hs_m: float
    tp_s: float
    current_m_s: float


@dataclass(frozen=True)
class EnvironmentTable:
    """Steps in rising order, read from a YAML file (``name``, ``steps``)."""

    name: str
    source: str
    steps: tuple[Step, ...]

    def at(self, level: float) -> Step:
        """The weather at a continuous ``level`` in [0, len(steps)], linear between rows.

        Level k (an integer >= 1) is row k; level 0 is calm, with the first row's Tp.
        The ``number`` of the result is the row at or below ``level``.
        """
        if not 0.0 <= level <= len(self.steps):
            raise ValueError(f"level {level} outside 0..{len(self.steps)}")
        first = self.steps[0]
        calm = Step(0, 0.0, 0.0, first.tp_s, 0.0)
        rows = (calm, *self.steps)
        k = min(int(level), len(self.steps) - 1)
        w = level - k
        a, b = rows[k], rows[k + 1]

        def mix(x: float, y: float) -> float:
            return (1.0 - w) * x + w * y

        return Step(
            k + (1 if w >= 1.0 else 0),
            mix(a.wind_m_s, b.wind_m_s),
            mix(a.hs_m, b.hs_m),
            mix(a.tp_s, b.tp_s),
            mix(a.current_m_s, b.current_m_s),
        )

    def to_dict(self) -> dict:
        """The table as written to capability.json."""
        return {
            "name": self.name,
            "source": self.source,
            "steps": [s.__dict__ for s in self.steps],
        }


def read_table(path: str | Path = DEFAULT_TABLE) -> EnvironmentTable:
    """Read and check a table file: numbers 1, 2, ... and non-decreasing weather.

    Raises
    ------
    ParameterError
        Naming the file, line and key of the first problem.
    """
    where = str(path)
    root = Section(load_yaml(path), where)
    name = root.text("name", Path(path).stem)
    steps = []
    for i, s in enumerate(root.sections("steps")):
        step = Step(
            number=s.integer("number", min_value=1),
            wind_m_s=s.number("wind_m_s", min_value=0.0, max_value=100.0),
            hs_m=s.number("hs_m", min_value=0.0, max_value=30.0),
            tp_s=s.number("tp_s", positive=True, max_value=30.0),
            current_m_s=s.number("current_m_s", min_value=0.0, max_value=5.0),
        )
        if step.number != i + 1:
            raise s.error("number", f"steps must be numbered 1, 2, ...; expected {i + 1}")
        if steps:
            prev = steps[-1]
            for key in ("wind_m_s", "hs_m", "current_m_s"):
                if getattr(step, key) < getattr(prev, key):
                    raise s.error(key, "must not fall from the step below")
        s.done()
        steps.append(step)
    if not steps:
        raise ParameterError(f"{where}: steps: expected at least one step")
    root.done()
    return EnvironmentTable(name, where, tuple(steps))
