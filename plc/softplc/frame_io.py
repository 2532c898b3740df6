"""Frames (:mod:`plc.frames`) into and out of a compiled instance's state arrays, each
way in one compiled call: a REAL is rounded to float32 on the way in, as item assignment
rounds it; a BOOL is set where its value is not 0; an integer is rounded half to even, as
Python's ``round``, where that falls within its bounds."""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def put_frame(frame, F, iF, sF, B, iB, sB, K, iK, sK, lo, hi):
    """``F[iF] = float32(frame[sF])``, ``B[iB] = frame[sB] != 0`` and, in order,
    ``K[iK] = round(frame[sK])`` within ``lo..hi``. Returns the position in ``iK`` of the
    first integer not stored (out of its bounds, or NaN), or -1."""
    for k in range(iF.size):
        F[iF[k]] = np.float32(frame[sF[k]])
    for k in range(iB.size):
        B[iB[k]] = frame[sB[k]] != 0.0
    for k in range(iK.size):
        n = np.rint(frame[sK[k]])
        if not (n >= lo[k] and n <= hi[k]):
            return k
        K[iK[k]] = np.int64(n)
    return -1


@numba.njit(cache=True)
def get_frame(out, F, iF, sF, B, iB, sB, K, iK, sK):
    """``out[sF] = F[iF]``, ``out[sB] = B[iB]`` and ``out[sK] = K[iK]``, as float64."""
    for k in range(iF.size):
        out[sF[k]] = F[iF[k]]
    for k in range(iB.size):
        out[sB[k]] = 1.0 if B[iB[k]] else 0.0
    for k in range(iK.size):
        out[sK[k]] = K[iK[k]]
