/* Phase arithmetic for the beamformer and the batch power kernel: an exact, vectorisable
 * remainder modulo 2 pi and a polynomial sine/cosine on [-pi, pi). */
#ifndef RIS_PHASE_H
#define RIS_PHASE_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "constants.h"

/* One binary for any x86-64 that uses AVX2 / AVX-512 where present (function multi-versioning);
 * the arithmetic, and so every result, is the same in each version. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define RIS_CLONES __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define RIS_CLONES
#endif

/* Cody-Waite split of pi / 2 (30-bit leading parts, so n * part is exact for |n| <= 2). */
#define RIS_HALF_PI_1 1.5707963276654482
#define RIS_HALF_PI_2 -8.705515692000731e-10
#define RIS_HALF_PI_3 -3.50343439808993e-19
#define RIS_INV_HALF_PI 0.6366197723675814
#define RIS_INV_TWO_PI 0.15915494309189535
#define RIS_QUOTIENT_BIAS 9.313225746154785e-10

/* fmod(x, TWO_PI) for 0 <= x < 2^24 (MOD_LIMIT), bit-identical to the C library's fmod and
 * numpy's mod, but vectorisable. The quotient estimate n = floor(x / 2pi + 2^-30) is never too
 * small (the product's rounding error is far below the bias) and at most one too large. The remainder
 * x - n 2pi is then a multiple of ulp(2pi) in (-2pi, 2pi), hence representable, and fma()
 * delivers it with one rounding, i.e. exactly; adding 2pi to a negative remainder is exact too. */
static inline __attribute__((always_inline)) double risModTwoPi(double x) {
    double n = floor(x * RIS_INV_TWO_PI + RIS_QUOTIENT_BIAS);
    double r = fma(-n, TWO_PI, x);
    return r < 0.0 ? r + TWO_PI : r;
}

/* sin and cos of phi in [-pi, pi) to about 1 ulp: quadrant reduction to |r| <= pi/4 and
 * Taylor polynomials of degree 15 / 16 (truncation error < 5e-17). Branch-free. */
static inline __attribute__((always_inline)) void risSinCos(double phi, double *s, double *c) {
    double n = floor(phi * RIS_INV_HALF_PI + 0.5);
    double r = ((phi - n * RIS_HALF_PI_1) - n * RIS_HALF_PI_2) - n * RIS_HALF_PI_3;
    double r2 = r * r;
    double sp = r + r * r2 * (-0.16666666666666666 + r2 * (0.008333333333333333
        + r2 * (-0.0001984126984126984 + r2 * (2.7557319223985893e-06
        + r2 * (-2.505210838544172e-08 + r2 * (1.6059043836821613e-10
        + r2 * -7.647163731819816e-13))))));
    double cp = 1.0 + r2 * (-0.5 + r2 * (0.041666666666666664 + r2 * (-0.001388888888888889
        + r2 * (2.48015873015873e-05 + r2 * (-2.755731922398589e-07
        + r2 * (2.08767569878681e-09 + r2 * (-1.1470745597729725e-11
        + r2 * 4.779477332387385e-14)))))));
    *s = n == 0.0 ? sp : n == 1.0 ? cp : n == -1.0 ? -cp : -sp;
    *c = n == 0.0 ? cp : n == 1.0 ? -sp : n == -1.0 ? sp : -cp;
}

/* LUT bin of each phase phi[0..n) in [-pi, pi) for L uniform bins, clamped to [0, L - 1]
 * (NaN -> 0), as int32: floor((phi + pi) L / (2 pi)), written to vectorise: the value is clamped
 * first, and truncating the clamped (non-negative) value is flooring it, without a floor. The
 * voltages or reflection coefficients are then read with plain scalar loads: vector gathers made
 * the look-up 2.5x slower on the machines measured, so the readers are not multi-versioned. */
static inline __attribute__((always_inline)) void risPhaseBins(const double *restrict phi,
                                                               size_t n, size_t L,
                                                               int32_t *restrict bins) {
    const double scale = (double)L / TWO_PI, last = (double)(L - 1);
    for (size_t i = 0; i < n; i++) {
        double x = (phi[i] + PI) * scale;
        x = x > 0.0 ? x : 0.0;
        x = x < last ? x : last;
        bins[i] = (int32_t)x;
    }
}

/* phases per block of bins (1 KiB of int32 on the stack) */
#define RIS_BIN_BLOCK 256

#endif
