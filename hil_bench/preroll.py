"""A settled start: the vessel holds station in its weather before t = 0, as in a real DP
test.

A scenario with ``initial: {state: settled}`` runs a pre-roll first: the same closed loop
(the same link, PLC and clock), from t = -``preroll_s`` to 0, with the vessel on DP from
rest and the environment ramped in over the first ``ramp_s``. The regulator fills its
estimates the way it does in service (its environmental estimate is a moving average of
what its PD asked for; holding the vessel pinned would leave it empty), and a PLC on the
network fills its own the same way. At t = 0 the thrusters carry the environment's load,
the timeline starts and the log begins: the pre-roll is neither logged nor graded, and a
``preroll_end`` event at t = 0 says it happened.

The ramp scales each load linearly, in :data:`RAMP_STAGES` steps: wind speed, current
speed and significant wave height by the square root of the fraction (wind and current
loads go with the speed squared, the mean wave drift with Hs squared). The seeds are the
scenario's, so gusts and waves keep their phases and the full environment at the end of
the ramp is the one the run has from t = 0.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from hil_bench.clock import FastClock
from hil_bench.links import PlcLink
from plc.tags import Tag

if TYPE_CHECKING:  # the runner and the vessel load the simulator's kernels: a scenario
    # is read without them
    from hil_bench.runner import Bench, Observer
    from vessel_model import Environment, Vessel

STATES = ("rest", "settled")
"""``initial.state``: ``rest`` (thrusters idle at t = 0, the paper's start) or ``settled``."""
PREROLL_S = 600.0
"""Default pre-roll (s): the ramp, then more than the regulator's 240 s averaging window."""
RAMP_S = 300.0
"""Default time over which the environment is ramped in (s)."""
RAMP_STAGES = 20
"""Steps of the ramp: the environment is set anew at each (it is built anew, so not every
step)."""


@dataclass(frozen=True)
class Preroll:
    """A settled start.

    Attributes
    ----------
    duration_s : float
        Closed-loop time before t = 0 (s).
    ramp_s : float
        The environment goes from calm to full over the first ``ramp_s`` of it (s).
    """

    duration_s: float = PREROLL_S
    ramp_s: float = RAMP_S

    def describe(self) -> str:
        """One line for the ``preroll_end`` event."""
        return (f"held station {self.duration_s:g} s before t = 0 (the environment ramped in "
                f"over the first {self.ramp_s:g} s); not logged or graded")  # fmt: skip


def scaled(env: Environment, fraction: float) -> Environment:
    """``env`` with every mean load scaled by ``fraction`` (0 calm, 1 as given)."""
    k = math.sqrt(max(0.0, min(1.0, fraction)))
    wind = env.wind and dataclasses.replace(env.wind, speed_kn=k * env.wind.speed_kn)
    current = env.current and dataclasses.replace(
        env.current, speed_kn=k * env.current.speed_kn, speed_std_kn=k * env.current.speed_std_kn
    )
    waves = env.waves and dataclasses.replace(env.waves, hs_m=k * env.waves.hs_m)
    return dataclasses.replace(env, wind=wind, current=current, waves=waves)


class EnvironmentRamp:
    """Manipulator: the environment from calm at ``start_s`` to ``env`` at ``start_s +
    ramp_s``, in :data:`RAMP_STAGES` steps of load."""

    def __init__(self, env: Environment, start_s: float, ramp_s: float) -> None:
        self.env = env
        self.start_s = start_s
        self.ramp_s = ramp_s
        self._stage = -1

    def __call__(self, t_s: float, bench: Bench) -> None:
        """Set the environment of the stage ``t_s`` is in, when it changes."""
        if self.ramp_s <= 0.0:
            stage = RAMP_STAGES
        else:
            stage = min(RAMP_STAGES, math.floor(RAMP_STAGES * (t_s - self.start_s) / self.ramp_s
                                                + 1e-9) + 1)  # fmt: skip
        if stage != self._stage:
            self._stage = stage
            bench.vessel.set_environment(scaled(self.env, stage / RAMP_STAGES))


def run_preroll(
    preroll: Preroll,
    bench: Bench,
    link: PlcLink,
    tags: list[Tag],
    dt_s: float,
    setpoint: tuple[float, float, float],
    environment: Environment,
    observers: Sequence[Observer] = (),
    clock: FastClock | None = None,
) -> None:
    """Run the closed loop from t = -``preroll.duration_s`` to 0 on ``bench.vessel`` (at
    rest in its initial state); it ends at t = 0 exactly, in ``environment``.

    ``observers`` should be a live view at most: nothing here is recorded. The ramp needs
    ``preroll.ramp_s`` at most ``preroll.duration_s``.
    """
    from hil_bench.runner import run

    vessel: Vessel = bench.vessel
    steps = max(1, round(preroll.duration_s / dt_s))
    vessel.t = -steps * dt_s  # the ramp's first stage resamples the sensors at this time
    ramp = EnvironmentRamp(environment, vessel.t, preroll.ramp_s)
    run(vessel, link, tags, steps * dt_s, dt_s, setpoint, observers, clock=clock,
        manipulators=[ramp], bench=bench)  # fmt: skip
    vessel.t = 0.0  # the sum of the steps, without its rounding
    bench.lateness_s = bench.compute_s = 0.0  # the run's first step inherits no pre-roll lag
