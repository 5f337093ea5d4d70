/* Long-run check of the Kalman modes' numerics, on the FMU's own sources (not through FMI):
   kf-cv, kf-ca, imm and adaptive each filter a random-walk UE for `steps` control steps of 1 ms
   with a fix every 100 steps, at sigma_n = 0.01, 1 and 100 m. After every fix each covariance
   must be finite, symmetric to 1e-12 relative and positive definite (a Cholesky factorisation
   with positive pivots); at every step r_hat and r_hat_std must be finite and r_hat_std > 0.
   Usage: kalman_soak [steps]   (default 10^7 per mode and noise level) */

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "predictor.h"

#define FIX_EVERY 100
#define T_STEP 1e-3
#define SYMMETRY_TOLERANCE 1e-12

static uint64_t rngState = 0x9E3779B97F4A7C15u;

static double uniform(void) {   /* xorshift64*, in (0, 1) */
    rngState ^= rngState >> 12;
    rngState ^= rngState << 25;
    rngState ^= rngState >> 27;
    return ((rngState * 0x2545F4914F6CDD1Du) >> 11) * 0x1.0p-53 + 0x1.0p-54;
}

static double gaussian(void) {
    return sqrt(-2.0 * log(uniform())) * cos(6.283185307179586 * uniform());
}

/* a symmetric positive definite n x n matrix (row stride n): the worst relative asymmetry, or
   -1 when it is not finite or a Cholesky pivot is not positive */
static double checkCovariance(const double *P, int n) {
    double L[81] = {0.0}, scale = 0.0, asym = 0.0;
    for (int i = 0; i < n * n; i++) {
        if (!isfinite(P[i])) {
            return -1.0;
        }
        scale = fmax(scale, fabs(P[i]));
    }
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < i; j++) {
            asym = fmax(asym, fabs(P[i * n + j] - P[j * n + i]) / scale);
        }
    }
    for (int j = 0; j < n; j++) {
        double d = P[j * n + j];
        for (int k = 0; k < j; k++) {
            d -= L[j * n + k] * L[j * n + k];
        }
        if (P[j * n + j] == 0.0 && d == 0.0) {   /* a state the model holds at 0 (CV's a) */
            continue;
        }
        if (!(d > 0.0)) {
            return -1.0;
        }
        L[j * n + j] = sqrt(d);
        for (int i = j + 1; i < n; i++) {
            double s = P[i * n + j];
            for (int k = 0; k < j; k++) {
                s -= L[i * n + k] * L[j * n + k];
            }
            L[i * n + j] = s / L[j * n + j];
        }
    }
    return asym;
}

/* every covariance of the estimator; the worst asymmetry, or -1 */
static double checkEstimator(const Estimator *e) {
    double worst = 0.0;
    if (e->mode == ModeImm) {
        for (int j = 0; j < 2; j++) {
            double a = checkCovariance(&e->kalman.imm.filter[j].P[0][0], 9);
            worst = a < 0 ? -1.0 : fmax(worst, a);
            if (worst < 0) {
                return worst;
            }
        }
        return worst;
    }
    for (size_t i = 0; i < e->kalman.bank.n; i++) {
        double a = checkCovariance(&e->kalman.bank.filter[i].P[0][0], 3);
        if (a < 0) {
            return -1.0;
        }
        worst = fmax(worst, a);
    }
    return worst;
}

static int soak(PredictionMode mode, double sigma, long steps) {
    KalmanOptions options;
    Estimator e;
    double p[3] = {10.0, 50.0, -30.0}, v[3] = {20.0, 0.0, 0.0}, worst = 0.0, maxStd = 0.0;
    long bad = 0;

    kalmanDefaultOptions(&options);
    options.sigma_n = sigma;
    estimatorReset(&e, mode, 0.1, &options);
    for (long k = 0; k < steps; k++) {
        const double t = k * T_STEP;
        double r[3], s[3];
        for (int i = 0; i < 3; i++) {   /* random-walk velocity, 2 m/s per sqrt(s) */
            v[i] += 2.0 * sqrt(T_STEP) * gaussian();
            p[i] += v[i] * T_STEP;
        }
        if (k % FIX_EVERY == 0) {
            double y[3];
            for (int i = 0; i < 3; i++) {
                y[i] = p[i] + sigma * gaussian();
            }
            estimatorUpdate(&e, y, t);
            double a = checkEstimator(&e);
            if (a < 0 || a > SYMMETRY_TOLERANCE) {
                if (bad++ == 0) {
                    fprintf(stderr, "mode %d, sigma_n %g: covariance at t = %.17g s is %s\n",
                            (int)mode, sigma, t, a < 0 ? "not positive definite or not finite"
                                                       : "asymmetric");
                }
            }
            worst = fmax(worst, a);
        }
        positionAfter(&e, (t - estimatorNewestTime(&e)) + 0.02, r);
        stdAfter(&e, (t - estimatorNewestTime(&e)) + 0.02, s);
        for (int i = 0; i < 3; i++) {
            if (!isfinite(r[i]) || !isfinite(s[i]) || !(s[i] > 0.0)) {
                if (bad++ == 0) {
                    fprintf(stderr, "mode %d, sigma_n %g: r_hat or r_hat_std not finite (or std "
                            "<= 0) at t = %.17g s\n", (int)mode, sigma, t);
                }
            }
            maxStd = fmax(maxStd, s[i]);
        }
    }
    printf("mode %d, sigma_n %g m: %ld steps, %ld fixes, worst relative asymmetry %.3g, "
           "largest r_hat_std %.4g m, %ld failures\n", (int)mode, sigma, steps,
           (steps + FIX_EVERY - 1) / FIX_EVERY, worst, maxStd, bad);
    return bad == 0;
}

int main(int argc, char **argv) {
    static const PredictionMode modes[] = {ModeKfCv, ModeKfCa, ModeImm, ModeAdaptive};
    static const double sigmas[] = {0.01, 1.0, 100.0};
    long steps = argc > 1 ? atol(argv[1]) : 10000000L;
    int ok = 1;

    for (int m = 0; m < 4; m++) {
        for (int s = 0; s < 3; s++) {
            ok &= soak(modes[m], sigmas[s], steps);
        }
    }
    printf(ok ? "all covariances symmetric and positive definite\n" : "FAILED\n");
    return ok ? 0 : 1;
}
