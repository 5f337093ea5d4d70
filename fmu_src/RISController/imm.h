#ifndef IMM_H
#define IMM_H

/* The imm mode: an interacting multiple model estimator of a CV and a CA filter, the CV filter
   embedded in the 9-state CA space (controller/imm.py, after filterpy's IMMEstimator). Mixing
   couples the axes, so these two filters keep a full 9 x 9 covariance. */

#include <stdbool.h>

#include "kalman_filter.h"

typedef struct {
    MotionModel model;
    double density;
    double x[9];
    double P[9][9];
    double likelihood;   /* exp(log-likelihood) of the last innovation, at least DBL_MIN */
} FullFilter;

typedef struct {
    FullFilter filter[2];  /* CV, CA */
    double stay;           /* Markov probability of keeping the model per fix */
    double mu[2];          /* model probabilities */
    double cbar[2];        /* predicted model probabilities mu M */
    double omega[2][2];    /* mixing weights omega[i][j] = M[i][j] mu[i] / cbar[j] */
    double x[9];           /* mixed state estimate */
} Imm;

/* the models' densities (CV, CA) and the Markov stay probability; then x = [y, 0, 0], P the
   prior, mu = 1/2 each at the first fix */
void immInit(Imm *imm, const double density[2], double stay);
void immStart(Imm *imm, const double y[3], double r, double vVar, double aVar);
void immStep(Imm *imm, double h, const double y[3], double r);
/* per-axis variance of the position dt ahead about the mixture's mean[3] */
void immPositionVariance(const Imm *imm, double dt, const double mean[3], double variance[3]);
bool immIsFinite(const Imm *imm);

#endif /* IMM_H */
