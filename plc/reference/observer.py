"""The nonlinear passive wave-filtering observer of Fossen & Strand (1999) (``FB_PassiveObserver``).

Per degree of freedom (north, east, heading) a second-order wave model, a bias and the
vessel's low-frequency kinetics, with fixed gains::

    ỹ   = y − (η̂ + ξ̂₂)                 (ỹ₃ wrapped to ±π)
    ξ̂₁' = ξ̂₂ + K1a ỹ
    ξ̂₂' = −ω₀² ξ̂₁ − 2λω₀ ξ̂₂ + K1b ỹ
    η̂'  = R(ψ) ν̂ + K2 ỹ
    b̂'  = −b̂ / T + K3 ỹ
    M ν̂' = −D ν̂ + Rᵀ(ψ) b̂ + τ + Rᵀ(ψ) K4 ỹ

with K1a = −2(ζₙ−λ)ω_c/ω₀, K1b = 2ω₀(ζₙ−λ), K2 = ω_c, K3 = k3·M, K4 = k4·M, integrated
by explicit Euler over one cycle. Units: m, rad, s; forces kN and kN·m, mass t and t·m².
Positions are kept relative to a local origin (the first fix), so that float32 keeps
its resolution. Without a position reference the position innovation is zero (dead
reckoning on the model and the learned bias); without a gyro the heading's is too. When
a position reference returns, its innovation is ramped in over ``observer_resume_s``,
so that the estimate, and the thrust, does not jump.
"""

from __future__ import annotations

import math

from plc.reference.measurement import real_finite, wrap_pi


def observer_gains(p) -> tuple[float, float, float, float, float]:
    """(ω₀ rad/s, K1a, K1b 1/s, K2 1/s, λω₀ 1/s) from the observer parameters ``p``."""
    w0 = 2.0 * math.pi / p.observer_wave_period_s
    wc = p.observer_cutoff_ratio * w0
    dz = p.observer_notch_damping - p.observer_wave_damping
    return w0, -2.0 * dz * wc / w0, 2.0 * w0 * dz, wc, p.observer_wave_damping * w0


class PassiveObserver:
    """15 states: wave ξ₁, ξ₂, position η̂ (from the origin), velocity ν̂ (body), bias b̂ (earth).

    Attributes
    ----------
    pos : list of float
        Filtered north, east (m, absolute) and heading (rad, [−π, π)).
    vel : list of float
        Filtered earth-frame velocity: north, east (m/s), yaw rate (rad/s).
    bias : list of float
        Bias estimate b̂, earth frame (kN, kN, kN·m).
    fault : bool
        A state left the REAL range this call: the observer started again at the fix.
    """

    def __init__(self) -> None:
        self.xi1 = [0.0, 0.0, 0.0]
        self.xi2 = [0.0, 0.0, 0.0]
        self.eta = [0.0, 0.0, 0.0]
        self.nu = [0.0, 0.0, 0.0]
        self.b = [0.0, 0.0, 0.0]
        self.origin = [0.0, 0.0]
        self.resume = 1.0
        self.pos = [0.0, 0.0, 0.0]
        self.vel = [0.0, 0.0, 0.0]
        self.bias = [0.0, 0.0, 0.0]
        self.fault = False

    def reset(self, north: float, east: float, psi: float) -> None:
        """Start at rest at the fix (m, m, rad), the origin there, no wave and no bias."""
        self.__init__()
        self.origin = [north, east]
        self.eta = [0.0, 0.0, wrap_pi(psi)]
        self._outputs()

    def update(
        self, y: tuple[float, float, float], pos_valid: bool, psi_valid: bool,
        tau: tuple[float, float, float], p,
    ) -> None:  # fmt: skip
        """One cycle on the voted fix ``y`` (m, m, rad) and the commanded ``tau`` (body, kN)."""
        dt = p.cycle_s
        w0, k1a, k1b, k2, lw0 = observer_gains(p)
        m = p.observer_mass
        d = p.observer_damping
        self.fault = False
        if pos_valid:
            self.resume = min(1.0, self.resume + dt / p.observer_resume_s)
            yt = [
                self.resume * (y[0] - self.origin[0] - self.eta[0] - self.xi2[0]),
                self.resume * (y[1] - self.origin[1] - self.eta[1] - self.xi2[1]),
                0.0,
            ]
        else:
            self.resume = 0.0
            yt = [0.0, 0.0, 0.0]
        if psi_valid:
            yt[2] = wrap_pi(y[2] - self.eta[2] - self.xi2[2])
            psi = y[2]
        else:
            psi = self.eta[2]
        c = math.cos(psi)
        s = math.sin(psi)
        # the bias and the K4 innovation in the body frame: Rᵀ(ψ)·(b̂ + K4 ỹ)
        f = [self.b[k] + p.observer_k4[k] * m[k] * yt[k] for k in range(3)]
        f_body = (c * f[0] + s * f[1], -s * f[0] + c * f[1], f[2])
        nu_earth = (c * self.nu[0] - s * self.nu[1], s * self.nu[0] + c * self.nu[1], self.nu[2])
        for k in range(3):
            xi1 = self.xi1[k]
            xi2 = self.xi2[k]
            self.xi1[k] = xi1 + dt * (xi2 + k1a * yt[k])
            self.xi2[k] = xi2 + dt * (-w0 * w0 * xi1 - 2.0 * lw0 * xi2 + k1b * yt[k])
            self.eta[k] = self.eta[k] + dt * (nu_earth[k] + k2 * yt[k])
            nu = self.nu[k]
            self.nu[k] = nu + dt * (-d[k] * nu + f_body[k] + tau[k]) / m[k]
            self.b[k] = self.b[k] + dt * (-self.b[k] / p.observer_bias_t_s
                                          + p.observer_k3[k] * m[k] * yt[k])  # fmt: skip
        self.eta[2] = wrap_pi(self.eta[2])
        states = (*self.xi1, *self.xi2, *self.eta, *self.nu, *self.b)
        if not all(real_finite(x) for x in states):
            fix = (y[0], y[1], psi) if pos_valid else (self.pos[0], self.pos[1], psi)
            self.reset(*fix)
            self.fault = True
            return
        self._outputs()

    def _outputs(self) -> None:
        c = math.cos(self.eta[2])
        s = math.sin(self.eta[2])
        self.pos = [self.origin[0] + self.eta[0], self.origin[1] + self.eta[1], self.eta[2]]
        self.vel = [c * self.nu[0] - s * self.nu[1], s * self.nu[0] + c * self.nu[1], self.nu[2]]
        self.bias = list(self.b)

    def feedforward(self, psi: float, p) -> tuple[float, float, float]:
        """−Rᵀ(ψ) b̂ (body, kN, kN, kN·m), limited to what the thrusters give."""
        c = math.cos(psi)
        s = math.sin(psi)
        raw = (-(c * self.b[0] + s * self.b[1]), -(-s * self.b[0] + c * self.b[1]), -self.b[2])
        lim = p.average_limit
        return tuple(min(max(raw[k], -lim[k]), lim[k]) for k in range(3))
