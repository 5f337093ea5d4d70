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
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "phase.h"  /* fmu_src/RISController: shared with the FMU beamformer */

#define RIS_EXPORT __attribute__((visibility("default")))
#define RIS_INLINE inline __attribute__((always_inline))
#define LANES 8

/* four doubles as one vector (GCC's vector extension; two SSE halves in the baseline clone) */
typedef double Lanes4 __attribute__((vector_size(4 * sizeof(double))));

/* unaligned moves between four doubles and a Lanes4 (macros: a function returning a vector
 * would change the baseline clone's ABI) */
#define LOAD4(v, p) memcpy(&(v), (p), sizeof(Lanes4))
#define STORE4(p, v) memcpy((p), &(v), sizeof(Lanes4))

/* The LANES partial sums added pairwise in a fixed order. */
static RIS_INLINE double sumLanes(const double *acc) {
    return ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
}

/* sum_c x_c with LANES independent partial sums (a fixed order, as multiplySum). */
static RIS_INLINE double plainSum(long C, const double *x) {
    Lanes4 acc0 = {0.0}, acc1 = {0.0}, v0, v1;
    double acc[LANES];
    long c = 0;
    for (; c + LANES <= C; c += LANES) {
        LOAD4(v0, x + c);
        LOAD4(v1, x + c + 4);
        acc0 += v0;
        acc1 += v1;
    }
    STORE4(acc, acc0);
    STORE4(acc + 4, acc1);
    for (; c < C; c++) {
        acc[c % LANES] += x[c];
    }
    return sumLanes(acc);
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

/* sum_c a_c g_c (complex) with LANES independent partial sums per part (a fixed order). Written
 * with vector types because GCC's own vectorisation of the lane arrays shuffled every load
 * (about 5x slower); lane j of (acc0, acc1) is partial sum j, so the result is the same. */
static RIS_INLINE void multiplySum(long C, const double *a_re, const double *a_im,
                                   const double *g_re, const double *g_im, double *s_re,
                                   double *s_im) {
    Lanes4 re[2] = {{0.0}, {0.0}}, im[2] = {{0.0}, {0.0}}, ar, ai, gr, gi;
    double acc_re[LANES], acc_im[LANES];
    long c = 0, h;
    for (; c + LANES <= C; c += LANES) {
        for (h = 0; h < 2; h++) {
            LOAD4(ar, a_re + c + 4 * h);
            LOAD4(ai, a_im + c + 4 * h);
            LOAD4(gr, g_re + c + 4 * h);
            LOAD4(gi, g_im + c + 4 * h);
            re[h] += ar * gr - ai * gi;
            im[h] += ar * gi + ai * gr;
        }
    }
    STORE4(acc_re, re[0]);
    STORE4(acc_re + 4, re[1]);
    STORE4(acc_im, im[0]);
    STORE4(acc_im + 4, im[1]);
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

/* Reflection coefficients by voltage: an open-addressing table of the L voltages of a LUT,
 * keyed by their bits (an exact match, so a voltage's Gamma is the one the caller computed for
 * it), with 2^bits slots of indices into the voltages, -1 where empty. */
typedef struct {
    int32_t *slot;
    int shift;
    uint64_t mask;
} VoltageTable;

static RIS_INLINE uint64_t voltageHash(uint64_t key, int shift) {
    return (key * 0x9E3779B97F4A7C15ULL) >> shift;
}

/* The slot of the voltage *v: the one holding it, or the empty one where it would go. */
static RIS_INLINE uint64_t voltageSlot(const VoltageTable *t, const double *voltages,
                                      const double *v) {
    uint64_t key, h;
    memcpy(&key, v, sizeof key);
    for (h = voltageHash(key, t->shift); t->slot[h] >= 0; h = (h + 1) & t->mask) {
        if (memcmp(voltages + t->slot[h], v, sizeof(double)) == 0) {
            break;
        }
    }
    return h;
}

static int voltageTableInit(VoltageTable *t, long L, const double *voltages) {
    int bits = 1;
    long i;
    while ((1L << bits) < 2 * L) {
        bits++;
    }
    t->shift = 64 - bits;
    t->mask = (1ULL << bits) - 1;
    t->slot = malloc(sizeof(int32_t) << bits);
    if (!t->slot) {
        return -1;
    }
    memset(t->slot, 0xff, sizeof(int32_t) << bits);
    for (i = 0; i < L; i++) {
        uint64_t h = voltageSlot(t, voltages, voltages + i);
        if (t->slot[h] < 0) {       /* a repeated voltage: the first entry stands */
            t->slot[h] = (int32_t)i;
        }
    }
    return 0;
}

/* g_c = Gamma(v_c) for the C voltages v; the number of voltages not in the table (their g is
 * left as it was). */
static long voltageReflection(const VoltageTable *t, long C, const double *v,
                              const double *voltages, const double *gamma_re,
                              const double *gamma_im, double *g_re, double *g_im) {
    long c, missing = 0;
    for (c = 0; c < C; c++) {
        int32_t j = t->slot[voltageSlot(t, voltages, v + c)];
        if (j < 0) {
            missing++;
        } else {
            g_re[c] = gamma_re[j];
            g_im[c] = gamma_im[j];
        }
    }
    return missing;
}

/* out[k] = sum_c a_kc g_kc for K steps whose RIS voltages are given, as a master receives them
 * from the controller: step k applies the C voltages at rows + index[k] stride, g = Gamma(V)
 * of the LUT's voltages (the L voltages with their gamma_re, gamma_im), squared for the paper's
 * power model. A row equal to the previous step's keeps its g. a_re, a_im are row-major
 * (K, C); work holds 2 C doubles. Returns 0; the number of voltages that are
 * not in the table (the sums are then incomplete: the caller computes Gamma itself); or -1
 * when out of memory. */
RIS_CLONES RIS_EXPORT long risVoltageFieldSums(
    long K, long C, const double *a_re, const double *a_im, const double *rows, long stride,
    const long *index, int squared, long L, const double *voltages, const double *gamma_re,
    const double *gamma_im, double *work, double *out_re, double *out_im) {
    double *g_re = work, *g_im = work + C;
    const double *previous = NULL;
    VoltageTable table;
    long k, missing = 0;
    if (voltageTableInit(&table, L, voltages)) {
        return -1;
    }
    for (k = 0; k < K && missing == 0; k++) {
        const double *v = rows + index[k] * stride;
        if (!previous || (v != previous && memcmp(v, previous, (size_t)C * sizeof(double)))) {
            missing = voltageReflection(&table, C, v, voltages, gamma_re, gamma_im, g_re, g_im);
            if (squared) {
                square(C, g_re, g_im);
            }
            previous = v;
        }
        multiplySum(C, a_re + k * C, a_im + k * C, g_re, g_im, out_re + k, out_im + k);
    }
    free(table.slot);
    return missing;
}

static RIS_INLINE uint64_t bitsOf(double x) {
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    return b;
}

static RIS_INLINE double ofBits(uint64_t b) {
    double x;
    memcpy(&x, &b, sizeof x);
    return x;
}

/* sin and cos of any |x| below SINCOS_LIMIT (2^23 pi / 2): reduction by the nearest multiple n
 * of pi / 2 (Cody-Waite, n times the leading part exact), the Taylor polynomials of phase.h's
 * risSinCos evaluated with fused multiply-adds in Estrin's order (short dependency chains), and
 * the quadrant n mod 4 from n's bits (a swap and two sign flips instead of chains of selects).
 * fma() is exact in every clone, so each clone gives the same bits; within 2 ulp of the C
 * library's sin and cos (tests/cosim/test_batch.py). */
static RIS_INLINE void sinCos(double x, double *s, double *c) {
    double n = floor(x * RIS_INV_HALF_PI + 0.5);
    double r = fma(-n, RIS_HALF_PI_3, fma(-n, RIS_HALF_PI_2, fma(-n, RIS_HALF_PI_1, x)));
    double r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
    double s01 = fma(0.008333333333333333, r2, -0.16666666666666666);
    double s23 = fma(2.7557319223985893e-06, r2, -0.0001984126984126984);
    double s45 = fma(1.6059043836821613e-10, r2, -2.505210838544172e-08);
    double sp = fma(r8, fma(-7.647163731819816e-13, r4, s45), fma(r4, s23, s01));
    double c01 = fma(0.041666666666666664, r2, -0.5);
    double c23 = fma(2.48015873015873e-05, r2, -0.001388888888888889);
    double c45 = fma(2.08767569878681e-09, r2, -2.755731922398589e-07);
    double c67 = fma(4.779477332387385e-14, r2, -1.1470745597729725e-11);
    double cp = fma(r8, fma(r4, c67, c45), fma(r4, c23, c01));
    uint64_t q = bitsOf(n + 0x1.8p52);     /* n's two's complement in the low bits */
    double s0, c0;
    sp = fma(r * r2, sp, r);
    cp = fma(r2, cp, 1.0);
    s0 = (q & 1) ? cp : sp;
    c0 = (q & 1) ? sp : cp;
    *s = ofBits(bitsOf(s0) ^ ((q & 2) << 62));
    *c = ofBits(bitsOf(c0) ^ (((q + 1) & 2) << 62));
}

/* The terms of one position (px, py, pz) into wk, dk (see risChannelTerms). */
static RIS_INLINE void positionTerms(long C, const double *restrict cx, const double *restrict cy,
                                     const double *restrict cz,
                                     const double *restrict inv_dt,
                                     const double *restrict gt_cos2,
                                     const double *restrict sin_t, const double normal[3],
                                     const double scales[3], double px, double py, double pz,
                                     int squared, double *restrict wk, double *restrict dk) {
    const double nx = normal[0], ny = normal[1], nz = normal[2];
    const double x_scale = scales[0], sigma_scale = scales[1], g_r_dipole = scales[2];
    long c;
    for (c = 0; c < C; c++) {
        double dx = px - cx[c], dy = py - cy[c], dz = pz - cz[c];
        double d = sqrt(dx * dx + dy * dy + dz * dz), inv_d = 1.0 / d;
        double cos_rx = dz * inv_d, sin2_rx = 1.0 - cos_rx * cos_rx;
        double cos_n = fabs(dx * nx + dy * ny + dz * nz) * inv_d;
        double sin2_n = 1.0 - cos_n * cos_n, sin_r = sqrt(sin2_n > 0.0 ? sin2_n : 0.0);
        double x = x_scale * (sin_r - sin_t[c]), s, unused, cd, num, den, gain, inv_len;
        sinCos(PI / 2 * cos_rx, &unused, &cd);
        sinCos(x, &s, &unused);
        /* G_r sinc^2 = g_r_dipole cos^2(pi/2 cos theta_r) sin^2 x / (sin^2 theta_r x^2): one
           division (sinc(0) = 1; G_r = 0 along the dipole's axis, as in Channel.terms) */
        num = cd * cd * (x == 0.0 ? 1.0 : s * s);
        den = sin2_rx * (x == 0.0 ? 1.0 : x * x);
        gain = den > 0.0 ? gt_cos2[c] * (g_r_dipole * sigma_scale) * (num / den) : 0.0;
        inv_len = inv_d * inv_dt[c];
        wk[c] = squared ? gain * (inv_len * inv_len) : sqrt(gain) * inv_len;
        dk[c] = d;
    }
}

/* Per-cell channel terms of the true UE positions p (K, 3), as plant/backscatter.py's
 * Channel.terms computes them: w = sqrt(G_t G_r sigma) / (|r^t| |r^r|) (``squared`` 0, coherent)
 * or G_t G_r sigma / (|r^t| |r^r|)^2 (``squared`` 1, paper) and the distance |p - c|, row-major
 * (K, C), each left out where NULL; with a_re non-NULL also the phasor
 * w exp(-j k (|r^t| + |r^r|)), k = k0 (coherent) or 2 k0 (paper), for the varactor sums. The
 * BS side (gt_cos2 = G_t cos^2 theta_t, sin_t, dt = |r^t|) comes from the caller; normal is
 * the RIS normal; scales = (k0 D / 2, 4 pi D^4 / lambda^2, the dipole's gain constant).
 * Returns 0, or -1 when out of memory. */
RIS_CLONES RIS_EXPORT int risChannelTerms(
    long K, long C, const double *cx, const double *cy, const double *cz, const double *dt,
    const double *gt_cos2, const double *sin_t, const double *normal, const double *scales,
    double k0, const double *p, int squared, double *w, double *dist, double *a_re,
    double *a_im) {
    const double k = squared ? 2.0 * k0 : k0;
    /* 1 / |r^t| per cell, then one row of w and dist for callers that keep only the phasors */
    double *scratch = malloc((size_t)(C > 0 ? 3 * C : 1) * sizeof(double));
    double *inv_dt = scratch, *row_w = scratch + C, *row_d = scratch + 2 * C;
    long i, c;
    if (!scratch) {
        return -1;
    }
    for (c = 0; c < C; c++) {
        inv_dt[c] = 1.0 / dt[c];
    }
    for (i = 0; i < K; i++) {
        double *wk = w ? w + i * C : row_w, *dk = dist ? dist + i * C : row_d;
        positionTerms(C, cx, cy, cz, inv_dt, gt_cos2, sin_t, normal, scales, p[3 * i],
                      p[3 * i + 1], p[3 * i + 2], squared, wk, dk);
        if (a_re) {
            double *re = a_re + i * C, *im = a_im + i * C;
            for (c = 0; c < C; c++) {
                double ps, pc;
                sinCos(k * (dt[c] + dk[c]), &ps, &pc);
                re[c] = wk[c] * pc;
                im[c] = -wk[c] * ps;
            }
        }
    }
    free(scratch);
    return 0;
}

/* out[s, k] = sum_c a_kc g_skc under ideal reflection, for S series of positions r[s, k]: with
 * a = w exp(-j k path) and g = exp(j k0 (|r^t| + |r - c|)) (squared for the paper model) the
 * BS distance cancels and a g = w exp(j k (|r - c| - |p - c|)), k = k0 or 2 k0: one distance and
 * one sine-cosine per cell, of the small angle of the prediction error (more accurate than
 * wrapping k0 (|r^t| + |r - c|) first; the two differ by about 1e-12 rad per cell). w and dist
 * (K, C) from risChannelTerms; a setting held from the previous step keeps its distances; work
 * holds (S + 2) C doubles. */
RIS_CLONES RIS_EXPORT void risBatchIdealSums(
    long K, long C, long S, const double *cx, const double *cy, const double *cz, double k,
    const double *r, const double *w, const double *dist, double *work, double *out_re,
    double *out_im) {
    double *g_re = work + S * C, *g_im = g_re + C;
    long i, s, c;
    for (i = 0; i < K; i++) {
        const double *wk = w + i * C, *pk = dist + i * C;
        for (s = 0; s < S; s++) {
            const double *rk = r + 3 * (s * K + i);
            double *d = work + s * C;
            if (i == 0 || rk[0] != rk[-3] || rk[1] != rk[-2] || rk[2] != rk[-1]) {
                for (c = 0; c < C; c++) {
                    double dx = rk[0] - cx[c], dy = rk[1] - cy[c], dz = rk[2] - cz[c];
                    d[c] = sqrt(dx * dx + dy * dy + dz * dz);
                }
            }
            for (c = 0; c < C; c++) {
                double sn, cs;
                sinCos(k * (d[c] - pk[c]), &sn, &cs);
                g_re[c] = wk[c] * cs;
                g_im[c] = wk[c] * sn;
            }
            out_re[s * K + i] = plainSum(C, g_re);
            out_im[s * K + i] = plainSum(C, g_im);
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

/* The ideal sums' sine and cosine over arrays, for tests: (s[i], c[i]) = (sin, cos)(x[i]). */
RIS_CLONES RIS_EXPORT void risSinCosArrays(long n, const double *x, double *s, double *c) {
    long i;
    for (i = 0; i < n; i++) {
        sinCos(x[i], &s[i], &c[i]);
    }
}
