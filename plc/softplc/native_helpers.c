/* The helpers of the compiled backend's C code: the twins of numba_helpers.py, operation
   for operation, so that the C and numba code of one project compute the same bits and
   raise at the same sites. A fault writes its site (and a failed access its indices) into
   the scan registers of K, then unwinds to the scan's entry with the code of the exception
   the Python backend raises there (see native.py's FAULTS). Compiled with -fwrapv: int64
   arithmetic wraps as numba's does. */
#include <math.h>
#include <setjmp.h>
#include <stdbool.h>
#include <stdint.h>
#include <string.h>
#include <time.h>

#define R_NOW 0
#define R_OPS_BIN 1
#define R_OPS_WORD 2
#define R_OPS_FLOAT 3
#define R_TICK 4
#define R_WORK 5
#define R_SITE 6
#define R_INDEX 7
#define R_LIMIT_MS 0
#define R_COST_BIN 1
#define R_COST_WORD 2
#define R_COST_FLOAT 3
#define R_WALL 4
#define R_START_S 5

enum {
    E_FLOAT_DIV = 1,  /* ZeroDivisionError: float division by zero */
    E_DIV,            /* ZeroDivisionError: division by zero */
    E_INT_DIV,        /* ZeroDivisionError: integer division or modulo by zero */
    E_INT_MOD,        /* ZeroDivisionError: integer modulo by zero */
    E_DOMAIN,         /* ValueError: math domain error */
    E_RANGE,          /* OverflowError: math range error */
    E_NAN_INT,        /* ValueError: cannot convert float NaN to integer */
    E_INF_INT,        /* OverflowError: cannot convert float infinity to integer */
    E_SHIFT,          /* ValueError: negative shift count */
    E_STEP,           /* ValueError: range() arg 3 must not be zero */
    E_FOR_RANGE,      /* OverflowError: FOR range beyond 64 bits */
    E_INDEX,          /* IndexError: index out of bounds */
    E_WATCHDOG,       /* ScanWatchdogError */
};

extern __thread jmp_buf dphil_unwind; /* defined by the scans' unit (native_codegen.py) */

static void _raise(int64_t *K, int64_t site, int code) {
    K[R_SITE] = site;
    longjmp(dphil_unwind, code);
}

typedef struct { int64_t start, stop, step, len; } dphil_range;

static inline dphil_range _range(int64_t start, int64_t stop, int64_t step) {
    /* Python's range: len is the count of start + i*step strictly before stop */
    dphil_range r = {start, stop, step, 0};
    if (step > 0 && start < stop)
        r.len = (int64_t)(((uint64_t)stop - (uint64_t)start - 1u) / (uint64_t)step + 1u);
    else if (step < 0 && start > stop)
        r.len = (int64_t)(((uint64_t)start - (uint64_t)stop - 1u) / (0u - (uint64_t)step) + 1u);
    return r;
}

static inline double _r32(double x) { return (double)(float)x; }
static inline double _r32i(int64_t x) { return (double)(float)x; }

static inline int64_t _iabs(int64_t a) { return a < 0 ? (int64_t)(0u - (uint64_t)a) : a; }

static inline int64_t _floordiv(int64_t a, int64_t b) {
    /* Python's a // b for b != 0 (b == -1 spelled out: INT64_MIN / -1 traps in C) */
    if (b == -1) return (int64_t)(0u - (uint64_t)a);
    int64_t q = a / b;
    if ((a % b != 0) && ((a < 0) != (b < 0))) q -= 1;
    return q;
}

static inline int64_t _floormod(int64_t a, int64_t b) {
    if (b == -1) return 0;
    int64_t r = a % b;
    if (r != 0 && ((r < 0) != (b < 0))) r += b;
    return r;
}

static inline double _fdiv(int64_t *K, int64_t site, double a, double b) {
    if (b == 0.0) _raise(K, site, E_FLOAT_DIV);
    return a / b;
}

static inline int64_t _trunc_div(int64_t a, int64_t b) {
    int64_t q = _floordiv(_iabs(a), _iabs(b));
    return ((a < 0) != (b < 0)) ? (int64_t)(0u - (uint64_t)q) : q;
}

static inline int64_t _idivs(int64_t *K, int64_t site, int64_t a, int64_t b) {
    if (b == 0) _raise(K, site, E_DIV);
    return _trunc_div(a, b);
}

static inline int64_t _idiv(int64_t *K, int64_t site, int64_t a, int64_t b) {
    if (b == 0) _raise(K, site, E_INT_DIV);
    return _trunc_div(a, b);
}

static inline int64_t _imod(int64_t *K, int64_t site, int64_t a, int64_t b) {
    if (b == 0) _raise(K, site, E_INT_MOD);
    int64_t r = _floormod(a, b);
    return (r != 0 && ((a < 0) != (b < 0))) ? r - b : r;
}

static inline double _domain(int64_t *K, int64_t site, double r, double x, bool can_overflow) {
    if (isnan(r) && !isnan(x)) _raise(K, site, E_DOMAIN);
    if (isinf(r) && isfinite(x)) _raise(K, site, can_overflow ? E_RANGE : E_DOMAIN);
    return r;
}

static double _math(int64_t *K, int64_t site, int64_t fn, double x) {
    double r;
    switch (fn) {
    case 0: r = sqrt(x); break;
    case 1: r = log(x); break;
    case 2: r = log10(x); break;
    case 3: r = exp(x); break;
    case 4: r = sin(x); break;
    case 5: r = cos(x); break;
    case 6: r = tan(x); break;
    case 7: r = asin(x); break;
    case 8: r = acos(x); break;
    default: r = atan(x); break;
    }
    return _domain(K, site, r, x, fn == 3);
}

