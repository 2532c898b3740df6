"""``sil``: the Python reference regulator in the bench's process, in fast time (SIL)."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import TYPE_CHECKING

from hil_bench.clock import FastClock
from hil_bench.targets.base import Target, closing
from plc.tags import Tag

if TYPE_CHECKING:
    from hil_bench.scenario import Scenario

REFERENCE_DIR = Path(__file__).resolve().parents[2] / "plc" / "reference"


class SilTarget(Target):
    kind = "sil"
    mode = "SIL"
    switches_estimator = True
    runs_program = "the Python reference regulator, in process"
    program_label = "reference"

    def describe(self, scenario: Scenario) -> str:
        return "Python reference regulator in process, fast time"

    def runs_params_file(self, scenario: Scenario) -> bool:
        return True

    def program(self, scenario: Scenario) -> tuple[Path, str, str]:
        return REFERENCE_DIR, "*.py", self.runs_program

    def open(self, scenario: Scenario, tags: list[Tag], folder: Path, speed: float | None):
        from hil_bench.links.sil import SilLink

        if scenario.estimator is None:
            return closing(SilLink(), FastClock(speed))
        from plc.param_schema import ESTIMATORS
        from plc.reference import Regulator
        from plc.reference.params import load_parameters

        index = ESTIMATORS.index(scenario.estimator)
        regulator = Regulator(dataclasses.replace(load_parameters(), estimator=index))
        return closing(SilLink(regulator), FastClock(speed))
