"""A HIL run starts when the PLC is ready: in standby with fresh estimates, then in auto.

A PLC on the network was scanning before the bench connected, and what it holds then
depends on its past:

- a freshly started one scanned with no inputs: its position references (quality 0) and
  gyros were rejected, and each comes back only after ``recover_s`` (10 s) of good
  samples. That is the 11.1 s in standby issue 12 met: 10 s of recovery after the first
  exchanges, with the vessel adrift at t = 0;
- a used one holds what the last run left: inputs frozen at their last values (references
  rejected as frozen), its watchdog tripped (safe mode), and in its moving average the
  thrust of the last run, which its auto mode would have gone on with.

So before the clock starts the bench feeds the PLC the sensors of a vessel held at the
scenario's initial state at t = 0 (a spare vessel, placed anew every step and sampled
with fresh noise: the run's own vessel and its sensor noise are untouched, and the
weather the PLC's filters see is the run's at t = 0, however long the wait) and:

1. commands standby (``operator.mode`` 0). The regulator's standby clears its moving
   average, its reference filter and its allocation;
2. waits until the PLC reports standby (the ``status:mode`` tag) with none of the alarms
   of its estimate's inputs standing (the ``alarm:`` roles of :data:`ESTIMATE_ALARMS` the
   tag file has), without a break for :data:`FRESH_S`. That is what "fresh estimates"
   means here, judged from tags alone, as it must be on an AC500: every reference and
   gyro the bench feeds is admitted, and has been for longer than the regulator's filters
   remember (two 4 s position stages, a 10 s wind filter);
3. commands auto, and waits until the PLC reports auto.

Then the settled pre-roll, if the scenario has one, and t = 0. A PLC not ready within
:data:`READY_TIMEOUT_S` ends the run as broken, naming its mode and the alarms standing.
In-process targets are made with the run and scan their first inputs at its first step;
they need no wait.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from hil_bench.clock import FastClock
from hil_bench.links import PlcLink
from hil_bench.plc_state import AUTO, STANDBY, mode_name
from hil_bench.targets import BrokenRunError
from plc.tags import Tag, TagRoles

if TYPE_CHECKING:  # the runner and the vessel load the simulator's kernels: what a
    # scenario's wait says is read without them
    from hil_bench.runner import Bench
    from hil_bench.scenario import Scenario
    from vessel_model import Vessel

ESTIMATE_ALARMS = ("posref1", "posref2", "posreflost", "gyro1", "gyro2", "gyrolost")
"""Alarm names of the estimate's inputs: none may stand for the estimates to be fresh."""
FRESH_S = 30.0
"""Standby with every reference and gyro admitted, for this long (s of PLC time)."""
READY_TIMEOUT_S = 300.0
"""Time the PLC has to become ready (s of PLC time)."""


@dataclass
class _Wait:
    """Manipulator and stop test of the wait: holds the spare vessel, commands the mode of
    the phase, and follows what the PLC reports."""

    hold: Vessel
    eta: tuple[float, float, float]
    mode_tag: str
    alarms: dict[str, str]
    fresh_steps: int
    phase: str = "standby"
    steps: int = 0
    fresh: int = 0
    standby_at: int | None = None
    auto_at: int | None = None
    ready_at: int | None = None
    mode: float = math.nan
    standing: list[str] = field(default_factory=list)

    def __call__(self, t_s: float, bench: Bench) -> None:
        # every step the sensors read the run's first instant anew (its wave motion, its
        # gust), with fresh noise: what the PLC's filters hold at the end does not depend
        # on how long the wait took
        self.hold.t = 0.0
        self.hold.set_state(list(self.eta))
        bench.operator["mode"] = float(AUTO if self.phase == "auto" else STANDBY)

    def until(self, outputs: dict[str, float]) -> bool:
        self.steps += 1
        self.mode = outputs.get(self.mode_tag, math.nan)
        self.standing = [n for n, tag in self.alarms.items() if outputs.get(tag, 0.0) > 0.5]
        if self.phase == "standby":
            if self.mode == STANDBY and not self.standing:
                self.fresh += 1
                if self.standby_at is None:
                    self.standby_at = self.steps
            else:
                self.fresh = 0
                self.standby_at = None
            if self.fresh >= self.fresh_steps:
                self.phase, self.auto_at = "auto", self.steps
            return False
        if self.mode == AUTO:
            self.ready_at = self.steps
            return True
        return False


def wait_ready(
    scenario: Scenario, link: PlcLink, tags: list[Tag], clock: FastClock | None = None
) -> str:
    """Bring the PLC at the end of ``link`` to auto with fresh estimates; returns the detail
    of the ``plc_ready`` event.

    Raises
    ------
    BrokenRunError
        If the PLC is not ready within :data:`READY_TIMEOUT_S`.
    """
    from hil_bench.runner import run
    from vessel_model import load_vessel

    roles = TagRoles.of(tags)
    mode_tag = roles.status.get("mode")
    if mode_tag is None:
        return "not checked: no tag of the tag file has the role status:mode"
    alarms = {n: roles.alarms[n] for n in ESTIMATE_ALARMS if n in roles.alarms}
    hold = load_vessel(scenario.vessel, seed=scenario.environment.seed)
    hold.set_environment(scenario.environment)
    dt_s = scenario.dt_s
    wait = _Wait(hold, scenario.initial_eta, mode_tag, alarms, max(1, round(FRESH_S / dt_s)))
    run(hold, link, tags, READY_TIMEOUT_S, dt_s, scenario.setpoint, clock=clock,
        manipulators=[wait], until=wait.until)  # fmt: skip
    if wait.ready_at is None:
        standing = ", ".join(wait.standing) or "none"
        raise BrokenRunError(
            f"the PLC was not ready within {READY_TIMEOUT_S:g} s: it reports "
            f"{mode_name(wait.mode)} (commanded {wait.phase}), alarms standing: {standing}"
        )
    assert wait.standby_at is not None and wait.auto_at is not None
    return (f"standby with references and gyros admitted at {(wait.standby_at - 1) * dt_s:.2f} "
            f"s, held {FRESH_S:g} s, auto at {wait.ready_at * dt_s:.2f} s of the wait "
            f"(before t = 0, not logged)")  # fmt: skip
