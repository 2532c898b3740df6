"""The vessel's low-frequency mass and damping for the regulator's observer, from its file.

The observer models the vessel as M ν' = −D ν + ...; M and D are the diagonals of the
vessel model's M_RB + M_A(0) and D_L(0) (``vessel_model``), converted to the regulator's
units: t, t, t·m² and kN·s/m, kN·s/m, kN·m·s/rad. The parameter schema takes them from
here (``vessel:`` entries), so they are never copied by hand.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

QUANTITIES = ("lf_mass", "lf_damping")
"""What an entry of the schema may take from the vessel file."""


def vessel_diagonal(vessel: str, quantity: str) -> tuple[float, float, float]:
    """The surge, sway and yaw diagonal of ``quantity`` for ``vessel`` (a name or path).

    Raises
    ------
    ParameterError
        From reading the vessel file.
    """
    return _diagonals(vessel)[quantity]


@lru_cache(maxsize=8)
def _diagonals(vessel: str) -> dict[str, tuple[float, float, float]]:
    """Each of :data:`QUANTITIES` for ``vessel``, from one read of its file."""
    from vessel_model.params import read_vessel_file

    hull = read_vessel_file(vessel).hull
    matrices = {"lf_mass": hull.mass_matrix, "lf_damping": hull.linear_damping}
    return {q: tuple(float(x) / 1000.0 for x in np.diag(m)) for q, m in matrices.items()}
