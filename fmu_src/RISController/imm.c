#include <float.h>
#include <math.h>
#include <string.h>

#include "imm.h"

static void symmetrize(FullFilter *f) {
    for (int i = 0; i < 9; i++) {
        for (int j = i + 1; j < 9; j++) {
            f->P[i][j] = f->P[j][i] = 0.5 * (f->P[i][j] + f->P[j][i]);
        }
    }
}

/* x = F x, P = F P F' + Q with F = kron(F1, I3), Q = q kron(Q1, I3) */
static void predict(FullFilter *f, double h) {
    double F1[3][3], Q1[3][3], FP[9][9];

    motionMatrices(f->model, h, F1, Q1);
    propagateState(F1, f->x);
    for (int d = 0; d < 3; d++) {
        for (int a = 0; a < 3; a++) {
            for (int j = 0; j < 9; j++) {
                FP[3 * d + a][j] = F1[d][0] * f->P[a][j] + F1[d][1] * f->P[3 + a][j]
                                   + F1[d][2] * f->P[6 + a][j];
            }
        }
    }
    for (int i = 0; i < 9; i++) {
        for (int d = 0; d < 3; d++) {
            for (int b = 0; b < 3; b++) {
                double q = (i % 3 == b) ? f->density * Q1[i / 3][d] : 0.0;
                f->P[i][3 * d + b] = (FP[i][b] * F1[d][0] + FP[i][3 + b] * F1[d][1]
                                      + FP[i][6 + b] * F1[d][2]) + q;
            }
        }
    }
    symmetrize(f);
}

/* the inverse of a positive definite 3 x 3 matrix (adjugate over determinant) */
static void invert3(double S[3][3], double SI[3][3]) {
    const double c00 = S[1][1] * S[2][2] - S[1][2] * S[2][1];
    const double c01 = S[1][2] * S[2][0] - S[1][0] * S[2][2];
    const double c02 = S[1][0] * S[2][1] - S[1][1] * S[2][0];
    const double det = S[0][0] * c00 + S[0][1] * c01 + S[0][2] * c02;

    SI[0][0] = c00 / det;
    SI[1][0] = c01 / det;
    SI[2][0] = c02 / det;
    SI[0][1] = (S[0][2] * S[2][1] - S[0][1] * S[2][2]) / det;
    SI[1][1] = (S[0][0] * S[2][2] - S[0][2] * S[2][0]) / det;
    SI[2][1] = (S[0][1] * S[2][0] - S[0][0] * S[2][1]) / det;
    SI[0][2] = (S[0][1] * S[1][2] - S[0][2] * S[1][1]) / det;
    SI[1][2] = (S[0][2] * S[1][0] - S[0][0] * S[1][2]) / det;
    SI[2][2] = (S[0][0] * S[1][1] - S[0][1] * S[1][0]) / det;
}

/* the Joseph form with H = [I3 0 0]: (I - K H) P (I - K H)' + r K K' */
static void update(FullFilter *f, const double y[3], double r) {
    double e[3], S[3][3], SI[3][3], K[9][3], AP[9][9];

    for (int i = 0; i < 3; i++) {
        e[i] = y[i] - f->x[i];
        for (int j = 0; j < 3; j++) {
            S[i][j] = f->P[i][j] + (i == j ? r : 0.0);
        }
    }
    f->likelihood = exp(gaussianLogLikelihood(e, S));
    if (f->likelihood == 0.0) {
        f->likelihood = DBL_MIN;
    }
    invert3(S, SI);
    for (int i = 0; i < 9; i++) {
        for (int c = 0; c < 3; c++) {
            K[i][c] = f->P[i][0] * SI[0][c] + f->P[i][1] * SI[1][c] + f->P[i][2] * SI[2][c];
        }
        f->x[i] += (K[i][0] * e[0] + K[i][1] * e[1]) + K[i][2] * e[2];
    }
    for (int i = 0; i < 9; i++) {
        for (int j = 0; j < 9; j++) {
            AP[i][j] = f->P[i][j] - ((K[i][0] * f->P[0][j] + K[i][1] * f->P[1][j])
                                     + K[i][2] * f->P[2][j]);
        }
    }
    for (int i = 0; i < 9; i++) {
        for (int j = 0; j < 9; j++) {
            f->P[i][j] = (AP[i][j] - ((AP[i][0] * K[j][0] + AP[i][1] * K[j][1])
                                      + AP[i][2] * K[j][2]))
                         + r * ((K[i][0] * K[j][0] + K[i][1] * K[j][1]) + K[i][2] * K[j][2]);
        }
    }
    symmetrize(f);
}

