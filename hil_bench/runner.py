"""The fixed-step execution loop: vessel, link and observers, nothing about files or plots.

One step: sensors are sampled (the vessel keeps its frame current), the PLC
link exchanges inputs for the latest outputs, the outputs become thruster
set-points, the vessel integrates one step, and observers see the result.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from hil_bench.bench_io import BenchIO
from hil_bench.links.base import PlcLink
from plc.tags import Tag
from vessel_model import Vessel

Observer = Callable[[float, Vessel, dict[str, float], dict[str, float]], None]
"""Called after each step with (t_s, vessel, PLC inputs, PLC outputs)."""


def run(
    vessel: Vessel,
    link: PlcLink,
    tags: list[Tag],
    duration_s: float,
    dt_s: float,
    setpoint: tuple[float, float, float],
    observers: Sequence[Observer] = (),
) -> None:
    """Run the closed loop in fast time for ``duration_s``.

    Parameters
    ----------
    setpoint : tuple of float
        Operator set-point north (m), east (m), heading (deg); the operator
        selects auto-position at the start.
    """
    io = BenchIO(tags, vessel)
    io.operator.update(mode=1.0, north_m=setpoint[0], east_m=setpoint[1], heading_deg=setpoint[2])
    steps = max(1, math.ceil(duration_s / dt_s - 1e-9))
    for _ in range(steps):
        inputs = io.read_inputs()
        outputs = link.exchange(vessel.t, inputs)
        io.apply_outputs(outputs)
        vessel.step(dt_s)
        for obs in observers:
            obs(vessel.t, vessel, inputs, outputs)
