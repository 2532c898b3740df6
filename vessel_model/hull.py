"""Low-frequency 3-DOF hull, Eq. (1) of the paper in Fossen's vectorial form.

    M_RB ν̇ + C_RB(ν)ν + M_A ν̇_r + C_A(ν_r)ν_r + D_L ν_r + d_NL(ν_r) = τ

with ν_r = ν − ν_c the velocity relative to the current. For a current that is
constant in the earth frame, ν̇_c = −S(r)ν_c, so

    M ν̇ = τ − C_RB(ν)ν − C_A(ν_r)ν_r − D_L ν_r − d_NL(ν_r) + M_A ν̇_c.

Body origin at midship on the waterline; x_g is the CG's x in that frame.
d_NL holds a quadratic surge term and cross-flow drag in sway and yaw,
integrated over strips along the hull.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

if TYPE_CHECKING:
    from vessel_model.hull_params import HullParameters


class Hull:
    """Hull state η = [north, east, ψ] (m, m, rad) and ν = [u, v, r] (m/s, m/s, rad/s)."""

    def __init__(self, params: HullParameters) -> None:
        self.params = params
        m = params.mass_matrix
        self.state = np.zeros(6)  # [x, y, psi, u, v, r]
        self.kernel_args = (
            params.mass_kg, params.x_g_m, params.added_mass.copy(), np.linalg.inv(m),
            params.linear_damping.copy(), float(params.surge_quadratic_n_s2_m2),
            np.ascontiguousarray(params.strip_x_m, float),
            np.ascontiguousarray(params.strip_weight, float), np.empty((4, 6)), np.empty(6),
        )  # fmt: skip
        """What :func:`rk4_kernel` takes after the state, loads, current and step: mass,
        CG, M_A, M⁻¹, D_L, surge drag, strips and scratch."""

    @property
    def eta(self) -> np.ndarray:
        """Position and heading (view)."""
        return self.state[:3]

    @property
    def nu(self) -> np.ndarray:
        """Body velocities (view)."""
        return self.state[3:]

    def step(self, tau: np.ndarray, current_ned: np.ndarray, dt_s: float) -> None:
        """Integrate over ``dt_s`` with RK4, loads ``tau`` (body, N and N·m) held constant."""
        rk4_kernel(self.state, tau, current_ned[0], current_ned[1], dt_s, *self.kernel_args)

    def kinetic_energy_j(self) -> float:
        """½ νᵀ M ν (J), with ν relative to the earth."""
        nu = self.nu
        return float(0.5 * nu @ self.params.mass_matrix @ nu)


@njit(cache=True, nogil=True)
def derivative(s, tau, cn, ce, m, xg, ma, minv, dl, xuu, sx, sw, out):  # pragma: no cover
    """State derivative of :class:`Hull` into ``out``."""
    psi = s[2]
    u = s[3]
    v = s[4]
    r = s[5]
    c = math.cos(psi)
    sn = math.sin(psi)
    out[0] = c * u - sn * v
    out[1] = sn * u + c * v
    out[2] = r
    uc = c * cn + sn * ce
    vc = -sn * cn + c * ce
    ur = u - uc
    vr = v - vc
    # rigid-body Coriolis C_RB(ν)ν
    f0 = m * (xg * r * r + v * r)
    f1 = -m * u * r
    f2 = -m * xg * r * u
    # added-mass Coriolis C_A(ν_r)ν_r
    a11 = ma[0, 0]
    side = ma[1, 1] * vr + ma[1, 2] * r
    f0 += side * r
    f1 -= a11 * ur * r
    f2 -= side * ur - a11 * ur * vr
    # linear damping on ν_r
    f0 -= dl[0, 0] * ur + dl[0, 1] * vr + dl[0, 2] * r
    f1 -= dl[1, 0] * ur + dl[1, 1] * vr + dl[1, 2] * r
    f2 -= dl[2, 0] * ur + dl[2, 1] * vr + dl[2, 2] * r
    # quadratic surge and cross-flow drag
    f0 -= xuu * abs(ur) * ur
    for k in range(sx.shape[0]):
        vl = vr + sx[k] * r
        q = sw[k] * abs(vl) * vl
        f1 -= q
        f2 -= sx[k] * q
    # M_A ν̇_c with ν̇_c = [r v_c, −r u_c, 0]
    d0 = r * vc
    d1 = -r * uc
    f0 += tau[0] + ma[0, 0] * d0 + ma[0, 1] * d1
    f1 += tau[1] + ma[1, 0] * d0 + ma[1, 1] * d1
    f2 += tau[2] + ma[2, 0] * d0 + ma[2, 1] * d1
    for i in range(3):
        out[3 + i] = minv[i, 0] * f0 + minv[i, 1] * f1 + minv[i, 2] * f2


@njit(cache=True, nogil=True)
def rk4_kernel(s, tau, cn, ce, dt, m, xg, ma, minv, dl, xuu, sx, sw, k, tmp):  # pragma: no cover
    """One classical Runge–Kutta step of :func:`derivative`, in place on ``s``."""
    derivative(s, tau, cn, ce, m, xg, ma, minv, dl, xuu, sx, sw, k[0])
    for i in range(6):
        tmp[i] = s[i] + 0.5 * dt * k[0, i]
    derivative(tmp, tau, cn, ce, m, xg, ma, minv, dl, xuu, sx, sw, k[1])
    for i in range(6):
        tmp[i] = s[i] + 0.5 * dt * k[1, i]
    derivative(tmp, tau, cn, ce, m, xg, ma, minv, dl, xuu, sx, sw, k[2])
    for i in range(6):
        tmp[i] = s[i] + dt * k[2, i]
    derivative(tmp, tau, cn, ce, m, xg, ma, minv, dl, xuu, sx, sw, k[3])
    for i in range(6):
        s[i] += dt / 6.0 * (k[0, i] + 2.0 * k[1, i] + 2.0 * k[2, i] + k[3, i])
