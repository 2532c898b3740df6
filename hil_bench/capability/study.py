"""A quasi-static capability study: per case and heading, the number, limiting wind, utilisation.

A heading is the direction the weather comes FROM, relative to the bow, clockwise:
0° head-on, 90° from starboard. Wind, waves and current are collinear.

The capability number at a heading is the highest table step whose loads hold, provided
every lower step holds too (DNV-ST-0111). The limiting wind is found by bisection on the
table interpolated linearly between its steps (:meth:`EnvironmentTable.at`), between the
number and the step above; each thruster's utilisation is reported at that limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hil_bench.capability.allocation import Allocator
from hil_bench.capability.capacity import Capacity
from hil_bench.capability.loads import mean_loads_n
from hil_bench.capability.table import EnvironmentTable
from vessel_model.vessel import Vessel

DIRECTION_CONVENTION = (
    "heading_deg: the direction wind, waves and current come FROM, relative to the bow, "
    "clockwise: 0 head-on, 90 from starboard, 180 from astern, 270 from port"
)
LEVEL_TOLERANCE = 1e-3
"""Bisection stops when the bracket is this narrow, in table steps."""
BOW_SECTOR_DEG = 30.0
"""Notation A and C: the lowest number within this angle of the bow."""


@dataclass
class CaseResult:
    """One case over all headings (lists per heading)."""

    number: list[int] = field(default_factory=list)
    level: list[float] = field(default_factory=list)
    limiting_wind_m_s: list[float] = field(default_factory=list)
    utilisation: dict[str, list[float]] = field(default_factory=dict)
    group: list[str] | None = None
    """For ``worst``: the group that gives the lowest result at each heading."""


def headings(step_deg: float) -> list[float]:
    """0, step, ... below 360 (°)."""
    if not 0.0 < step_deg <= 180.0 or (360.0 / step_deg) % 1.0 > 1e-9:
        raise ValueError(f"--headings-step {step_deg}: must divide 360 and be in (0, 180]")
    return [k * step_deg for k in range(round(360.0 / step_deg))]


class QuasiStatic:
    """Evaluates one allocation with the vessel's mean loads times a dynamic allowance.

    Parameters
    ----------
    vessel : Vessel
    table : EnvironmentTable
    allocate : Allocator
    dynamic_allowance : float
        Factor on the summed mean loads (1.25 by default in the CLI).
    """

    def __init__(
        self, vessel: Vessel, table: EnvironmentTable, allocate: Allocator, dynamic_allowance: float
    ) -> None:
        self.vessel, self.table, self.allocate = vessel, table, allocate
        self.dynamic_allowance = dynamic_allowance
        self._loads: dict[tuple[float, float], np.ndarray] = {}

    def demand_n(self, level: float, heading_deg: float) -> np.ndarray:
        """Thrust demand [X (N), Y (N), N (N·m)] that balances the allowed loads.

        The mean loads are kept per (level, heading): every case asks for the same steps.
        """
        key = (level, heading_deg)
        if key not in self._loads:
            self._loads[key] = mean_loads_n(self.vessel, self.table.at(level), heading_deg)
        return -self.dynamic_allowance * self._loads[key]

    def holds(self, cap: Capacity, level: float, heading_deg: float):
        """The allocation's answer at a continuous ``level`` and heading."""
        return self.allocate(cap, self.demand_n(level, heading_deg))

    def heading(self, cap: Capacity, heading_deg: float) -> tuple[int, float, dict[str, float]]:
        """(number, limiting level, utilisation at the limit) at one heading."""
        number = 0
        best = None
        for k in range(1, len(self.table.steps) + 1):
            answer = self.holds(cap, float(k), heading_deg)
            if not answer.holds:
                break
            number, best = k, answer
        lo, hi = float(number), float(number + 1)
        if number < len(self.table.steps):
            while hi - lo > LEVEL_TOLERANCE:
                mid = 0.5 * (lo + hi)
                answer = self.holds(cap, mid, heading_deg)
                if answer.holds:
                    lo, best = mid, answer
                else:
                    hi = mid
        if best is None:  # not even calm holds: nothing works
            best = self.holds(cap, 0.0, heading_deg)
        return number, lo, dict(best.utilisation)

    def case(self, cap: Capacity, heading_list: list[float], names: list[str]) -> CaseResult:
        """Every heading of one case; ``names`` lists all thrusters (absent: NaN)."""
        out = CaseResult(utilisation={n: [] for n in names})
        for h in heading_list:
            number, level, use = self.heading(cap, h)
            out.number.append(number)
            out.level.append(level)
            out.limiting_wind_m_s.append(self.table.at(level).wind_m_s)
            for n in names:
                out.utilisation[n].append(use.get(n, math.nan))
        return out


def worst_of(groups: dict[str, CaseResult]) -> CaseResult:
    """Per heading, the group with the lowest number (then the lowest limiting level)."""
    if not groups:
        raise ValueError("the vessel file declares no redundancy_groups: no worst case")
    first = next(iter(groups.values()))
    out = CaseResult(utilisation={n: [] for n in first.utilisation}, group=[])
    for i in range(len(first.number)):
        name = min(groups, key=lambda g: (groups[g].number[i], groups[g].level[i]))
        g = groups[name]
        out.number.append(g.number[i])
        out.level.append(g.level[i])
        out.limiting_wind_m_s.append(g.limiting_wind_m_s[i])
        for n in out.utilisation:
            out.utilisation[n].append(g.utilisation[n][i])
        out.group.append(name)
    return out


def notation(intact: CaseResult, worst: CaseResult, heading_list: list[float]) -> dict[str, int]:
    """DP capability notation: A, B intact (±30° of the bow, all round); C, D the worst case."""
    bow = [i for i, h in enumerate(heading_list) if min(h, 360.0 - h) <= BOW_SECTOR_DEG + 1e-9]

    def pair(r: CaseResult) -> tuple[int, int]:
        return min(r.number[i] for i in bow), min(r.number)

    a, b = pair(intact)
    c, d = pair(worst)
    return {"A": a, "B": b, "C": c, "D": d}
