"""``softplc``: the scenario's ST on the soft-PLC engine in the bench's process, with its
modelled task cycle and delays, in fast time (SIL-ST)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from hil_bench.clock import FastClock
from hil_bench.targets.base import Target, closing
from plc.tags import Tag

if TYPE_CHECKING:
    from hil_bench.scenario import Scenario

KIND = "softplc"
ESTIMATOR_VAR = "GVL_PAR.iEstimator"
"""The regulator's estimator switch in the ST (0 low-pass, 1 observer)."""


class SoftPlcTarget(Target):
    kind = KIND
    mode = "SIL-ST"
    runs_st = True
    switches_estimator = True
    runs_program = "this ST on the soft-PLC engine, in process"
    hashes_engine = True

    def describe(self, scenario: Scenario) -> str:
        return f"ST program on the soft-PLC engine in process, {scenario.plc.cycle_ms} ms task"

    def open(self, scenario: Scenario, tags: list[Tag], folder: Path, speed: float | None):
        from hil_bench.links.softplc import SoftPlcLink

        link = SoftPlcLink(tags, scenario.plc, scenario.st_path)
        if scenario.estimator is not None:
            from plc.param_schema import ESTIMATORS

            link.task.program.instance[ESTIMATOR_VAR] = ESTIMATORS.index(scenario.estimator)
        return closing(link, FastClock(speed))
