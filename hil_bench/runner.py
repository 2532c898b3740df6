"""The fixed-step execution loop: vessel, link, clock and observers, nothing about files
or plots.

One step: sensors are sampled (the vessel keeps its frame current), the PLC
link exchanges inputs for the latest outputs, the outputs become thruster
set-points (or, while the link is down, the thrusters do what the vessel file
says on command loss), the vessel integrates one step, observers see the
result, and the clock waits for the next step: at once in fast time, or until
its absolute deadline on the wall clock. The runner measures each step's
lateness and compute time, and the real-time factor it achieved.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from hil_bench.bench_io import BenchIO
from hil_bench.clock import FastClock
from hil_bench.links.base import PlcLink
from plc.tags import Tag
from vessel_model import Vessel

Observer = Callable[[float, Vessel, dict[str, float], dict[str, float]], None]
"""Called after each step with (t_s, vessel, PLC inputs, PLC outputs)."""


@dataclass(frozen=True)
class RunStats:
    """Timing of a run (s): per-step lateness and compute time, exchange round trips, the
    PLC's own cycle statistics (its ``SYS.*`` status tags, last read), and the factor
    achieved."""

    steps: int
    lateness_s: np.ndarray
    compute_s: np.ndarray
    wall_s: float
    simulated_s: float
    overruns: int
    rtt_s: np.ndarray
    plc_status: dict[str, float]

    @property
    def rtf(self) -> float:
        """Simulated seconds per wall second."""
        return self.simulated_s / self.wall_s if self.wall_s > 0 else math.inf


def run(
    vessel: Vessel,
    link: PlcLink,
    tags: list[Tag],
    duration_s: float,
    dt_s: float,
    setpoint: tuple[float, float, float],
    observers: Sequence[Observer] = (),
    clock: FastClock | None = None,
) -> RunStats:
    """Run the closed loop for ``duration_s`` simulated seconds.

    Parameters
    ----------
    setpoint : tuple of float
        Operator set-point north (m), east (m), heading (deg); the operator
        selects auto-position at the start.
    clock : FastClock or WallClock, optional
        Fast time, as fast as possible, by default.
    """
    io = BenchIO(tags, vessel)
    io.operator.update(mode=1.0, north_m=setpoint[0], east_m=setpoint[1], heading_deg=setpoint[2])
    clock = clock or FastClock()
    steps = max(1, math.ceil(duration_s / dt_s - 1e-9))
    lateness = np.zeros(steps)
    compute = np.zeros(steps)
    watches_peer = hasattr(link, "alive")  # network links say whether the PLC is there
    start = time.perf_counter()
    clock.start(dt_s)
    done = 0
    outputs: dict[str, float] = {}
    try:
        for k in range(steps):
            t_work = time.perf_counter()
            inputs = io.read_inputs()
            outputs = link.exchange(vessel.t, inputs)
            if watches_peer:
                vessel.set_command_loss(not link.alive)
            io.apply_outputs(outputs)
            vessel.step(dt_s)
            for obs in observers:
                obs(vessel.t, vessel, inputs, outputs)
            compute[k] = time.perf_counter() - t_work
            done = k + 1
            lateness[k] = clock.wait()
    finally:
        wall = time.perf_counter() - start
    pacer = clock.pacer
    return RunStats(
        steps=done,
        lateness_s=lateness[:done],
        compute_s=compute[:done],
        wall_s=wall,
        simulated_s=done * dt_s,
        overruns=pacer.overruns if pacer is not None else 0,
        rtt_s=_round_trips(link),
        plc_status={k: v for k, v in outputs.items() if k.startswith("SYS.")},
    )


def _round_trips(link: PlcLink) -> np.ndarray:
    """The link's recorded exchange round trips (s); empty for in-process links."""
    history = getattr(link, "rtts", None)  # OPC UA keeps its history here, rtt_s is the last
    if history is None:
        history = getattr(link, "rtt_s", ())
    return np.asarray(list(history), dtype=float)
