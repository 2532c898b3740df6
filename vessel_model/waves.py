"""Irregular long-crested waves: JONSWAP, first-order motion and drift loads.

The sea is a sum of N seeded harmonic components. Each component drives
first-order (wave-frequency) motion through the motion RAOs, superposed on the
low-frequency position, and the low-frequency hull feels the mean and slow
drift from the drift QTF in Newman's approximation, Q_ij = (D_i + D_j)/2.
With that approximation the double sum factorises,

    F = Σ_i Σ_j a_i a_j Q_ij cos(θ_i − θ_j) = Re[(Σ_i a_i D_i e^{iθ_i}) conj(Σ_j a_j e^{iθ_j})],

so the slow drift costs O(N) per step instead of O(N²).

The tables are for zero speed, so the phases are taken at the earth-fixed
datum: the sea's statistics do not depend on where the vessel is or how it
moves (no encounter-frequency shift). A vessel on DP stays within tens of
metres of its set-point, where this is exact enough; a drifting vessel
cannot "ride" a wave group travelling at the group velocity, which would need
wave-drift damping the tables do not hold.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numba import njit

from vessel_model.directions import travel_direction_rad, wave_beta_rad
from vessel_model.hydro import HydroTables


def dnv_gamma(hs_m: float, tp_s: float) -> float:
    """JONSWAP peak-enhancement factor γ by the DNV rule (Tp in s, Hs in m)."""
    k = tp_s / math.sqrt(hs_m)
    if k <= 3.6:
        return 5.0
    if k <= 5.0:
        return math.exp(5.75 - 1.15 * k)
    return 1.0


def _jonswap_shape(omega: np.ndarray, wp: float, gamma: float) -> np.ndarray:
    w = np.maximum(omega, 1e-9)
    sigma = np.where(w <= wp, 0.07, 0.09)
    peak = gamma ** np.exp(-((w - wp) ** 2) / (2.0 * sigma**2 * wp**2))
    return w**-5 * np.exp(-1.25 * (wp / w) ** 4) * peak


def jonswap(omega_rad_s: np.ndarray, hs_m: float, tp_s: float, gamma: float) -> np.ndarray:
    """JONSWAP spectrum S(ω) (m²·s/rad), normalised so that m0 = Hs²/16.

    Parameters
    ----------
    omega_rad_s : ndarray
        Frequencies (rad/s).
    hs_m, tp_s : float
        Significant wave height (m) and peak period (s).
    gamma : float
        Peak-enhancement factor.
    """
    wp = 2.0 * math.pi / tp_s
    shape = _jonswap_shape(np.asarray(omega_rad_s, float), wp, gamma)
    return shape * (hs_m**2 / 16.0) / _m0_shape(wp, gamma)


@functools.lru_cache(maxsize=64)
def _m0_shape(wp: float, gamma: float) -> float:
    """Zeroth moment of the unnormalised shape (kept: a drift force asks it twice)."""
    grid = np.linspace(0.05 * wp, 30.0 * wp, 20000)
    return float(np.trapezoid(_jonswap_shape(grid, wp, gamma), grid))


def _interp_heading(table: np.ndarray, beta_rad: float) -> np.ndarray:
    """Linear interpolation of a [..., nb] table at β, wrapping over 360°."""
    nb = table.shape[-1]
    pos = (beta_rad % (2.0 * math.pi)) / (2.0 * math.pi / nb)
    j = int(pos) % nb
    w = pos - int(pos)
    return (1.0 - w) * table[..., j] + w * table[..., (j + 1) % nb]


@functools.lru_cache(maxsize=256)
def spectrum_band(tp_s: float, gamma: float) -> tuple[float, float]:
    """Frequency band (rad/s) where a JONSWAP spectrum exceeds 0.1 % of its peak (kept: a
    capability study asks it of each table step from every heading)."""
    w = np.linspace(0.01, 12.0, 12000)
    s = jonswap(w, 1.0, tp_s, gamma)
    keep = w[s > 1e-3 * s.max()]
    return float(keep[0]), float(keep[-1])


def mean_drift_force(
    tables: HydroTables, hs_m: float, tp_s: float, gamma: float, beta_rad: float
) -> np.ndarray:
    """Mean wave drift loads [X (N), Y (N), N (N·m)] in body axes, F̄ = 2∫S(ω)D(ω, β)dω.

    D is interpolated linearly in ω and in β, and held at its end values
    outside the table (short waves: drift tends to a constant, as from a wall).
    """
    hi = max(tables.freqs_rad_s[-1], spectrum_band(tp_s, gamma)[1])
    w = np.linspace(tables.freqs_rad_s[0], hi, 4000)
    s = jonswap(w, hs_m, tp_s, gamma)
    d_beta = _interp_heading(tables.drift_qtf, beta_rad)  # (3, nw)
    return np.array(
        [2.0 * np.trapezoid(s * np.interp(w, tables.freqs_rad_s, d_beta[k]), w) for k in range(3)]
    )


class WaveField:
    """One seeded realisation of a long-crested JONSWAP sea acting on one hull.

    Parameters
    ----------
    tables : HydroTables
        The hull's RAOs and drift QTF.
    hs_m, tp_s, gamma : float
        Spectrum parameters.
    from_rad : float
        Direction the waves come from, true (rad).
    n_components : int
        Number of harmonic components.
    rng : numpy.random.Generator
        Source of the component frequencies and phases.
    slow_drift : bool
        Newman slow drift on top of the mean drift (else the mean alone, Σ a_i² D_i).
    """

    def __init__(
        self,
        tables: HydroTables,
        hs_m: float,
        tp_s: float,
        gamma: float,
        from_rad: float,
        n_components: int,
        rng: np.random.Generator,
        slow_drift: bool = True,
    ) -> None:
        self.slow_drift = slow_drift
        self.hs_m, self.tp_s, self.gamma, self.from_rad = hs_m, tp_s, gamma, from_rad
        self.travel_rad = travel_direction_rad(from_rad)
        lo, hi = spectrum_band(tp_s, gamma)
        edges = np.linspace(lo, hi, n_components + 1)
        width = np.diff(edges)
        self.omega = edges[:-1] + rng.uniform(0.0, 1.0, n_components) * width
        # RAOs and QTF are held at their end values outside the tables
        self.amp = np.sqrt(2.0 * jonswap(self.omega, hs_m, tp_s, gamma) * width)
        self.phase = rng.uniform(0.0, 2.0 * math.pi, n_components)
        freqs = tables.freqs_rad_s
        nb = tables.headings_rad.size
        self.beta_step = 2.0 * math.pi / nb
        # [heading (wrapped, nb+1), dof, component]
        rao = np.empty((nb + 1, 3, n_components), complex)
        qtf = np.empty((nb + 1, 3, n_components))
        for b in range(nb):
            for k in range(3):
                h = tables.motion_rao[k, :, b]
                rao[b, k] = np.interp(self.omega, freqs, h.real) + 1j * np.interp(
                    self.omega, freqs, h.imag
                )
                qtf[b, k] = np.interp(self.omega, freqs, tables.drift_qtf[k, :, b])
        rao[nb], qtf[nb] = rao[0], qtf[0]
        self.rao, self.qtf = rao, qtf

    def beta_rad(self, heading_rad: float) -> float:
        """Table wave direction β for the current heading."""
        return wave_beta_rad(self.from_rad, heading_rad)

    def evaluate(
        self, t_s: float, eta: np.ndarray, motion_out: np.ndarray, drift_out: np.ndarray
    ) -> None:
        """Write first-order motion and drift loads at time ``t_s`` into the outputs.

        Parameters
        ----------
        t_s : float
            Simulation time (s).
        eta : ndarray, shape (3,)
            Low-frequency position [north (m), east (m), heading (rad)]; only the
            heading matters (phases at the earth-fixed datum).
        motion_out : ndarray, shape (3,)
            Receives wave-frequency motion in body axes [surge (m), sway (m), yaw (rad)].
        drift_out : ndarray, shape (3,)
            Receives mean plus slow drift loads in body axes [X (N), Y (N), N (N·m)].
        """
        wave_kernel(
            t_s, eta[2], self.travel_rad, self.beta_step, self.omega, self.amp, self.phase,
            self.rao, self.qtf, self.slow_drift, motion_out, drift_out,
        )  # fmt: skip


@njit(cache=True, nogil=True)
def wave_kernel(
    t, psi, travel, beta_step, omega, amp, phase, rao, qtf, slow, motion_out, drift_out
):  # pragma: no cover - compiled
    """Per-step sum over components; see :meth:`WaveField.evaluate`."""
    two_pi = 2.0 * math.pi
    beta = (travel - psi) % two_pi
    pos = beta / beta_step
    j = int(pos)
    w = pos - j
    nb = rao.shape[0] - 1
    if j >= nb:
        j = nb - 1
        w = 1.0
    a_re = 0.0
    a_im = 0.0
    m0 = m1 = m2 = 0.0
    d0r = d0i = d1r = d1i = d2r = d2i = 0.0
    mean0 = mean1 = mean2 = 0.0
    v = 1.0 - w
    for i in range(omega.shape[0]):
        th = omega[i] * t + phase[i]
        ac = amp[i] * math.cos(th)
        asn = amp[i] * math.sin(th)
        a_re += ac
        a_im += asn
        h0 = v * rao[j, 0, i] + w * rao[j + 1, 0, i]
        h1 = v * rao[j, 1, i] + w * rao[j + 1, 1, i]
        h2 = v * rao[j, 2, i] + w * rao[j + 1, 2, i]
        m0 += h0.real * ac - h0.imag * asn
        m1 += h1.real * ac - h1.imag * asn
        m2 += h2.real * ac - h2.imag * asn
        q0 = v * qtf[j, 0, i] + w * qtf[j + 1, 0, i]
        q1 = v * qtf[j, 1, i] + w * qtf[j + 1, 1, i]
        q2 = v * qtf[j, 2, i] + w * qtf[j + 1, 2, i]
        d0r += q0 * ac
        d0i += q0 * asn
        d1r += q1 * ac
        d1i += q1 * asn
        d2r += q2 * ac
        d2i += q2 * asn
        if not slow:
            a2 = amp[i] * amp[i]
            mean0 += q0 * a2
            mean1 += q1 * a2
            mean2 += q2 * a2
    motion_out[0] = m0
    motion_out[1] = m1
    motion_out[2] = m2
    if slow:
        drift_out[0] = d0r * a_re + d0i * a_im
        drift_out[1] = d1r * a_re + d1i * a_im
        drift_out[2] = d2r * a_re + d2i * a_im
    else:
        drift_out[0] = mean0
        drift_out[1] = mean1
        drift_out[2] = mean2
