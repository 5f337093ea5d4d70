#include <math.h>
#include <string.h>

#include "kalman_filter.h"

#define LOG_TWO_PI 1.8378770664093453  /* log(2 pi), the double numpy computes */

void motionMatrices(MotionModel model, double h, double F1[3][3], double Q1[3][3]) {
    const double h2 = h * h, h3 = h2 * h;

    memset(F1, 0, 9 * sizeof(double));
    memset(Q1, 0, 9 * sizeof(double));
    F1[0][0] = F1[1][1] = 1.0;
    F1[0][1] = h;
    if (model == MotionCV) {
        Q1[0][0] = h3 / 3.0;
        Q1[0][1] = Q1[1][0] = h2 / 2.0;
        Q1[1][1] = h;
        return;
    }
    F1[0][2] = 0.5 * h * h;
    F1[1][2] = h;
    F1[2][2] = 1.0;
    Q1[0][0] = h3 * h2 / 20.0;
    Q1[0][1] = Q1[1][0] = h2 * h2 / 8.0;
    Q1[0][2] = Q1[2][0] = h3 / 6.0;
    Q1[1][1] = h3 / 3.0;
    Q1[1][2] = Q1[2][1] = h2 / 2.0;
    Q1[2][2] = h;
}

double positionNoise(MotionModel model, double density, double dt) {
    const double dt3 = dt * dt * dt;
    return density * (model == MotionCV ? dt3 / 3.0 : dt3 * dt * dt / 20.0);
}

static void symmetrize(MotionFilter *f) {
    for (int i = 0; i < 3; i++) {
        for (int j = i + 1; j < 3; j++) {
            f->P[i][j] = f->P[j][i] = 0.5 * (f->P[i][j] + f->P[j][i]);
        }
    }
}

void motionFilterStart(MotionFilter *f, const double y[3], double r, double vVar, double aVar) {
    memset(f->x, 0, sizeof(f->x));
    memcpy(f->x, y, 3 * sizeof(double));
    memset(f->P, 0, sizeof(f->P));
    f->P[0][0] = r;
    f->P[1][1] = vVar;
    f->P[2][2] = f->model == MotionCA ? aVar : 0.0;
    f->logLikelihood = 0.0;
}

void propagateState(double F1[3][3], double x[9]) {
    double next[9];

    for (int d = 0; d < 3; d++) {
        for (int a = 0; a < 3; a++) {
            next[3 * d + a] = F1[d][0] * x[a] + F1[d][1] * x[3 + a] + F1[d][2] * x[6 + a];
        }
    }
    memcpy(x, next, sizeof(next));
}

static void predict(MotionFilter *f, double F1[3][3], double Q1[3][3]) {
    double FP[3][3];

    propagateState(F1, f->x);
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            FP[i][j] = F1[i][0] * f->P[0][j] + F1[i][1] * f->P[1][j] + F1[i][2] * f->P[2][j];
        }
    }
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            f->P[i][j] = (FP[i][0] * F1[j][0] + FP[i][1] * F1[j][1] + FP[i][2] * F1[j][2])
                         + f->density * Q1[i][j];
        }
    }
    symmetrize(f);
}

/* S = s I3: the Joseph form with K = k e1' (k = P1 e1 / s) per axis */
static void update(MotionFilter *f, const double y[3], double r) {
    const double s = f->P[0][0] + r, si = 1.0 / s, L = sqrt(s), logL = log(L);
    double e[3], k[3], AP[3][3], z2 = 0.0;

    for (int a = 0; a < 3; a++) {
        e[a] = y[a] - f->x[a];
        z2 += (e[a] / L) * (e[a] / L);
    }
    f->logLikelihood = -0.5 * (3.0 * LOG_TWO_PI + 2.0 * ((logL + logL) + logL) + z2);
    for (int d = 0; d < 3; d++) {
        k[d] = f->P[d][0] * si;
        for (int a = 0; a < 3; a++) {
            f->x[3 * d + a] += k[d] * e[a];
        }
    }
    for (int i = 0; i < 3; i++) {          /* (I - k e1') P */
        for (int j = 0; j < 3; j++) {
            AP[i][j] = f->P[i][j] - k[i] * f->P[0][j];
        }
    }
    for (int i = 0; i < 3; i++) {          /* ... (I - k e1')' + r k k' */
        for (int j = 0; j < 3; j++) {
            f->P[i][j] = (AP[i][j] - AP[i][0] * k[j]) + r * k[i] * k[j];
        }
    }
    symmetrize(f);
}

void motionFilterStep(MotionFilter *f, double F1[3][3], double Q1[3][3],
                      const double y[3], double r) {
    predict(f, F1, Q1);
    update(f, y, r);
}

void extrapolateState(const double x[9], double dt, double r[3]) {
    for (int a = 0; a < 3; a++) {
        r[a] = x[a] + x[3 + a] * dt + 0.5 * x[6 + a] * dt * dt;
    }
}

void motionFilterPosition(const MotionFilter *f, double dt, double mean[3], double *variance) {
    const double g[3] = {1.0, dt, 0.5 * dt * dt};
    double v = 0.0;

    for (int i = 0; i < 3; i++) {
        v += g[i] * (f->P[i][0] * g[0] + f->P[i][1] * g[1] + f->P[i][2] * g[2]);
    }
    *variance = v + positionNoise(f->model, f->density, dt);
    for (int a = 0; a < 3; a++) {
        mean[a] = (f->x[a] + dt * f->x[3 + a]) + g[2] * f->x[6 + a];
    }
}

bool allFinite(const double values[], size_t n) {
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(values[i])) {
            return false;
        }
    }
    return true;
}

bool motionFilterIsFinite(const MotionFilter *f) {
    return allFinite(f->x, 9) && allFinite(&f->P[0][0], 9);
}

double gaussianLogLikelihood(const double e[3], double S[3][3]) {
    double L[3][3] = {{0.0}}, z[3];

    L[0][0] = sqrt(S[0][0]);
    L[1][0] = S[1][0] / L[0][0];
    L[2][0] = S[2][0] / L[0][0];
    L[1][1] = sqrt(S[1][1] - L[1][0] * L[1][0]);
    L[2][1] = (S[2][1] - L[2][0] * L[1][0]) / L[1][1];
    L[2][2] = sqrt(S[2][2] - L[2][0] * L[2][0] - L[2][1] * L[2][1]);
    z[0] = e[0] / L[0][0];
    z[1] = (e[1] - L[1][0] * z[0]) / L[1][1];
    z[2] = (e[2] - L[2][0] * z[0] - L[2][1] * z[1]) / L[2][2];
    return -0.5 * (3.0 * LOG_TWO_PI
                   + 2.0 * ((log(L[0][0]) + log(L[1][1])) + log(L[2][2]))
                   + ((z[0] * z[0] + z[1] * z[1]) + z[2] * z[2]));
}
