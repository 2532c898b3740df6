"""The vessel's own mean environmental loads for one table step from one direction."""

from __future__ import annotations

import numpy as np

from hil_bench.capability.table import Step
from vessel_model.directions import KNOT_M_S
from vessel_model.environment import Current, Environment, Waves, Wind
from vessel_model.vessel import Vessel


def step_environment(step: Step, from_rel_deg: float) -> Environment:
    """Collinear wind, waves and current of ``step`` coming from ``from_rel_deg``.

    The vessel heads north (0°), so the true direction equals the direction relative
    to the bow: 0° head-on, 90° from starboard.
    """
    return Environment(
        wind=Wind(step.wind_m_s / KNOT_M_S, from_rel_deg, gusts=False)
        if step.wind_m_s > 0.0
        else None,
        current=Current(step.current_m_s / KNOT_M_S, from_rel_deg)
        if step.current_m_s > 0.0
        else None,
        waves=Waves(step.hs_m, step.tp_s, from_rel_deg, slow_drift=False)
        if step.hs_m > 0.0
        else None,
    )


def mean_loads_n(vessel: Vessel, step: Step, from_rel_deg: float) -> np.ndarray:
    """Mean body loads [X (N), Y (N), N (N·m)] of ``step`` from ``from_rel_deg``.

    Wind from the vessel's Blendermann coefficients, current through its hull damping,
    mean wave drift from its drift tables: :meth:`Vessel.mean_environment_loads`.
    """
    return vessel.mean_environment_loads(step_environment(step, from_rel_deg), 0.0)