static void mixingProbabilities(Imm *imm) {
    const double M[2][2] = {{imm->stay, 1.0 - imm->stay}, {1.0 - imm->stay, imm->stay}};
    for (int j = 0; j < 2; j++) {
        imm->cbar[j] = imm->mu[0] * M[0][j] + imm->mu[1] * M[1][j];
    }
    for (int i = 0; i < 2; i++) {
        for (int j = 0; j < 2; j++) {
            imm->omega[i][j] = M[i][j] * imm->mu[i] / imm->cbar[j];
        }
    }
}

static void stateEstimate(Imm *imm) {
    for (int i = 0; i < 9; i++) {
        imm->x[i] = imm->filter[0].x[i] * imm->mu[0] + imm->filter[1].x[i] * imm->mu[1];
    }
}

void immInit(Imm *imm, const double density[2], double stay) {
    memset(imm, 0, sizeof(*imm));
    for (int j = 0; j < 2; j++) {
        imm->filter[j].model = j == 0 ? MotionCV : MotionCA;
        imm->filter[j].density = density[j];
    }
    imm->stay = stay;
}

void immStart(Imm *imm, const double y[3], double r, double vVar, double aVar) {
    for (int j = 0; j < 2; j++) {
        FullFilter *f = &imm->filter[j];
        memset(f->x, 0, sizeof(f->x));
        memset(f->P, 0, sizeof(f->P));
        memcpy(f->x, y, 3 * sizeof(double));
        for (int a = 0; a < 3; a++) {
            f->P[a][a] = r;
            f->P[3 + a][3 + a] = vVar;
            f->P[6 + a][6 + a] = f->model == MotionCA ? aVar : 0.0;
        }
    }
    imm->mu[0] = imm->mu[1] = 0.5;
    mixingProbabilities(imm);
    stateEstimate(imm);
}

void immStep(Imm *imm, double h, const double y[3], double r) {
    double xs[2][9], Ps[2][9][9];

    for (int j = 0; j < 2; j++) {        /* the mixed start of filter j */
        for (int n = 0; n < 9; n++) {
            xs[j][n] = imm->filter[0].x[n] * imm->omega[0][j]
                       + imm->filter[1].x[n] * imm->omega[1][j];
        }
        memset(Ps[j], 0, sizeof(Ps[j]));
        for (int i = 0; i < 2; i++) {
            const FullFilter *f = &imm->filter[i];
            double d[9];
            for (int n = 0; n < 9; n++) {
                d[n] = f->x[n] - xs[j][n];
            }
            for (int m = 0; m < 9; m++) {
                for (int n = 0; n < 9; n++) {
                    Ps[j][m][n] += imm->omega[i][j] * (d[m] * d[n] + f->P[m][n]);
                }
            }
        }
    }
    for (int j = 0; j < 2; j++) {
        FullFilter *f = &imm->filter[j];
        memcpy(f->x, xs[j], sizeof(f->x));
        memcpy(f->P, Ps[j], sizeof(f->P));
        predict(f, h);
        update(f, y, r);
    }
    for (int j = 0; j < 2; j++) {
        imm->mu[j] = imm->cbar[j] * imm->filter[j].likelihood;
    }
    {
        const double total = imm->mu[0] + imm->mu[1];
        imm->mu[0] /= total;
        imm->mu[1] /= total;
    }
    mixingProbabilities(imm);
    stateEstimate(imm);
}

void immPositionVariance(const Imm *imm, double dt, const double mean[3], double variance[3]) {
    const double g[3] = {1.0, dt, 0.5 * dt * dt};

    for (int a = 0; a < 3; a++) {
        variance[a] = 0.0;
    }
    for (int j = 0; j < 2; j++) {
        const FullFilter *f = &imm->filter[j];
        const double noise = positionNoise(f->model, f->density, dt);
        double r[3];
        extrapolateState(f->x, dt, r);
        for (int a = 0; a < 3; a++) {
            double v = 0.0, d = r[a] - mean[a];
            for (int m = 0; m < 3; m++) {
                for (int n = 0; n < 3; n++) {
                    v += g[m] * g[n] * f->P[3 * m + a][3 * n + a];
                }
            }
            variance[a] += imm->mu[j] * ((v + noise) + d * d);
        }
    }
}

bool immIsFinite(const Imm *imm) {
    for (int j = 0; j < 2; j++) {
        if (!allFinite(imm->filter[j].x, 9) || !allFinite(&imm->filter[j].P[0][0], 81)) {
            return false;
        }
    }
    return allFinite(imm->x, 9);
}
