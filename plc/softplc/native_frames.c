/* Frames in and out of the state: frame_io.py's twins, in the scans' unit of a compiled
   backend's C library (native_codegen.py), and a scan between the two. Their arguments
   are bound once, in a dphil_frames (native.py's _Frames): a call passes one pointer. */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>

typedef struct {
    const int64_t *at;    /* slots in the state */
    const int64_t *slot;  /* slots in the frame */
    int64_t n;
} dphil_index;

typedef struct {
    double *frame_in, *frame_out; /* an input and an output frame */
    double *F;
    int64_t *K;
    bool *B;
    dphil_index put_F, put_B, put_K, get_F, get_B, get_K;
    const double *lo, *hi; /* the bounds of put_K's integers */
    int (*scan)(double *F, int64_t *K, bool *B, int64_t s); /* a PROGRAM body's dphil_scan_ */
    int64_t base;         /* its instance's slot */
    int64_t now;          /* the PLC time of the next scan (ms, masked to 32 bits) */
} dphil_frames;

int64_t dphil_put_frame(const dphil_frames *io) {
    const double *frame = io->frame_in;
    for (int64_t k = 0; k < io->put_F.n; k++)
        io->F[io->put_F.at[k]] = (double)(float)frame[io->put_F.slot[k]];
    for (int64_t k = 0; k < io->put_B.n; k++)
        io->B[io->put_B.at[k]] = frame[io->put_B.slot[k]] != 0.0;
    for (int64_t k = 0; k < io->put_K.n; k++) {
        double n = nearbyint(frame[io->put_K.slot[k]]); /* half to even, as Python's round */
        if (!(n >= io->lo[k] && n <= io->hi[k])) return k; /* NaN too: the caller's from here */
        io->K[io->put_K.at[k]] = (int64_t)n;
    }
    return -1;
}

void dphil_get_frame(const dphil_frames *io) {
    double *out = io->frame_out;
    for (int64_t k = 0; k < io->get_F.n; k++) out[io->get_F.slot[k]] = io->F[io->get_F.at[k]];
    for (int64_t k = 0; k < io->get_B.n; k++)
        out[io->get_B.slot[k]] = io->B[io->get_B.at[k]] ? 1.0 : 0.0;
    for (int64_t k = 0; k < io->get_K.n; k++)
        out[io->get_K.slot[k]] = (double)io->K[io->get_K.at[k]];
}

/* The input frame stored (where put), the registers reset for a scan at io->now (as
   compiled.py's CompiledInstance.scan resets them), the scan, the output frame read.
   Returns 0, the fault code that ended the scan (the outputs not read), or -1 - k where
   the k-th integer input was not stored (nothing scanned: the caller's from there). */
int64_t dphil_cycle(const dphil_frames *io, bool put) {
    if (put) {
        int64_t k = dphil_put_frame(io);
        if (k >= 0) return -1 - k;
    }
    int64_t *K = io->K;
    K[R_NOW] = io->now;
    K[R_OPS_BIN] = K[R_OPS_WORD] = K[R_OPS_FLOAT] = K[R_WORK] = 0;
    K[R_TICK] = DPHIL_TICK_WORK;
    K[R_SITE] = -1;
    if (io->F[R_WALL] != 0.0) io->F[R_START_S] = _wall_s();
    int code = io->scan(io->F, K, io->B, io->base);
    if (code) return code;
    dphil_get_frame(io);
    return 0;
}