static double _pow(int64_t *K, int64_t site, double a, double b) {
    double r = pow(a, b);
    if (isfinite(a) && isfinite(b)) {
        if (isnan(r)) _raise(K, site, E_DOMAIN);
        if (isinf(r)) _raise(K, site, a == 0.0 ? E_DOMAIN : E_RANGE);
    }
    return r;
}

static int64_t _modular(int64_t *K, int64_t site, double r) {
    const double two63 = 9223372036854775808.0, two64 = 18446744073709551616.0;
    if (isnan(r)) _raise(K, site, E_NAN_INT);
    if (isinf(r)) _raise(K, site, E_INF_INT);
    if (-two63 <= r && r < two63) return (int64_t)r;
    double m = fmod(r, two64);
    if (m >= two63) m -= two64;
    else if (m < -two63) m += two64;
    return (int64_t)m;
}

static inline int64_t _round(int64_t *K, int64_t site, double x) { return _modular(K, site, rint(x)); }
static inline int64_t _trunc(int64_t *K, int64_t site, double x) { return _modular(K, site, trunc(x)); }

static inline int64_t _shl(int64_t *K, int64_t site, int64_t a, int64_t n) {
    if (n < 0) _raise(K, site, E_SHIFT);
    return n < 64 ? (int64_t)((uint64_t)a << n) : 0;
}

static inline int64_t _shr(int64_t *K, int64_t site, int64_t a, int64_t n) {
    if (n < 0) _raise(K, site, E_SHIFT);
    if (n < 64) return a >> n;
    return a < 0 ? -1 : 0;
}

static inline int64_t _step(int64_t *K, int64_t site, int64_t step) {
    if (step == 0) _raise(K, site, E_STEP);
    return step;
}

static void _forck(int64_t *K, int64_t site, int64_t start, int64_t stop, int64_t step) {
    const uint64_t top = 9223372036854775808u;
    bool over;
    uint64_t size;
    if (step > 0) {
        over = stop == INT64_MAX;
        size = (uint64_t)step;
    } else {
        over = stop == INT64_MIN;
        size = 0u - (uint64_t)step;
    }
    if (!over) {
        int64_t end = step > 0 ? stop + 1 : stop - 1;
        uint64_t span = end >= start ? (uint64_t)end - (uint64_t)start
                                     : (uint64_t)start - (uint64_t)end;
        over = span >= top - size;
    }
    if (over) _raise(K, site, E_FOR_RANGE);
}

static inline double _pmin_d(double a, double b) { return a > b ? b : a; }
static inline double _pmax_d(double a, double b) { return a < b ? b : a; }
static inline int64_t _pmin_i(int64_t a, int64_t b) { return a > b ? b : a; }
static inline int64_t _pmax_i(int64_t a, int64_t b) { return a < b ? b : a; }

static inline bool _oob(int64_t *K, int64_t site, int64_t i, int64_t lo, int64_t hi, int dim) {
    K[R_INDEX + dim] = i;
    if (!(lo <= i && i <= hi)) {
        K[R_SITE] = site;
        return true;
    }
    return false;
}

static inline int64_t _ix1(int64_t *K, int64_t site, int64_t i, int64_t lo, int64_t hi, int64_t s) {
    if (_oob(K, site, i, lo, hi, 0)) _raise(K, site, E_INDEX);
    return (i - lo) * s;
}

static inline int64_t _ix2(int64_t *K, int64_t site, int64_t i, int64_t lo, int64_t hi, int64_t s,
                           int64_t j, int64_t lo2, int64_t hi2, int64_t s2) {
    bool bad = _oob(K, site, i, lo, hi, 0);
    if (_oob(K, site, j, lo2, hi2, 1) || bad) _raise(K, site, E_INDEX);
    return (i - lo) * s + (j - lo2) * s2;
}

static inline int64_t _ix3(int64_t *K, int64_t site, int64_t i, int64_t lo, int64_t hi, int64_t s,
                           int64_t j, int64_t lo2, int64_t hi2, int64_t s2,
                           int64_t k, int64_t lo3, int64_t hi3, int64_t s3) {
    bool bad = _oob(K, site, i, lo, hi, 0);
    bad = _oob(K, site, j, lo2, hi2, 1) || bad;
    if (_oob(K, site, k, lo3, hi3, 2) || bad) _raise(K, site, E_INDEX);
    return (i - lo) * s + (j - lo2) * s2 + (k - lo3) * s3;
}

static inline void _copy(double *F, int64_t *K, bool *B, int64_t dst, int64_t src, int64_t n) {
    memmove(F + dst, F + src, (size_t)n * sizeof *F);
    memmove(K + dst, K + src, (size_t)n * sizeof *K);
    memmove(B + dst, B + src, (size_t)n * sizeof *B);
}

static double _wall_s(void) {
    /* time.perf_counter's clock on Linux */
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void _tick(double *F, int64_t *K, int64_t work, int64_t site) {
    K[R_TICK] -= work;
    if (K[R_TICK] >= 0) return;
    K[R_WORK] += DPHIL_TICK_WORK - K[R_TICK];
    K[R_TICK] = DPHIL_TICK_WORK;
    double spent_ms;
    if (F[R_WALL] != 0.0) {
        spent_ms = (_wall_s() - F[R_START_S]) * 1000.0;
    } else {
        double ops_us = K[R_OPS_BIN] * F[R_COST_BIN] + K[R_OPS_WORD] * F[R_COST_WORD];
        ops_us += K[R_OPS_FLOAT] * F[R_COST_FLOAT];
        double work_us = K[R_WORK] * F[R_COST_WORD];
        spent_ms = (ops_us < work_us ? work_us : ops_us) / 1000.0;
    }
    if (spent_ms > F[R_LIMIT_MS]) _raise(K, site, E_WATCHDOG);
}
