#include <math.h>
#include <string.h>

#include "adaptive.h"

void bankPriorWeights(size_t n, double anchor, double anchorCv, double prior[]) {
    if (n == 2) {
        prior[0] = anchorCv;
        prior[1] = 1.0 - anchorCv;
        return;
    }
    prior[0] = anchor * anchorCv;
    prior[1] = anchor * (1.0 - anchorCv);
    for (size_t i = 2; i < n; i++) {
        prior[i] = (1.0 - anchor) / (double)(n - 2);
    }
}

void bankInit(FilterBank *bank, const double *prior, double forget) {
    double total = 0.0;

    bank->forget = forget;
    for (size_t i = 0; i < bank->n; i++) {
        double p = prior ? prior[i] : 1.0 / (double)bank->n;
        bank->logPrior[i] = log(p > 1e-300 ? p : 1e-300);
        bank->score[i] = 0.0;
        bank->w[i] = exp(bank->logPrior[i]);
        total += bank->w[i];
    }
    for (size_t i = 0; i < bank->n; i++) {
        bank->w[i] /= total;
    }
}

void bankStart(FilterBank *bank, const double y[3], double r, double vVar, double aVar) {
    for (size_t i = 0; i < bank->n; i++) {
        motionFilterStart(&bank->filter[i], y, r, vVar, aVar);
    }
}

static void reweight(FilterBank *bank) {
    double total[BANK_SIZE], top = -INFINITY, sum = 0.0;

    for (size_t i = 0; i < bank->n; i++) {
        bank->score[i] = bank->forget * bank->score[i] + bank->filter[i].logLikelihood;
        total[i] = bank->score[i] + bank->logPrior[i];
        top = total[i] > top || isnan(total[i]) ? total[i] : top;
    }
    for (size_t i = 0; i < bank->n; i++) {
        bank->w[i] = exp(total[i] - top);
        sum += bank->w[i];
    }
    for (size_t i = 0; i < bank->n; i++) {
        bank->w[i] /= sum;
    }
}

void bankStep(FilterBank *bank, double h, const double y[3], double r) {
    double F1[2][3][3], Q1[2][3][3];   /* CV, CA: the same for every filter of a model */

    motionMatrices(MotionCV, h, F1[MotionCV], Q1[MotionCV]);
    motionMatrices(MotionCA, h, F1[MotionCA], Q1[MotionCA]);
    for (size_t i = 0; i < bank->n; i++) {
        MotionModel m = bank->filter[i].model;
        motionFilterStep(&bank->filter[i], F1[m], Q1[m], y, r);
    }
    if (bank->n > 1) {
        reweight(bank);
    }
}

void bankState(const FilterBank *bank, double x[9]) {
    for (int k = 0; k < 9; k++) {
        x[k] = 0.0;
        for (size_t i = 0; i < bank->n; i++) {
            x[k] += bank->w[i] * bank->filter[i].x[k];
        }
    }
}

void bankPositionVariance(const FilterBank *bank, double dt, const double mean[3],
                          double variance[3]) {
    for (int a = 0; a < 3; a++) {
        variance[a] = 0.0;
    }
    for (size_t i = 0; i < bank->n; i++) {
        double r[3], v;
        motionFilterPosition(&bank->filter[i], dt, r, &v);
        for (int a = 0; a < 3; a++) {
            double d = r[a] - mean[a];
            variance[a] += bank->w[i] * (v + d * d);
        }
    }
}

bool bankIsFinite(const FilterBank *bank) {
    for (size_t i = 0; i < bank->n; i++) {
        if (!motionFilterIsFinite(&bank->filter[i])) {
            return false;
        }
    }
    return true;
}
