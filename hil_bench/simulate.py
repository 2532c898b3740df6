"""Fast-time run of the vessel alone in a scenario's environment (no regulator yet).

The thrusters stay at their idle set-points, so the vessel drifts freely: the
run shows the environment's mean loads, the installed capacity against them,
the wave-frequency motion and the drift, and how fast the model runs.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from hil_bench.scenario import Scenario
from vessel_model import load_vessel


@dataclass(frozen=True)
class DriftSummary:
    """What a free-drift run shows (SI units, edges in the names)."""

    mean_loads_n: tuple[float, float, float]
    sway_capacity_n: float
    offset_m: float
    drift_speed_m_s: float
    heading_change_deg: float
    wave_motion_sig_amp: tuple[float, float, float]
    drift_force_y_mean_n: float
    drift_force_y_std_n: float
    relative_wind_mean_m_s: float
    electrical_load_w: float
    steps: int
    simulated_s: float
    wall_s: float

    @property
    def rtf(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.simulated_s / self.wall_s if self.wall_s > 0 else math.inf


def run_drift(scenario: Scenario) -> DriftSummary:
    """Step the scenario's vessel in its environment for ``duration_s``, thrusters idle."""
    vessel = load_vessel(scenario.vessel, seed=scenario.environment.seed)
    vessel.set_state(list(scenario.initial_eta))
    vessel.set_environment(scenario.environment)
    loads = vessel.mean_environment_loads(scenario.environment, scenario.initial_eta[2])
    cap = vessel.max_thrust_n()
    kinds = {t.name: t.kind for t in vessel.params.thrusters}
    sway_capacity = sum(v for k, v in cap.items() if kinds[k] == "tunnel") + max(
        (v for k, v in cap.items() if kinds[k] == "azimuth"), default=0.0
    )
    n = max(1, round(scenario.duration_s / scenario.dt_s))
    motion = np.empty((n, 3))
    drift_y = np.empty(n)
    wind = np.empty(n)
    start = time.perf_counter()
    for k in range(n):
        vessel.step(scenario.dt_s)
        motion[k] = vessel.wave_motion
        drift_y[k] = vessel.loads["waves"][1]
        wind[k] = vessel.wind_relative[0]
    wall = time.perf_counter() - start
    x0, y0, psi0 = scenario.initial_eta
    eta = vessel.eta
    nu = vessel.nu
    return DriftSummary(
        mean_loads_n=(float(loads[0]), float(loads[1]), float(loads[2])),
        sway_capacity_n=float(sway_capacity),
        offset_m=math.hypot(eta[0] - x0, eta[1] - y0),
        drift_speed_m_s=math.hypot(nu[0], nu[1]),
        heading_change_deg=math.degrees(eta[2] - psi0),
        wave_motion_sig_amp=tuple(float(2.0 * s) for s in motion.std(axis=0)),
        drift_force_y_mean_n=float(drift_y.mean()),
        drift_force_y_std_n=float(drift_y.std()),
        relative_wind_mean_m_s=float(wind.mean()),
        electrical_load_w=float(vessel.plant.bus_load_w.sum()),
        steps=n,
        simulated_s=n * scenario.dt_s,
        wall_s=wall,
    )
