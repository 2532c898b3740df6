"""The bench's own SIL-ST run of the paper's case, shortened, recorded step by step, and the
FMUs built from the same scenario: what the FMU tests compare against. The ST runs on the
Python backend in both (no numba compile in CI's time)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from hil_bench.fmu.build import Sources
from hil_bench.fmu.osp import build_system
from hil_bench.recorder import Recorder, setpoint_errors
from hil_bench.runner import Bench, run
from hil_bench.scenario import Scenario, load_scenario
from hil_bench.targets import open_target
from plc.frames import FrameLayout
from plc.tags import TAGS_FILE, Tag, load_tags
from vessel_model import load_vessel

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "scenarios" / "paper_beam_sea.yaml"
DURATION_S = 60.0
"""Simulated seconds of the shortened paper case: past the regulator's first response to the
full beam weather (the vessel is pushed some 20 m off in the first minute)."""


@dataclass
class BenchRun:
    """The bench's SIL-ST run, one row per step (after the step, at ``t_s``).

    Attributes
    ----------
    scenario : Scenario
    tags : list of Tag
    folder : Path
        Its run folder (``log.csv`` with a row every step).
    t_s : ndarray
    eta : ndarray, shape (steps, 3)
        North (m), east (m), heading (rad).
    commands : ndarray
        The vessel's command frame each step ran under (``Vessel.commands.names``).
    outputs : ndarray
        The PLC's output frame each step (the layout of ``tags``).
    errors : ndarray, shape (steps, 2)
        Position (m) and heading (deg) error, as the log computes them.
    """

    scenario: Scenario
    tags: list[Tag]
    folder: Path
    t_s: np.ndarray
    eta: np.ndarray
    commands: np.ndarray
    outputs: np.ndarray
    errors: np.ndarray

    @property
    def layout(self) -> FrameLayout:
        return FrameLayout(self.tags)


def paper_scenario() -> Scenario:
    """The paper's case on SIL-ST, shortened, the ST on the Python backend, a log row every
    step."""
    s = load_scenario(PAPER, {"log_interval_s": 0.05})
    return dataclasses.replace(s, target="softplc", duration_s=DURATION_S,
                               plc=dataclasses.replace(s.plc, backend="python"))  # fmt: skip


@pytest.fixture(scope="session")
def bench_run(tmp_path_factory) -> BenchRun:
    """The SIL-ST run as ``hil-bench run --target softplc`` sets it up (vessel, link, clock,
    recorder), with one more observer keeping each step exactly."""
    s = paper_scenario()
    folder = tmp_path_factory.mktemp("bench")
    tags = load_tags(s.link.get("tags", TAGS_FILE))
    vessel = load_vessel(s.vessel, seed=s.environment.seed)
    vessel.set_state(list(s.initial_eta))
    vessel.set_environment(s.environment)
    bench = Bench(vessel, {})
    rows: list[tuple] = []

    def keep(t_s, v, inputs, outputs) -> None:
        rows.append((t_s, v.eta.copy(), v.commands.values.copy(), outputs.copy(),
                     setpoint_errors(v.eta, bench.operator)))  # fmt: skip

    with open_target(s, tags, folder, None) as (link, clock):
        recorder = Recorder(folder, vessel, tags, bench, every_steps=1)
        try:
            run(vessel, link, tags, s.duration_s, s.dt_s, s.setpoint, [recorder, keep],
                clock=clock, bench=bench)  # fmt: skip
        finally:
            recorder.close()
    t, eta, commands, outputs, errors = (np.array(c) for c in zip(*rows, strict=True))
    return BenchRun(s, tags, folder, t, eta, commands, outputs, errors)


@pytest.fixture(scope="session")
def fmu_system(tmp_path_factory) -> Path:
    """Both FMUs and OspSystemStructure.xml from the same scenario, as ``hil-bench fmu osp
    --scenario`` builds them, with the Python backend as the PLC FMU's default."""
    src = Sources.of_scenario(PAPER)
    src = dataclasses.replace(src, plc=dataclasses.replace(src.plc, backend="python"))
    folder = tmp_path_factory.mktemp("fmus")
    build_system(folder, src)
    return folder
