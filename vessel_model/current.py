"""Uniform current, with an optional slow first-order Gauss–Markov variation."""

from __future__ import annotations

import math

import numpy as np

from vessel_model.directions import flow_velocity_ned


class CurrentField:
    """Current speed and direction over time.

    With a variation, speed and direction each follow x' = −x/T + w (exactly
    discretised), with stationary standard deviations ``speed_std_m_s`` and
    ``from_std_rad``.

    Parameters
    ----------
    speed_m_s : float
        Mean speed.
    from_rad : float
        Mean direction the current comes from, true (rad).
    speed_std_m_s, from_std_rad, time_constant_s : float
        Variation; zero standard deviations mean a constant current.
    rng : numpy.random.Generator
        Source of the variation.
    """

    def __init__(
        self,
        speed_m_s: float,
        from_rad: float,
        rng: np.random.Generator,
        speed_std_m_s: float = 0.0,
        from_std_rad: float = 0.0,
        time_constant_s: float = 600.0,
    ) -> None:
        self.speed_m_s, self.from_rad = speed_m_s, from_rad
        self._std = np.array([speed_std_m_s, from_std_rad])
        self._tau_s = time_constant_s
        self._rng = rng
        self._dev = np.zeros(2)
        self._noise = np.empty(2)
        self.varies = bool(np.any(self._std > 0.0))
        self.velocity_ned = np.array(flow_velocity_ned(speed_m_s, from_rad))

    def advance(self, dt_s: float) -> None:
        """Move the variation on by ``dt_s`` and update :attr:`velocity_ned` (m/s)."""
        if not self.varies:
            return
        phi = math.exp(-dt_s / self._tau_s)
        self._rng.standard_normal(out=self._noise)
        self._dev *= phi
        self._dev += self._std * math.sqrt(1.0 - phi * phi) * self._noise
        speed = max(0.0, self.speed_m_s + self._dev[0])
        to = self.from_rad + self._dev[1] + math.pi
        self.velocity_ned[0] = speed * math.cos(to)
        self.velocity_ned[1] = speed * math.sin(to)
