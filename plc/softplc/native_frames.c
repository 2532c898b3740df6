/* Frames in and out of the state: frame_io.py's twins, in the scans' unit of a compiled
   backend's C library (native_codegen.py). */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>

int64_t dphil_put_frame(const double *frame, double *F, const int64_t *iF, const int64_t *sF,
                        int64_t nF, bool *B, const int64_t *iB, const int64_t *sB, int64_t nB,
                        int64_t *K, const int64_t *iK, const int64_t *sK, const double *lo,
                        const double *hi, int64_t nK) {
    for (int64_t k = 0; k < nF; k++) F[iF[k]] = (double)(float)frame[sF[k]];
    for (int64_t k = 0; k < nB; k++) B[iB[k]] = frame[sB[k]] != 0.0;
    for (int64_t k = 0; k < nK; k++) {
        double n = nearbyint(frame[sK[k]]); /* half to even, as Python's round */
        if (!(n >= lo[k] && n <= hi[k])) return k; /* NaN too: the caller's from here */
        K[iK[k]] = (int64_t)n;
    }
    return -1;
}

void dphil_get_frame(double *out, const double *F, const int64_t *iF, const int64_t *sF,
                     int64_t nF, const bool *B, const int64_t *iB, const int64_t *sB, int64_t nB,
                     const int64_t *K, const int64_t *iK, const int64_t *sK, int64_t nK) {
    for (int64_t k = 0; k < nF; k++) out[sF[k]] = F[iF[k]];
    for (int64_t k = 0; k < nB; k++) out[sB[k]] = B[iB[k]] ? 1.0 : 0.0;
    for (int64_t k = 0; k < nK; k++) out[sK[k]] = (double)K[iK[k]];
}
