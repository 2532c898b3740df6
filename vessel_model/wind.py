"""Wind: the NORSOK (Frøya) gust spectrum and Blendermann's load coefficients."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def blendermann(gamma_rw, p):  # pragma: no cover - compiled
    """Blendermann coefficients (C_X, C_Y, C_N) at relative wind angle ``gamma_rw``.

    ``gamma_rw`` (rad) is Fossen's angle of the vessel's velocity relative to the
    air, −atan2(v_rw, u_rw): 0 for wind from ahead, −π/2 for wind from
    starboard. The hull is taken port-starboard symmetric, so C_Y and C_N are
    odd in γ; the tabulated formula is applied to |γ|.
    """
    a_f, a_l, s_l, loa, cd_t, cd_bow, cd_stern, delta = (
        p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7]
    )  # fmt: skip
    g = abs(gamma_rw)
    sign = 1.0 if gamma_rw >= 0.0 else -1.0
    cd_l_af = cd_bow if g <= 0.5 * math.pi else cd_stern
    cd_l = cd_l_af * a_f / a_l
    s2 = math.sin(2.0 * g)
    den = 1.0 - 0.5 * delta * (1.0 - cd_l / cd_t) * s2 * s2
    cx = -cd_l_af * math.cos(g) / den
    cy = cd_t * math.sin(g) / den
    cn = (s_l / loa - 0.18 * (g - 0.5 * math.pi)) * cy
    return cx, sign * cy, sign * cn


@njit(cache=True, nogil=True)
def wind_load_kernel(u, v, psi, wind_n, wind_e, p, out):  # pragma: no cover - compiled
    """Body-frame wind loads [X (N), Y (N), N (N·m)] on a vessel moving at (u, v).

    ``wind_n``, ``wind_e`` are the air's velocity in NED (m/s).
    Returns the relative wind speed (m/s) and its angle γ_rw (rad).
    """
    c = math.cos(psi)
    s = math.sin(psi)
    u_w = c * wind_n + s * wind_e
    v_w = -s * wind_n + c * wind_e
    u_rw = u - u_w
    v_rw = v - v_w
    speed = math.sqrt(u_rw * u_rw + v_rw * v_rw)
    gamma = -math.atan2(v_rw, u_rw)
    cx, cy, cn = blendermann(gamma, p)
    q = 0.5 * p[8] * speed * speed
    out[0] = q * cx * p[0]
    out[1] = q * cy * p[1]
    out[2] = q * cn * p[1] * p[3]
    return speed, gamma


def norsok_spectrum(f_hz: np.ndarray, mean_speed_m_s: float, height_m: float = 10.0) -> np.ndarray:
    """NORSOK (Frøya) wind spectrum S(f) (m²/s²/Hz) for the 1-h mean speed at 10 m."""
    f = np.asarray(f_hz, float)
    u = mean_speed_m_s / 10.0
    x = 172.0 * f * (height_m / 10.0) ** (2.0 / 3.0) * u**-0.75
    n = 0.468
    return 320.0 * u**2 * (height_m / 10.0) ** 0.45 / (1.0 + x**n) ** (5.0 / (3.0 * n))


class GustField:
    """Seeded gusts: the NORSOK spectrum as a sum of harmonic components along the mean wind.

    Parameters
    ----------
    mean_speed_m_s : float
        1-h mean wind speed at 10 m.
    n_components : int
        Number of components, log-spaced between ``f_min_hz`` and ``f_max_hz``.
    rng : numpy.random.Generator
        Source of frequencies and phases.
    """

    def __init__(
        self,
        mean_speed_m_s: float,
        n_components: int,
        rng: np.random.Generator,
        f_min_hz: float = 1.0 / 1800.0,
        f_max_hz: float = 0.5,
    ) -> None:
        edges = np.geomspace(f_min_hz, f_max_hz, n_components + 1)
        width = np.diff(edges)
        f = edges[:-1] + rng.uniform(0.0, 1.0, n_components) * width
        self.omega = 2.0 * math.pi * f
        self.amp = np.sqrt(2.0 * norsok_spectrum(f, mean_speed_m_s) * width)
        self.phase = rng.uniform(0.0, 2.0 * math.pi, n_components)

    def speed_m_s(self, t_s: float) -> float:
        """Gust speed (m/s) to add to the mean at time ``t_s``."""
        return harmonic_sum(t_s, self.omega, self.amp, self.phase)


@njit(cache=True, nogil=True)
def harmonic_sum(t, omega, amp, phase):  # pragma: no cover - compiled
    """Σ amp·cos(ω t + phase)."""
    s = 0.0
    for i in range(omega.shape[0]):
        s += amp[i] * math.cos(omega[i] * t + phase[i])
    return s
