"""A thruster's parameters (:mod:`vessel_model.thrusters` runs them), apart from the
kernels so that reading a vessel file loads no numba."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ThrusterParameters:
    """One thruster, SI units.

    Attributes
    ----------
    name, kind : str
        ``kind`` is ``"azimuth"`` or ``"tunnel"``.
    x_m, y_m : float
        Position of the thrust centre in body axes.
    bus : str
        Bus section that feeds it.
    diameter_m : float
    max_speed_rps : float
        Azimuth: maximum shaft speed. Tunnel: its constant speed.
    speed_time_constant_s, speed_rate_rps_s : float
        Drive lag and acceleration limit.
    slew_rate_rad_s : float
        Azimuth steering rate (unused for tunnels).
    pitch_time_constant_s, pitch_rate_per_s : float
        Tunnel pitch lag and rate limit (fraction of full pitch per s).
    rated_power_w, efficiency : float
        Drive rating (electrical) and shaft-to-electrical efficiency.
    wake_fraction : float
        w in V_a = (1 − w)·inflow (azimuths).
    curve_x, curve_kt, curve_kq : ndarray
        K_T and K_Q against J (azimuth) or pitch fraction in [−1, 1] (tunnel).
    gear_ratio : float
        Motor speed over propeller speed.
    on_command_loss : str
        ``"hold"`` or ``"zero"``.
    """

    name: str
    kind: str
    x_m: float
    y_m: float
    bus: str
    diameter_m: float
    max_speed_rps: float
    speed_time_constant_s: float
    speed_rate_rps_s: float
    slew_rate_rad_s: float
    pitch_time_constant_s: float
    pitch_rate_per_s: float
    rated_power_w: float
    efficiency: float
    wake_fraction: float
    curve_x: np.ndarray
    curve_kt: np.ndarray
    curve_kq: np.ndarray
    gear_ratio: float
    on_command_loss: str

    def bollard_thrust_n(self, rho_kg_m3: float) -> float:
        """Thrust at full speed (and full pitch) with no inflow (N)."""
        kt = self.curve_kt[0] if self.kind == "azimuth" else self.curve_kt[-1]
        return float(rho_kg_m3 * kt * self.max_speed_rps**2 * self.diameter_m**4)
