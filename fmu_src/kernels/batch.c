/* Batch power kernel of the vectorised study engine (cosim/engines/batch.py).
 *
 * For each step k it sums, over the RIS cells c, a_kc g_kc where g is the reflection of the
 * setting computed for the position r_k: g = exp(j phi) (ideal reflection) or Gamma of the LUT
 * bin of phi (varactor), squared for the paper's power model, with phi the beamformer phase
 * mod(k0 (|r_tx - c| + |r_k - c|) + pi, 2 pi) - pi evaluated in the reference's order. The
 * per-step, per-cell channel term a_kc of the true UE position is precomputed by the caller.
 * Built with function multi-versioning, so one binary runs on any x86-64 and uses AVX2 / AVX-512
 * where present; -ffp-contract=off keeps the phases bit-identical to the reference. */
#include <math.h>
#include <stddef.h>

#include "phase.h"  /* fmu_src/RISController: shared with the FMU beamformer */

#define RIS_EXPORT __attribute__((visibility("default")))
#define RIS_INLINE inline __attribute__((always_inline))
#define LANES 8

/* The LANES partial sums added pairwise in a fixed order. */
static RIS_INLINE double sumLanes(const double *acc) {
    return ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
}

/* Beamformer phases of every cell for the position (rx, ry, rz), as the reference computes them. */
static RIS_INLINE void cellPhases(long C, const double *cx, const double *cy, const double *cz,
                       const double *dt, double k0, double rx, double ry, double rz, double *phi) {
    long c;
    for (c = 0; c < C; c++) {
        double dx = rx - cx[c], dy = ry - cy[c], dz = rz - cz[c];
        double d = sqrt(dx * dx + dy * dy + dz * dz);
        phi[c] = risModTwoPi(k0 * (dt[c] + d) + PI) - PI;
    }
}

static RIS_INLINE void idealReflection(long C, const double *phi, double *g_re, double *g_im) {
    long c;
    for (c = 0; c < C; c++) {
        risSinCos(phi[c], &g_im[c], &g_re[c]);
    }
}

/* scalar loads on purpose: not inlined into the multi-versioned caller (phase.h) */
static __attribute__((noinline)) void gatherGamma(long n, const int32_t *bins,
                                                  const double *gamma_re, const double *gamma_im,
                                                  double *g_re, double *g_im) {
    long c;
    for (c = 0; c < n; c++) {
        g_re[c] = gamma_re[bins[c]];
        g_im[c] = gamma_im[bins[c]];
    }
}

static RIS_INLINE void lutReflection(long C, const double *phi, long L, const double *gamma_re,
                          const double *gamma_im, double *g_re, double *g_im) {
    int32_t bins[RIS_BIN_BLOCK];
    long start;
    for (start = 0; start < C; start += RIS_BIN_BLOCK) {
        long n = C - start < RIS_BIN_BLOCK ? C - start : RIS_BIN_BLOCK;
        risPhaseBins(phi + start, (size_t)n, (size_t)L, bins);
        gatherGamma(n, bins, gamma_re, gamma_im, g_re + start, g_im + start);
    }
}

static RIS_INLINE void square(long C, double *g_re, double *g_im) {
    long c;
    for (c = 0; c < C; c++) {
        double t = g_re[c] * g_re[c] - g_im[c] * g_im[c];
        g_im[c] = 2.0 * g_re[c] * g_im[c];
        g_re[c] = t;
    }
}

/* sum_c a_c g_c (complex) with LANES independent partial sums per part (a fixed, vectorisable
 * order). */
static RIS_INLINE void multiplySum(long C, const double *a_re, const double *a_im,
                                   const double *g_re, const double *g_im, double *s_re,
                                   double *s_im) {
    double acc_re[LANES] = {0.0}, acc_im[LANES] = {0.0};
    long c = 0, j;
    for (; c + LANES <= C; c += LANES) {
        for (j = 0; j < LANES; j++) {
            acc_re[j] += a_re[c + j] * g_re[c + j] - a_im[c + j] * g_im[c + j];
            acc_im[j] += a_re[c + j] * g_im[c + j] + a_im[c + j] * g_re[c + j];
        }
    }
    for (; c < C; c++) {
        acc_re[c % LANES] += a_re[c] * g_re[c] - a_im[c] * g_im[c];
        acc_im[c % LANES] += a_re[c] * g_im[c] + a_im[c] * g_re[c];
    }
    *s_re = sumLanes(acc_re);
    *s_im = sumLanes(acc_im);
}

/* out[s, k] = sum_c a_kc g_skc for S series of positions r[s, k] (see the file comment). The row
 * a_k. stays in cache while all series use it; a series whose position did not change since the
 * previous step (a held setting, e.g. naive) keeps its g and costs only the sum. Arrays are
 * row-major: r (S, K, 3), a_re, a_im (K, C), out_re, out_im (S, K); cx, cy, cz, dt (C,);
 * gamma_re, gamma_im (L,) or NULL for ideal reflection; work holds (1 + 2 S) C doubles. */
RIS_CLONES RIS_EXPORT void risBatchFieldSums(
    long K, long C, long S, const double *cx, const double *cy, const double *cz,
    const double *dt, double k0, const double *r, const double *a_re, const double *a_im,
    int squared, long L, const double *gamma_re, const double *gamma_im, double *work,
    double *out_re, double *out_im) {
    double *phi = work;
    long k, s;
    for (k = 0; k < K; k++) {
        for (s = 0; s < S; s++) {
            const double *rk = r + 3 * (s * K + k);
            double *g_re = work + (1 + 2 * s) * C, *g_im = g_re + C;
            if (k == 0 || rk[0] != rk[-3] || rk[1] != rk[-2] || rk[2] != rk[-1]) {
                cellPhases(C, cx, cy, cz, dt, k0, rk[0], rk[1], rk[2], phi);
                if (gamma_re) {
                    lutReflection(C, phi, L, gamma_re, gamma_im, g_re, g_im);
                } else {
                    idealReflection(C, phi, g_re, g_im);
                }
                if (squared) {
                    square(C, g_re, g_im);
                }
            }
            multiplySum(C, a_re + k * C, a_im + k * C, g_re, g_im, out_re + s * K + k,
                        out_im + s * K + k);
        }
    }
}

/* The phase primitives over arrays, for tests: wrap[i] = mod(x[i] + pi, 2 pi) - pi and
 * (s[i], c[i]) = (sin, cos)(wrap[i]). */
RIS_CLONES RIS_EXPORT void risPhaseArrays(long n, const double *x, double *wrap, double *s,
                                          double *c) {
    long i;
    for (i = 0; i < n; i++) {
        wrap[i] = risModTwoPi(x[i] + PI) - PI;
        risSinCos(wrap[i], &s[i], &c[i]);
    }
}
