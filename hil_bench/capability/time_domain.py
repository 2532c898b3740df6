"""A time-domain capability campaign (Level 3 style): SIL-ST trials of the real ST regulator.

Each trial runs the scenario :func:`trial_scenario` builds: the vessel on DP at the
set-point (settled by the pre-roll), in one table step's weather from one heading with
NORSOK gusts, Newman slow drift and a constant current, and the case's failure applied at
a quarter of the duration (every thruster, generator and bus tie the redundancy group
loses). A trial passes when the run completes and the maximum position error and the
maximum heading error stay within the criteria (:data:`CRITERIA`).

Per case and heading, bisection over the table's integer steps finds the highest step
that holds in every seed (steps 0 and N+1 are taken to hold and to fail). The pairs run
side by side: whenever a pair's trials of one step are in, its next step is submitted.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

from hil_bench.capability.options import CRITERIA
from hil_bench.capability.table import EnvironmentTable
from hil_bench.targets.softplc import KIND as SIL_ST
from vessel_model.directions import KNOT_M_S
from vessel_model.params import RedundancyGroup, VesselParameters

FAIL_AT_FRACTION = 0.25
"""The failure is applied at this fraction of the trial's duration."""


def criteria_limits(name: str, vessel: VesselParameters) -> tuple[float, float]:
    """(position limit m, heading limit deg) of a preset."""
    if name == "paper":
        return vessel.tables.lpp_m / 4.0, 15.0
    if name == "l3-secondary":
        return 5.0, 3.0
    raise ValueError(f"--criteria {name!r}: one of {', '.join(CRITERIA)}")


def failure_events(vessel: VesselParameters, group: RedundancyGroup | None, at_s: float):
    """The timeline entries that take out ``group`` at ``at_s`` (none when intact)."""
    if group is None:
        return []
    events = []
    lost = set(group.buses)
    for tie in vessel.power_plant.ties:
        if tie.closed and lost & set(tie.between):
            events.append({"at_s": at_s, "event": "bus_tie_open", "tie": tie.name})
    for g in group.generators:
        events.append({"at_s": at_s, "event": "generator_trip", "generator": g})
    for t in group.thrusters:
        events.append({"at_s": at_s, "event": "thruster_trip", "thruster": t})
    return events


def trial_scenario(
    vessel_file: str,
    vessel: VesselParameters,
    table: EnvironmentTable,
    step: int,
    heading_deg: float,
    group: RedundancyGroup | None,
    seed: int,
    duration_s: float,
    limits: tuple[float, float],
    preroll_s: float | None = None,
    program: dict | None = None,
) -> dict:
    """The scenario mapping of one trial (what its ``input.yaml`` holds).

    ``preroll_s`` is the settling pre-roll (None: the bench's default); ``program`` the
    trial's ``plc`` section (``{"st": FOLDER}``: another ST than ``plc/st``).
    """
    s = table.steps[step - 1]
    initial = {"state": "settled", "north_m": 0.0, "east_m": 0.0, "heading_deg": 0.0}
    if preroll_s is not None:
        initial["preroll_s"] = preroll_s
    scenario = {
        "name": f"capability_{group.name if group else 'intact'}_{heading_deg:g}_{step}",
        "vessel": vessel_file,
        "duration_s": duration_s,
        "dt_s": 0.05,
        "target": SIL_ST,
        "environment": {
            "wind": {"speed_kn": s.wind_m_s / KNOT_M_S, "from_deg": heading_deg},
            "current": {"speed_kn": s.current_m_s / KNOT_M_S, "from_deg": heading_deg},
            "waves": {"hs_m": s.hs_m, "tp_s": s.tp_s, "from_deg": heading_deg},
            "seed": seed,
        },
        "initial": initial,
        "setpoint": {"north_m": 0.0, "east_m": 0.0, "heading_deg": 0.0},
        "timeline": failure_events(vessel, group, FAIL_AT_FRACTION * duration_s),
        "criteria": {
            "settle_s": 0,
            "position_max_m": limits[0],
            "heading_max_deg": limits[1],
            "expect": "pass",
        },
    }
    if program is not None:
        scenario["plc"] = program
    return scenario


@dataclass
class Bisection:
    """Highest step in 1..n that holds in every seed, assuming lower steps hold."""

    n: int
    lo: int = 0
    hi: int = -1
    tried: dict[int, bool] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.hi = self.n + 1

    def next_step(self) -> int | None:
        """The step to try next, or None when done."""
        return (self.lo + self.hi) // 2 if self.hi - self.lo > 1 else None

    def record(self, step: int, held: bool) -> None:
        """The result of a step over all seeds."""
        self.tried[step] = held
        if held:
            self.lo = step
        else:
            self.hi = step


class Engine(Protocol):
    """Where trials run: :mod:`hil_bench.capability.engines`."""

    def submit(self, scenario: dict, tags: dict) -> object:
        """Start the trial of ``scenario``; returns a handle."""

    def next_done(self) -> tuple[object, dict]:
        """Wait for the next finished trial: (its handle, its summary)."""


def campaign(
    pairs: list[tuple[str, float]],
    n_steps: int,
    seeds: list[int],
    make: Callable[[str, float, int, int], dict],
    engine: Engine,
    on_trial: Callable[[dict], None] = lambda summary: None,
) -> tuple[dict[tuple[str, float], Bisection], list[dict]]:
    """Run the bisections of every (case, heading) pair; returns them and every trial.

    Parameters
    ----------
    make : callable
        ``make(case, heading, step, seed) -> scenario``.
    """
    state = {p: Bisection(n_steps) for p in pairs}
    pending: dict[object, tuple[tuple[str, float], int]] = {}
    waiting: dict[tuple[tuple[str, float], int], list[bool]] = {}
    trials: list[dict] = []

    def launch(pair: tuple[str, float]) -> None:
        step = state[pair].next_step()
        if step is None:
            return
        waiting[(pair, step)] = []
        for seed in seeds:
            tags = {"case": pair[0], "heading_deg": pair[1], "step": step, "seed": seed}
            pending[engine.submit(make(pair[0], pair[1], step, seed), tags)] = (pair, step)

    for p in pairs:
        launch(p)
    while pending:
        handle, summary = engine.next_done()
        pair, step = pending.pop(handle)
        trials.append(summary)
        on_trial(summary)
        got = waiting[(pair, step)]
        got.append(bool(summary["passed"]))
        if len(got) == len(seeds):
            del waiting[(pair, step)]
            state[pair].record(step, all(got))
            launch(pair)
    return state, trials


def expected_trials(n_pairs: int, n_steps: int, n_seeds: int) -> int:
    """Trials of a campaign at most: ceil(log2(n + 1)) steps per pair, all seeds."""
    return n_pairs * n_seeds * max(1, math.ceil(math.log2(n_steps + 1)))
