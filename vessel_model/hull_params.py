"""The hull's parameters (:mod:`vessel_model.hull` integrates them), apart from its
kernels so that reading a vessel file loads no numba."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class HullParameters:
    """Hull matrices and nonlinear damping (SI).

    Attributes
    ----------
    rigid_body_mass, added_mass, linear_damping : ndarray, shape (3, 3)
        M_RB, M_A and D_L about the body origin.
    surge_quadratic_n_s2_m2 : float
        X_|u|u (N·s²/m²): X = −X_|u|u |u_r| u_r.
    strip_x_m, strip_weight : ndarray
        Cross-flow strips: centre x (m) and ½ρ·T·C_d·dx (kg/m) of each.
    """

    rigid_body_mass: np.ndarray
    added_mass: np.ndarray
    linear_damping: np.ndarray
    surge_quadratic_n_s2_m2: float
    strip_x_m: np.ndarray
    strip_weight: np.ndarray

    @property
    def mass_kg(self) -> float:
        """Rigid-body mass m."""
        return float(self.rigid_body_mass[0, 0])

    @property
    def x_g_m(self) -> float:
        """CG position forward of the origin."""
        return float(self.rigid_body_mass[1, 2] / self.rigid_body_mass[0, 0])

    @property
    def mass_matrix(self) -> np.ndarray:
        """M = M_RB + M_A."""
        return self.rigid_body_mass + self.added_mass


def crossflow_strips(
    lpp_m: float, draught_m: float, cd: float, rho_kg_m3: float, n_strips: int
) -> tuple[np.ndarray, np.ndarray]:
    """Strip centres (m) and weights ½ρ·T·C_d·dx (kg/m) over −Lpp/2..Lpp/2."""
    dx = lpp_m / n_strips
    x = -0.5 * lpp_m + dx * (np.arange(n_strips) + 0.5)
    return x, np.full(n_strips, 0.5 * rho_kg_m3 * draught_m * cd * dx)
