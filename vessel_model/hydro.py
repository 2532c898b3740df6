"""Hydrodynamic tables of a hull (ShipX/VERES output reduced to surge, sway, yaw)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dpkit.yamlfile import ParameterError

DOFS = ("surge", "sway", "yaw")


@dataclass(frozen=True)
class HydroTables:
    """Frequency-domain hull data at zero speed, body axes at midship on the waterline.

    Attributes
    ----------
    lpp_m, beam_m, draught_m, mass_kg, rho_kg_m3, g_m_s2 : float
        Main particulars.
    cg_m : ndarray, shape (3,)
        Centre of gravity (x forward from midship, y, z up from keel) (m).
    freqs_rad_s : ndarray, shape (nw,)
        Wave frequencies (rad/s).
    headings_rad : ndarray, shape (nb,)
        Wave directions β (travel direction relative to the bow) (rad), evenly spaced from 0.
    rigid_body_mass : ndarray, shape (3, 3)
        M_RB about the table origin (kg, kg·m, kg·m²).
    added_mass, damping : ndarray, shape (3, 3, nw)
        A(ω) and total (potential plus viscous) B(ω).
    drift_qtf : ndarray, shape (3, nw, nb)
        Mean drift per wave amplitude squared (N/m², N·m/m²).
    motion_rao : ndarray, shape (3, nw, nb), complex
        First-order motion per wave amplitude (m/m, rad/m), as amp·exp(i·phase).
    """

    lpp_m: float
    beam_m: float
    draught_m: float
    mass_kg: float
    rho_kg_m3: float
    g_m_s2: float
    cg_m: np.ndarray
    freqs_rad_s: np.ndarray
    headings_rad: np.ndarray
    rigid_body_mass: np.ndarray
    added_mass: np.ndarray
    damping: np.ndarray
    drift_qtf: np.ndarray
    motion_rao: np.ndarray

    def added_mass_low_frequency(self) -> np.ndarray:
        """A at the lowest tabulated frequency, symmetrised (3×3)."""
        a = self.added_mass[:, :, 0]
        return 0.5 * (a + a.T)

    def damping_low_frequency(self) -> np.ndarray:
        """Linear damping B at the lowest tabulated frequency, symmetrised (3×3)."""
        b = self.damping[:, :, 0]
        return 0.5 * (b + b.T)


def load_hydro(path: str | Path) -> HydroTables:
    """Read a hydrodynamic table file (JSON, layout of ``psv_shipx_hydro.json``).

    Raises
    ------
    ParameterError
        If the file is missing, malformed, or its arrays have inconsistent shapes.
    """
    path = Path(path)
    try:
        d = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read hydrodynamic tables ({exc.strerror})") from None
    except UnicodeDecodeError as exc:
        raise ParameterError(f"{path}: not a JSON text file (byte {exc.start})") from None
    except json.JSONDecodeError as exc:
        raise ParameterError(f"{path}:{exc.lineno}: invalid JSON ({exc.msg})") from None
    try:
        main = d["main"]
        freqs = np.asarray(d["freqs_rad_s"], float)
        heads = np.asarray(d["headings_rad"], float)
        nw, nb = freqs.size, heads.size
        qtf = np.stack([np.asarray(d["drift_qtf"][k], float) for k in DOFS])
        rao = np.stack(
            [
                np.asarray(d["motion_rao"][k]["amp"], float)
                * np.exp(1j * np.asarray(d["motion_rao"][k]["phase"], float))
                for k in DOFS
            ]
        )
        tables = HydroTables(
            lpp_m=float(main["Lpp"]),
            beam_m=float(main["B"]),
            draught_m=float(main["T"]),
            mass_kg=float(main["m"]),
            rho_kg_m3=float(main["rho"]),
            g_m_s2=float(main["g"]),
            cg_m=np.asarray(main["CG"], float),
            freqs_rad_s=freqs,
            headings_rad=heads,
            rigid_body_mass=np.asarray(d["rigid_body_mass_3dof"], float),
            added_mass=np.asarray(d["added_mass_3dof"], float),
            damping=np.asarray(d["potential_damping_3dof"], float)
            + np.asarray(d["viscous_damping_3dof"], float),
            drift_qtf=qtf,
            motion_rao=rao,
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise ParameterError(f"{path}: malformed hydrodynamic tables ({exc!r})") from None
    shapes = {
        "rigid_body_mass_3dof": (tables.rigid_body_mass.shape, (3, 3)),
        "added_mass_3dof": (tables.added_mass.shape, (3, 3, nw)),
        "viscous_damping_3dof": (tables.damping.shape, (3, 3, nw)),
        "drift_qtf": (qtf.shape, (3, nw, nb)),
        "motion_rao": (rao.shape, (3, nw, nb)),
    }
    for key, (got, want) in shapes.items():
        if got != want:
            raise ParameterError(f"{path}: {key}: shape {got}, expected {want}")
    step = 2.0 * np.pi / nb
    if not np.allclose(heads, step * np.arange(nb), atol=1e-4):
        raise ParameterError(f"{path}: headings_rad must be evenly spaced from 0 over 360°")
    if np.any(np.diff(freqs) <= 0):
        raise ParameterError(f"{path}: freqs_rad_s must increase")
    return tables
