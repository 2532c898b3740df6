"""A vessel's windage (:mod:`vessel_model.wind` computes its loads), apart from the
kernels so that reading a vessel file loads no numba."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Windage:
    """Above-water geometry and Blendermann coefficients of one vessel.

    Attributes
    ----------
    frontal_area_m2, lateral_area_m2 : float
        Projected areas A_F and A_L (m²).
    lateral_centroid_m : float
        s_L, longitudinal centroid of A_L, forward of midship (m).
    length_overall_m : float
        L_oa (m).
    cd_t, cd_l_af_bow, cd_l_af_stern, delta : float
        Blendermann's transverse and longitudinal resistance coefficients and cross-force parameter.
    rho_air_kg_m3 : float
        Air density.
    """

    frontal_area_m2: float
    lateral_area_m2: float
    lateral_centroid_m: float
    length_overall_m: float
    cd_t: float
    cd_l_af_bow: float
    cd_l_af_stern: float
    delta: float
    rho_air_kg_m3: float

    def as_array(self) -> np.ndarray:
        """Pack the fields for :func:`wind_load_kernel`."""
        return np.array(
            [
                self.frontal_area_m2, self.lateral_area_m2, self.lateral_centroid_m,
                self.length_overall_m, self.cd_t, self.cd_l_af_bow, self.cd_l_af_stern,
                self.delta, self.rho_air_kg_m3,
            ]
        )  # fmt: skip
