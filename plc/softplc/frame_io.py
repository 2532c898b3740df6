"""Frames (:mod:`plc.frames`) into and out of a compiled instance's state arrays, each
way in one compiled call: a REAL is rounded to float32 on the way in, as item assignment
rounds it; a BOOL is set where its value is not 0."""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def put_frame(frame, F, iF, sF, B, iB, sB):
    """``F[iF] = float32(frame[sF])`` and ``B[iB] = frame[sB] != 0``."""
    for k in range(iF.size):
        F[iF[k]] = np.float32(frame[sF[k]])
    for k in range(iB.size):
        B[iB[k]] = frame[sB[k]] != 0.0


@numba.njit(cache=True)
def get_frame(out, F, iF, sF, B, iB, sB, K, iK, sK):
    """``out[sF] = F[iF]``, ``out[sB] = B[iB]`` and ``out[sK] = K[iK]``, as float64."""
    for k in range(iF.size):
        out[sF[k]] = F[iF[k]]
    for k in range(iB.size):
        out[sB[k]] = 1.0 if B[iB[k]] else 0.0
    for k in range(iK.size):
        out[sK[k]] = K[iK[k]]
